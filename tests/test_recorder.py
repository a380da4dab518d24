"""The recorder process of `tvda run` (tvda_mj.sinks.recorder, .recording_process): when
the console script starts it, that an unused one does not outlive its parent, and that a
recording which cannot open is reported while the run still writes. That its recording
equals one opened in place is in test_telemetry.py."""

from __future__ import annotations

import os
import subprocess
import sys
import time

import numpy as np
import pytest

from tvda_mj.console import records


@pytest.mark.parametrize("argv", [["run", "steer_tv_0"], ["run", "s.toml", "--set", "a.b=1"],
                                  ["run", "s.toml", "--force", "--out", "x"]])
def test_a_run_writing_its_recording_starts_the_recorder_first(argv):
    assert records(argv)


@pytest.mark.parametrize("argv", [["run", "s.toml", "--no-rrd"], ["run", "s.toml", "--no-r"],
                                  ["run", "s.toml", "--spawn"],
                                  ["run", "s.toml", "--connect=rerun+http://h:1/proxy"],
                                  ["run", "-h"], ["list"], ["check", "s.toml"], []])
def test_a_command_without_a_recording_file_starts_no_recorder(argv):
    assert not records(argv)


def test_an_unused_prestarted_recorder_ends_with_its_parent():
    """The parent exits without a run (as on bad input): its recorder, still importing
    Rerun, is stopped and reaped at exit, not left behind."""
    script = ("from tvda_mj.sinks import recorder; recorder.prestart(); "
              "print(recorder._prestarted.pid)")
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 0, proc.stderr
    with pytest.raises(ProcessLookupError):
        os.kill(int(proc.stdout), 0)


def test_a_recording_that_cannot_open_is_reported_while_rows_are_still_written(tmp_path):
    """The child's RerunSink raises (an argument it does not take): a write raises
    RecordingOpenError as soon as the child has said so, before close()."""
    from tvda_mj.sinks.recording_process import NOTIFY_SLOTS, ForkedRerunSink, RecordingOpenError

    sink = ForkedRerunSink(tmp_path / "r.rrd", ["time_s", "a"], recording_name="x",
                           no_such_argument=1)
    deadline = time.monotonic() + 60.0
    with pytest.raises(RecordingOpenError, match="no_such_argument"):
        while time.monotonic() < deadline:
            for _ in range(NOTIFY_SLOTS):
                sink.write(np.array([0.0, 1.0]))
            time.sleep(0.001)
    with pytest.raises(RecordingOpenError, match="no_such_argument"):
        sink.close()
    assert not (tmp_path / "r.rrd").exists()
