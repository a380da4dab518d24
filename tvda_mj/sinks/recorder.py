"""Writer processes: forked children that write a run's files while the run steps.

A `tvda run` hands its telemetry to two children of its own: one writes telemetry.csv
(ROLES "csv": formatting every value as repr() writes it costs ~40 us a row of the car;
a thread of the run's process doing it holds the GIL long enough to slow the steps by a
quarter), one writes recording.rrd ("rrd": the import of Rerun alone is 0.4-0.6 s of
Python). This module is light on purpose (the standard library only): the `tvda`
console script imports it before MuJoCo or the rest of tvda_mj (numpy only, which the
children then share), so that `prestart` forks the children at the start of the
process; each imports what else it needs (Rerun and the scene code) on the second core
while the parent imports, builds the model and steps. tvda_mj.sinks.forked_sink's
ForkedSink takes a prestarted child when the run opens its sink (or forks one then). A
child left unused (bad input, say) is killed at exit: it has opened nothing.

What a child shares with its parent, made before the fork:
- a region of anonymous shared memory (REGION_BYTES; pages cost memory only once they
  are touched): the sink's arguments, then the ring of telemetry slots
  (tvda_mj.sinks.slot_ring);
- a socket pair (Channel): small messages both ways, each a pickled tuple behind its
  8-byte length (parent -> child: "open", "layout", "filled"; child -> parent:
  "consumed", "error"); end of file means the other side is done.
"""

from __future__ import annotations

import atexit
import mmap
import os
import pickle
import signal
import socket
import sys
import threading
from typing import Any

REGION_BYTES = 64 << 20
"""Shared memory of one child, in bytes: the open message (the recorder's: the pickled
scene model, ~0.5 MB for the car) and the ring of slots after it (~20 000 slots of the
car's rows and poses)."""

ROLES = ("csv", "rrd")
"""What a child writes: telemetry.csv, recording.rrd."""

_LENGTH_BYTES = 8


def can_fork() -> bool:
    """Whether this process can fork a recorder safely: Linux (fork without exec is not
    safe on macOS), no thread but this one (a lock held by another thread stays held in
    the child), and no Rerun stream started here (its native threads do not survive a
    fork)."""
    return (sys.platform == "linux" and hasattr(os, "fork")
            and threading.active_count() == 1 and "rerun_bindings" not in sys.modules)


class Channel:
    """Messages over a stream socket: each a pickled tuple behind its 8-byte length."""

    def __init__(self, sock: socket.socket):
        self.sock = sock
        self._inbox = bytearray()

    def send(self, *message: Any) -> None:
        """One message (blocks only while the other side has stopped reading)."""
        payload = pickle.dumps(message, protocol=pickle.HIGHEST_PROTOCOL)
        self.sock.sendall(len(payload).to_bytes(_LENGTH_BYTES, "little") + payload)

    def poll(self) -> list[tuple]:
        """The messages that have arrived, without waiting."""
        while True:
            try:
                data = self.sock.recv(1 << 16, socket.MSG_DONTWAIT)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:
                data = b""
            if not data:
                break
            self._inbox += data
        return self._frames()

    def receive(self) -> tuple | None:
        """The next message, waiting for it; None once the other side has closed."""
        while not (frames := self._frames(limit=1)):
            try:
                data = self.sock.recv(1 << 16)
            except OSError:
                data = b""
            if not data:
                return None
            self._inbox += data
        return frames[0]

    def _frames(self, limit: int | None = None) -> list[tuple]:
        out = []
        while len(self._inbox) >= _LENGTH_BYTES and (limit is None or len(out) < limit):
            n = int.from_bytes(self._inbox[:_LENGTH_BYTES], "little")
            if len(self._inbox) < _LENGTH_BYTES + n:
                break
            out.append(pickle.loads(self._inbox[_LENGTH_BYTES:_LENGTH_BYTES + n]))
            del self._inbox[:_LENGTH_BYTES + n]
        return out

    def tell(self, *message: Any) -> bool:
        """send, unless the other side has gone (then False): the child keeps recording
        what it was given when its parent dies."""
        try:
            self.send(*message)
            return True
        except OSError:
            return False

    def end_output(self) -> None:
        """Nothing more will be sent (the other side reads end of file)."""
        try:
            self.sock.shutdown(socket.SHUT_WR)
        except OSError:
            pass


