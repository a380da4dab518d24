"""The `tvda` console script (and `python -m tvda_mj`): tvda_mj.cli, after one thing.

A `tvda run` that writes recording.rrd starts its recorder process first, before this
process imports numpy, MuJoCo or the rest of tvda (tvda_mj.sinks.recorder.prestart):
the recorder's own import of Rerun then runs beside them on the second core. The
arguments are only glanced at here; tvda_mj.cli parses them, and a run that does not
record after all (or bad input) leaves the recorder unused: it is stopped at exit.

When `tvda run` is done (its outputs written and closed, its stdout and stderr flushed,
the atexit handlers run), the process ends at once (`os._exit`) instead of having
Python free every object and module one by one: 40-100 ms of a run of a few tenths of a
second, for nothing a user sees.
"""

from __future__ import annotations

import atexit
import os
import sys

_NOT_RECORDING = ("--no-rrd", "--spawn", "--connect", "--help")
"""`tvda run` options under which the run writes no recording file of its own (a live
viewer is opened in place) or does not run."""


def records(argv: list[str]) -> bool:
    """Whether these arguments look like a `tvda run` writing recording.rrd (a guess: an
    option abbreviated to 4 characters or more, as argparse allows, counts too)."""
    if argv[:1] != ["run"]:
        return False
    for arg in argv[1:]:
        name = arg.split("=", 1)[0]
        if name == "-h" or (len(name) >= 4 and any(o.startswith(name) for o in _NOT_RECORDING)):
            return False
    return True


def main(argv: list[str] | None = None) -> int:
    """Entry point of the `tvda` console script (argv None: sys.argv, and this is the
    process's program: a `tvda run` then ends the process itself when done)."""
    program = argv is None
    argv = sys.argv[1:] if argv is None else argv
    if records(argv):
        from tvda_mj.sinks.recorder import prestart

        prestart()
    from tvda_mj.cli import main as cli_main

    code = cli_main(argv)
    if program and argv[:1] == ["run"]:
        _exit_now(code)
    return code


def _exit_now(code: int) -> None:
    """End the process as Python would, without its teardown: atexit handlers run and
    the standard streams flushed first."""
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # e.g. a closed pipe: nothing more can be said
            pass
    os._exit(code)
