"""A sink run by a writer process (tvda_mj.sinks.recorder): the parent's side.

The parent copies each row (and pose snapshot, for a sink that draws them) into a slot
of memory it shares with the child (tvda_mj.sinks.slot_ring) and, every NOTIFY_SLOTS
slots, tells the child how many are filled: no row or snapshot is pickled (the sink's
arguments are, once, and the messages are small pickled tuples), no thread, no wait,
unless the ring is full (then it waits for the child, which never reads a slot being
written). The child replays the slots on its own sink in blocks (write_rows, then
observe_batch, for the slots told of together: the same buffers, values and flushes
as one call a row): the file is the one the run's own sink would write. A
child that cannot open a recording says so at once; the parent sees it at its next
notification (`open_error` raised from write or observe); any other failure is
close()'s. Where a fork is safe is the caller's to judge (recorder.can_fork).
"""

from __future__ import annotations

import pickle
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from tvda_mj.plants.snapshot import PoseSnapshot
from tvda_mj.sinks.recorder import REGION_BYTES, WriterProcess
from tvda_mj.sinks.slot_ring import SlotRing, snapshot_shapes

NOTIFY_SLOTS = 256
"""Slots filled between two notifications of the child."""


class ForkedSink:
    """A sink of role `role` (tvda_mj.sinks.recorder.ROLES) written by a child process; used
    as the sink itself.

    Args:
        role: which child (tvda_mj.sinks.recorder.ROLES).
        path, columns, **kwargs: the child's sink's arguments (pickled once).
        process: the child to use (e.g. a prestarted one: take_prestarted); None: fork one
            now (the caller has checked that a fork is safe: can_fork).
        wants_snapshots: whether `observe` carries pose snapshots.
        open_error: raised, as soon as the child reports it, when the child cannot open
            its sink (the run stops as if at open); None: reported at close like any later
            failure of the child.

    Raises:
        open_error (or RuntimeError): the arguments do not fit the shared memory
            (REGION_BYTES), or the child has gone before it was given them.
    """

    def __init__(self, role: str, path: Path, columns: Sequence[str], *,
                 process: WriterProcess | None = None, wants_snapshots: bool = False,
                 open_error: type | None = None, **kwargs: Any):
        self.path = path
        self.wants_snapshots = wants_snapshots
        self._open_error = open_error or RuntimeError
        self._stop_on_open_error = open_error is not None
        self._process = process or WriterProcess(role)
        try:
            self._open(path, columns, kwargs)
        except BaseException:
            self._process.kill()  # it must not write into what the caller discards
            raise

    def _open(self, path: Path, columns: Sequence[str], kwargs: dict[str, Any]) -> None:
        arguments = pickle.dumps((path, list(columns), kwargs), protocol=pickle.HIGHEST_PROTOCOL)
        self._ring_offset = -(-len(arguments) // 64) * 64
        if self._ring_offset >= REGION_BYTES // 2:
            raise self._open_error(f"the sink's arguments ({len(arguments)} bytes) do not fit "
                                   f"the writer's shared memory ({REGION_BYTES} bytes)")
        self._process.region[:len(arguments)] = arguments
        if not self._process.channel.tell("open", len(arguments), self._ring_offset):
            message = self._process.channel.receive()
            raise self._open_error(message[2] if message and message[0] == "error"
                                   else f"the {self._process.role} writer process has ended")
        self._n_columns = len(columns)
        self._ring: SlotRing | None = None
        self._early: list[tuple[bool, float, Any]] = []  # calls before the layout is known
        self._slot = 0        # the slot being filled
        self._used = False    # whether it holds anything yet
        self._notified = 0    # slots the child has been told of
        self._consumed = 0    # slots the child has replayed
        self._error: tuple | None = None  # (stage, reason) the child reported
        self._stopped = False  # the child has gone
        self._closed = False
        self._buffer: PoseSnapshot | None = None  # the slot views snapshot_buffer handed out
        if not self.wants_snapshots:
            self._start_ring(snapshot_shapes(None))

    def write(self, row: np.ndarray) -> None:
        """Hand one row to the child (copied)."""
        if self._error or self._stopped:  # the child has stopped: close() says why
            return
        if self._ring is None:
            self._early.append((True, 0.0, row.copy()))
            return
        self._next_slot()
        self._ring.put_row(self._slot, row)
        self._used = True

    def snapshot_buffer(self) -> PoseSnapshot | None:
        """Where the snapshot of the row just written can be written in place (the slot's
        own memory: plant.snapshot(out=...)), then handed to observe; None where there is
        no such slot yet (before the first snapshot, whose layout is not known)."""
        if (self._error or self._stopped or self._ring is None or not self._used
                or self._ring.has_snapshot(self._slot)):
            return None
        self._buffer = self._ring.snapshot_views(self._slot)
        return self._buffer

    def observe(self, t_s: float, snapshot: PoseSnapshot) -> None:
        """Hand one snapshot to the child: into the slot of the row just written (nothing
        to copy if it is the snapshot_buffer), else into a slot of its own (copied)."""
        if self._error or self._stopped:
            return
        if snapshot is self._buffer:
            self._buffer = None
            self._ring.mark_snapshot(self._slot, t_s)
            return
        if self._ring is None:
            self._start_ring(snapshot_shapes(snapshot))
        if not self._used or self._ring.has_snapshot(self._slot):
            self._next_slot()
        self._ring.put_snapshot(self._slot, t_s, snapshot)
        self._used = True

    def _start_ring(self, shapes: dict) -> None:
        """The ring, once the snapshots' layout is known; the calls made before it."""
        self._ring = SlotRing(self._process.region, self._ring_offset, self._n_columns, shapes)
        self._ring.clear(0)
        self._process.channel.send("layout", shapes)
        early, self._early = self._early, []
        for is_row, t_s, item in early:
            if is_row:
                self.write(item)
            else:
                self.observe(t_s, item)

    def _next_slot(self) -> None:
        """Move on to an empty slot (the current one is complete): tell the child every
        NOTIFY_SLOTS slots, and wait for it while the ring is full."""
        if not self._used:
            return
        self._slot += 1
        self._used = False
        if self._slot - self._notified >= NOTIFY_SLOTS:
            self._notify()
        while (self._slot - self._consumed >= self._ring.capacity
               and not (self._error or self._stopped)):
            if self._slot > self._notified:  # the child must know of the slots it can free
                self._notify()
            else:
                self._take(self._process.channel.receive())
        self._ring.clear(self._slot)

    def _notify(self) -> None:
        """Tell the child how many slots are complete, and read what it has said."""
        sent = self._process.channel.tell("filled", self._slot)
        if sent:
            self._notified = self._slot
        for message in self._process.channel.poll():  # a child that has gone: its last words
            self._take(message)
        if not sent:
            self._stopped = True

    def _take(self, message: tuple | None) -> None:
        """A message of the child: its progress, or its failure. One to open its sink is
        raised now (open_error: the run stops as if at open); a later one stops the
        hand-over, and close() raises it."""
        if message is None:  # the child has gone without a word: close() reads its exit code
            self._stopped = True
        elif message[0] == "consumed":
            self._consumed = message[1]
        elif message[0] == "error":
            self._error = message[1:]
            if message[1] == "open" and self._stop_on_open_error:
                raise self._open_error(message[2])

    def close(self) -> None:
        """Send the rest, end the channel and wait for the child to finish its file.

        Raises:
            open_error: the child could not open its sink.
            RuntimeError: it failed later (the file holds what it wrote before).
        """
        if self._closed:
            return
        self._closed = True
        process = self._process
        try:
            if self._ring is None:
                self._start_ring(snapshot_shapes(None))
            if not (self._error or self._stopped):
                if self._used:
                    self._slot += 1
                    self._used = False
                if self._slot > self._notified:
                    process.channel.send("filled", self._slot)
            process.channel.end_output()
        except OSError:  # the child has gone: its exit code says why
            pass
        while (message := process.channel.receive()) is not None:
            if message[0] == "error":
                self._error = message[1:]
        code = process.wait()
        if self._error is not None:
            stage, reason = self._error
            if stage == "open":
                raise self._open_error(reason)
            raise RuntimeError(reason)
        if code != 0:
            raise RuntimeError(f"the {process.role} writer process ended with exit code {code}")
