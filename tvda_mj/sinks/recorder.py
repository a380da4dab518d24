"""The recorder process: a forked child that writes recording.rrd while the run steps.

This module is light on purpose (the standard library only): the `tvda` console script
imports it before numpy, MuJoCo or the rest of tvda_mj, so that `prestart` can fork the
recorder at the very start of a `tvda run` that records. The child then imports Rerun,
MuJoCo and the scene code (0.4-0.6 s of Python) on the second core while the parent
imports, builds the model and steps; tvda_mj.sinks.recording_process.ForkedRerunSink
takes it when the run opens its recording (or forks one then, where none was
prestarted). An unused prestarted child is killed at exit: it has opened nothing.

What the two processes share, made before the fork:
- a region of anonymous shared memory (REGION_BYTES; pages cost memory only once they
  are touched): the RerunSink's arguments, then the ring of telemetry slots;
- a socket pair (Channel): small messages both ways, each a pickled tuple behind its
  8-byte length (parent -> child: "open", "layout", "filled"; child -> parent: "opened",
  "consumed", "error", "closed"); end of file means the other side is done.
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
"""Shared memory of one recorder, in bytes: the open message (the pickled model, ~1 MB
for the car) and the ring of slots after it (~20 000 slots of the car's rows and poses)."""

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


class RecorderProcess:
    """The parent's handle on a forked recorder child: its pid, the shared region and the
    channel to it. The child runs `_record`."""

    def __init__(self) -> None:
        self.region = mmap.mmap(-1, REGION_BYTES, flags=mmap.MAP_SHARED)
        parent_sock, child_sock = socket.socketpair()
        pid = os.fork()
        if pid == 0:  # the child: never returns
            parent_sock.close()
            _child(Channel(child_sock), self.region)
        child_sock.close()
        self.pid = pid
        self.channel = Channel(parent_sock)
        self._exit_code: int | None = None

    def wait(self) -> int:
        """Reap the child (once); its exit code."""
        if self._exit_code is None:
            _, status = os.waitpid(self.pid, 0)
            self._exit_code = os.waitstatus_to_exitcode(status)
            self.channel.sock.close()
        return self._exit_code

    def kill(self) -> None:
        """Stop a child that has not been given a recording, and reap it."""
        if self._exit_code is None:
            try:
                os.kill(self.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            self.wait()


_prestarted: RecorderProcess | None = None


def prestart() -> None:
    """Fork the recorder now, before this process imports anything heavy (the console
    script calls this first for a `tvda run` that will record). Does nothing where a fork
    is not safe (can_fork)."""
    global _prestarted
    if _prestarted is None and can_fork():
        _prestarted = RecorderProcess()
        atexit.register(_kill_unused)


def take_prestarted() -> RecorderProcess | None:
    """The prestarted recorder, handed over once (None if there is none)."""
    global _prestarted
    process, _prestarted = _prestarted, None
    return process


def _kill_unused() -> None:
    if _prestarted is not None:
        _prestarted.kill()


def _child(channel: Channel, region: mmap.mmap) -> None:
    """The recorder process: never returns (os._exit, so that no atexit handler and no
    flush of the parent's inherited buffers runs here)."""
    code = 1
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C reaches the whole group:
        signal.signal(signal.SIGTERM, signal.SIG_IGN)  # the parent decides when to stop
        code = _record(channel, region)
    except BaseException:  # noqa: BLE001 - the parent sees the exit code
        code = 1
    finally:
        os._exit(code)


def _record(channel: Channel, region: mmap.mmap) -> int:
    """Import what a recording needs, wait for the RerunSink's arguments ("open", their
    pickled size in the region), open it, then replay the slots the parent reports
    "filled" (after their "layout") and answer how many are "consumed"; at end of file
    close the recording. Failures go to the parent as ("error", stage, reason)."""
    os.environ.setdefault("MUJOCO_GL", "disable")  # before mujoco: no OpenGL probing
    from tvda_mj.config.error_text import first_line
    from tvda_mj.sinks import layouts, scene  # noqa: F401 - imported now, beside the parent
    from tvda_mj.sinks.recording import RerunSink
    from tvda_mj.sinks.slot_ring import SlotRing

    message = channel.receive()
    if message is None:  # the run does not record after all
        return 0
    _, nbytes, ring_offset = message
    path, columns, kwargs = pickle.loads(region[:nbytes])
    try:
        sink = RerunSink(path, columns, **kwargs)
    except Exception as err:  # noqa: BLE001 - e.g. an unwritable path
        channel.tell("error", "open", first_line(err))
        return 1
    channel.tell("opened")
    ring, done = None, 0
    try:  # until end of file: the run's end, or a parent that died (every slot it told of)
        while (message := channel.receive()) is not None:
            if message[0] == "layout":
                ring = SlotRing(region, ring_offset, len(columns), message[1])
                continue
            for i in range(done, message[1]):
                for is_row, t_s, item in ring.calls(i):
                    if is_row:
                        sink.write(item)
                    else:
                        sink.observe(t_s, item)
            done = message[1]
            channel.tell("consumed", done)
    except Exception as err:  # noqa: BLE001 - the parent reports it
        channel.tell("error", "write", first_line(err))
        sink.close()  # what was written so far
        return 1
    try:
        sink.close()
    except Exception as err:  # noqa: BLE001 - e.g. a full disk
        channel.tell("error", "close", first_line(err))
        return 1
    channel.tell("closed")
    return 0