class WriterProcess:
    """The parent's handle on a forked writer child: its role (ROLES), pid, the shared
    region and the channel to it. The child runs `_serve`."""

    def __init__(self, role: str) -> None:
        if role not in ROLES:
            raise ValueError(f"role {role!r}: one of {ROLES}")
        self.role = role
        self.region = mmap.mmap(-1, REGION_BYTES, flags=mmap.MAP_SHARED)
        parent_sock, child_sock = socket.socketpair()
        signals = {signal.SIGINT, signal.SIGTERM}
        blocked = signal.pthread_sigmask(signal.SIG_BLOCK, signals)  # none in between
        pid = os.fork()
        if pid == 0:  # the child: never returns
            parent_sock.close()
            for other in list(_live):  # the other children's channels are not this one's
                other.channel.sock.close()
            _child(role, Channel(child_sock), self.region, blocked)
        signal.pthread_sigmask(signal.SIG_SETMASK, blocked)
        child_sock.close()
        self.pid = pid
        self.channel = Channel(parent_sock)
        self._exit_code: int | None = None
        _live.add(self)

    def alive(self) -> bool:
        """Whether the child is still running (one that has ended is reaped)."""
        if self._exit_code is not None:
            return False
        pid, status = os.waitpid(self.pid, os.WNOHANG)
        if pid == 0:
            return True
        self._exit_code = os.waitstatus_to_exitcode(status)
        self._closed()
        return False

    def wait(self) -> int:
        """Reap the child (once); its exit code."""
        if self._exit_code is None:
            _, status = os.waitpid(self.pid, 0)
            self._exit_code = os.waitstatus_to_exitcode(status)
            self._closed()
        return self._exit_code

    def _closed(self) -> None:
        self.channel.sock.close()
        _live.discard(self)

    def kill(self) -> None:
        """Stop the child at once (one that has not been given a file, or one that must not
        write it after all), and reap it."""
        if self._exit_code is None:
            try:
                os.kill(self.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            self.wait()


_prestarted: dict[str, WriterProcess] = {}
_live: set[WriterProcess] = set()  # children not reaped yet (a new child closes their channels)


def prestart(roles: tuple[str, ...]) -> None:
    """Fork a child of each role now, before this process imports anything heavy (the
    console script calls this first for a `tvda run`). Does nothing where a fork is not
    safe (can_fork)."""
    for role in roles:
        if role not in _prestarted and can_fork():
            if not _prestarted:
                atexit.register(_kill_unused)
            _prestarted[role] = WriterProcess(role)


def take_prestarted(role: str) -> WriterProcess | None:
    """The prestarted child of this role, handed over once, if it is still running (one
    that has died is reaped: the caller makes do without it)."""
    process = _prestarted.pop(role, None)
    return process if process is not None and process.alive() else None


def _kill_unused() -> None:
    for process in _prestarted.values():
        process.kill()
    _prestarted.clear()


def _child(role: str, channel: Channel, region: mmap.mmap, mask: set) -> None:
    """The writer process: never returns (os._exit, so that no atexit handler and no
    flush of the parent's inherited buffers runs here). It is forked with SIGINT and
    SIGTERM blocked, ignores them (Ctrl-C reaches the whole group: the parent decides
    when to stop), then restores the parent's mask."""
    code = 1
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)
        code = _serve(role, channel, region)
    except BaseException:  # noqa: BLE001 - the parent sees the exit code
        code = 1
    finally:
        os._exit(code)


def _serve(role: str, channel: Channel, region: mmap.mmap) -> int:
    """Import what the role needs (beside the parent), wait for the sink's arguments
    ("open": their pickled size in the region and where the ring starts), open the sink,
    then replay the slots the parent reports "filled" (after their "layout"; in blocks,
    SlotRing.batches) and answer how many are "consumed"; at end of file close the sink.
    Failures go to the parent as ("error", stage, reason), stage "open", "write" or
    "close"."""
    os.environ.setdefault("MUJOCO_GL", "disable")  # in case anything imports MuJoCo
    stage = "open"
    try:
        from tvda_mj.config.error_text import first_line
        from tvda_mj.sinks.slot_ring import SlotRing

        if role == "rrd":
            from tvda_mj.sinks import layouts, scene  # noqa: F401 - imported now
            from tvda_mj.sinks.recording import RerunSink as open_sink
        else:
            from tvda_mj.sinks.csv_file import CsvFile as open_sink
    except BaseException as err:  # noqa: BLE001 - e.g. a broken installation
        channel.tell("error", stage, f"{type(err).__name__}: {err}".splitlines()[0])
        return 1
    message = channel.receive()
    if message is None:  # the run does not write this file after all
        return 0
    _, nbytes, ring_offset = message
    path, columns, kwargs = pickle.loads(region[:nbytes])
    try:
        sink = open_sink(path, columns, **kwargs)
    except Exception as err:  # noqa: BLE001 - e.g. an unwritable path
        channel.tell("error", stage, first_line(err))
        return 1
    stage = "write"
    ring, done = None, 0
    try:  # until end of file: the run's end, or a parent that died (every slot it told of)
        while (message := channel.receive()) is not None:
            if message[0] == "layout":
                ring = SlotRing(region, ring_offset, len(columns), message[1])
                continue
            for rows, times_s, fields in ring.batches(done, message[1]):  # as the calls
                if rows is not None:
                    sink.write_rows(rows)
                if fields is not None:
                    sink.observe_batch(times_s, fields)
            done = message[1]
            channel.tell("consumed", done)
        stage = "close"
        sink.close()
    except Exception as err:  # noqa: BLE001 - the parent reports it
        channel.tell("error", stage, first_line(err))
        if stage == "write":
            try:
                sink.close()  # what was written so far
            except Exception:  # noqa: BLE001 - the first failure is the one reported
                pass
        return 1
    return 0
