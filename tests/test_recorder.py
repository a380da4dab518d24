"""The writer processes of `tvda run` (tvda_mj.sinks.recorder, .forked_sink): which the
console script starts, that unused ones are stopped, that a dead one is replaced, that a
recording which cannot open is reported while the run still writes, and that the CSV
writer process writes the file CsvSink writes. That the recorder's recording equals one
opened in place is in test_telemetry.py."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from tvda_mj.console import writer_roles


@pytest.mark.parametrize("argv,roles", [
    (["run", "steer_tv_0"], ("csv", "rrd")),
    (["run", "s.toml", "--set", "a.b=1", "--force", "--out", "x"], ("csv", "rrd")),
    (["run", "s.toml", "--no-rrd"], ("csv",)),
    (["run", "s.toml", "--no-r"], ("csv",)),
    (["run", "s.toml", "--spawn"], ("csv",)),
    (["run", "s.toml", "--connect=rerun+http://h:1/proxy"], ("csv",)),
    (["run", "-h"], ()), (["run", "s.toml", "--help"], ()),
    (["list"], ()), (["check", "s.toml"], ()), ([], ()),
])
def test_the_console_script_starts_the_writers_a_command_needs(argv, roles):
    assert writer_roles(argv) == roles


def _script(code: str) -> str:
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout.strip()


def test_unused_prestarted_writers_are_killed_and_reaped_at_exit():
    """As on bad input: the process's atexit handlers stop both children (SIGKILL) and
    reap them, whatever they are importing."""
    out = _script("import atexit; from tvda_mj.sinks import recorder; "
                  "recorder.prestart(('csv', 'rrd')); "
                  "children = list(recorder._prestarted.values()); atexit._run_exitfuncs(); "
                  "print([c._exit_code for c in children])")
    assert out == "[-9, -9]"


def test_a_dead_prestarted_recorder_is_replaced_by_a_fork(tmp_path):
    """The prestarted child has died (killed here): the sink forks a new one and the
    recording is written."""
    path = tmp_path / "r.rrd"
    out = _script("import os, signal, time, numpy as np; from tvda_mj.sinks import recorder; "
                  "recorder.prestart(('rrd',)); os.kill(recorder._prestarted['rrd'].pid, "
                  "signal.SIGKILL); time.sleep(0.2); "
                  "from tvda_mj.sinks.recording_process import ForkedRerunSink; "
                  f"s = ForkedRerunSink({str(path)!r}, ['time_s', 'a'], recording_name='x'); "
                  "[s.write(np.array([0.01 * i, i])) for i in range(100)]; s.close(); print('ok')")
    assert out == "ok" and path.stat().st_size > 0


def test_a_recording_that_cannot_open_is_reported_while_rows_are_still_written(tmp_path):
    """The child's RerunSink raises (an argument it does not take) and the child ends: the
    next notification raises RecordingOpenError with the child's reason (read after it
    has gone), before close()."""
    import os

    from tvda_mj.sinks.forked_sink import NOTIFY_SLOTS
    from tvda_mj.sinks.recording_process import ForkedRerunSink, RecordingOpenError

    sink = ForkedRerunSink(tmp_path / "r.rrd", ["time_s", "a"], recording_name="x",
                           no_such_argument=1)
    os.waitid(os.P_PID, sink._process.pid, os.WEXITED | os.WNOWAIT)  # ended, not reaped
    with pytest.raises(RecordingOpenError, match="no_such_argument"):
        for _ in range(NOTIFY_SLOTS + 1):
            sink.write(np.array([0.0, 1.0]))
    with pytest.raises(RecordingOpenError):
        sink.close()


def test_the_csv_writer_process_writes_the_bytes_csvsink_writes(tmp_path, monkeypatch):
    """10 000 rows through a ring of a few hundred slots (it wraps around and the parent
    waits for the child) give the file the threaded CsvSink gives, byte for byte."""
    from tvda_mj.sinks import recorder
    from tvda_mj.sinks.csv_file import CsvSink
    from tvda_mj.sinks.csv_process import ForkedCsvSink

    monkeypatch.setattr(recorder, "REGION_BYTES", 1 << 14)
    rng = np.random.default_rng(3)
    rows = rng.normal(size=(10_000, 4)) * 10.0 ** rng.integers(-8, 12, size=(10_000, 4))
    rows[5] = [0.0, -0.0, np.inf, np.nan]
    columns = ["time_s", "a", "b", "c"]
    for sink in (CsvSink(tmp_path / "thread.csv", columns),
                 ForkedCsvSink(tmp_path / "process.csv", columns)):
        for row in rows:
            sink.write(row)
        sink.close()
    assert (tmp_path / "process.csv").read_bytes() == (tmp_path / "thread.csv").read_bytes()
