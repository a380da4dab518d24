"""The Rerun sink in a process of its own: recording.rrd written beside the simulation.

Opening a recording costs mostly the import of the rerun package (0.3-0.6 s of Python,
which holds the GIL), and sending the rows and the 3D scene ~0.05 ms a row.
`ForkedRerunSink` hands that work to a recorder child (tvda_mj.sinks.recorder): the one
`tvda run` prestarted at its very start, else one forked now (the process has numpy,
MuJoCo and the model already). The child opens a RerunSink with the same arguments (the
model as its SceneModel, all the 3D scene reads of it, so the child never imports MuJoCo) and
makes on it the same calls, in the same order, as the run would have made on a
RerunSink of its own: the recording's content is the same.

The parent only copies each row and pose snapshot into a slot of memory it shares with
the child (tvda_mj.sinks.slot_ring) and, every NOTIFY_SLOTS slots, tells the child how
many are filled: no pickling, no thread, no wait, unless the ring is full (then it waits
for the child, which never reads a slot being written). The child reports at once when
the recording cannot be opened; the parent sees it at its next notification
(RecordingOpenError from write or observe) or at close.

It is used only where fork is safe (`can_fork`: Linux, no other thread running,
Rerun not started in this process); otherwise the run opens a RerunSink in place.
The child ignores SIGINT and SIGTERM: it ends when the parent closes the channel, at
the end of the run or when the parent dies, and keeps every slot it was told of.
"""

from __future__ import annotations

import pickle
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from tvda_mj.plants.snapshot import PoseSnapshot
from tvda_mj.sinks.recorder import REGION_BYTES, RecorderProcess, can_fork, take_prestarted
from tvda_mj.sinks.scene_model import SceneModel
from tvda_mj.sinks.slot_ring import SlotRing, snapshot_shapes

__all__ = ["ForkedRerunSink", "RecordingOpenError", "can_fork"]

NOTIFY_SLOTS = 64
"""Slots filled between two notifications of the child."""


class RecordingOpenError(RuntimeError):
    """The recording could not be opened (the child's RerunSink raised)."""


class ForkedRerunSink:
    """A RerunSink (tvda_mj.sinks.recording) run by a recorder child; used as one.

    Args:
        path, columns, **kwargs: RerunSink's arguments (a recording file; a live viewer
            is opened in place by the run loop, so that a bad URL fails before the run).

    Raises:
        RecordingOpenError: the arguments do not fit the shared memory (REGION_BYTES).
    """

    def __init__(self, path: Path | None, columns: Sequence[str], **kwargs: Any):
        self.path = path
        self.wants_snapshots = kwargs.get("model") is not None
        self._process = take_prestarted() or RecorderProcess()
        self._pid = self._process.pid
        if kwargs.get("model") is not None:  # what the scene reads: the child needs no MuJoCo
            kwargs = {**kwargs, "model": SceneModel.of(kwargs["model"])}
        arguments = pickle.dumps((path, list(columns), kwargs), protocol=pickle.HIGHEST_PROTOCOL)
        self._ring_offset = -(-len(arguments) // 64) * 64
        if self._ring_offset >= REGION_BYTES // 2:
            self._process.kill()
            raise RecordingOpenError(f"the model's {len(arguments)} bytes do not fit the "
                                     f"recorder's shared memory ({REGION_BYTES} bytes)")
        self._process.region[:len(arguments)] = arguments
        self._process.channel.send("open", len(arguments), self._ring_offset)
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
        if not self.wants_snapshots:
            self._start_ring(snapshot_shapes(None))

    def write(self, row: np.ndarray) -> None:
        """Hand one row to the recorder (copied)."""
        if self._error or self._stopped:  # the recorder has stopped: close() says why
            return
        if self._ring is None:
            self._early.append((True, 0.0, row.copy()))
            return
        self._next_slot()
        self._ring.put_row(self._slot, row)
        self._used = True

    def observe(self, t_s: float, snapshot: PoseSnapshot) -> None:
        """Hand one snapshot to the recorder (copied): into the slot of the row just
        written, else into a slot of its own."""
        if self._error or self._stopped:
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
            self._take(self._process.channel.receive())
        self._ring.clear(self._slot)

    def _notify(self) -> None:
        """Tell the child how many slots are complete, and read what it has said."""
        if not self._process.channel.tell("filled", self._slot):
            self._stopped = True
            return
        self._notified = self._slot
        for message in self._process.channel.poll():
            self._take(message)

    def _take(self, message: tuple | None) -> None:
        """A message of the child: its progress, or its failure. One to open the recording
        is raised now (RecordingOpenError: the run stops as if at open); a later one stops
        the hand-over, and close() raises it."""
        if message is None:  # the child has gone without a word: close() reads its exit code
            self._stopped = True
        elif message[0] == "consumed":
            self._consumed = message[1]
        elif message[0] == "error":
            self._error = message[1:]
            if message[1] == "open":
                raise RecordingOpenError(message[2])

    def close(self) -> None:
        """Send the rest, end the channel and wait for the child to finish the recording.

        Raises:
            RecordingOpenError: the child could not open the recording.
            RuntimeError: it failed later (the recording holds what it wrote before).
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
                raise RecordingOpenError(reason)
            raise RuntimeError(reason)
        if code != 0:
            raise RuntimeError(f"the recorder ended with exit code {code}")
