"""The `tvda` console script (and `python -m tvda_mj`): writer processes, then tvda_mj.cli.

A `tvda run` starts its writer processes first, once this process has imported numpy
(which all of them need: forked, the children share it) and before MuJoCo and the rest
of tvda (tvda_mj.sinks.recorder.prestart): one for telemetry.csv and, when the run
writes recording.rrd, one for that, whose import of Rerun then runs beside this
process's imports, model build and steps on the second core. The arguments are only glanced at here
(`writer_roles`); tvda_mj.cli parses them, and a child that the run does not use after
all (bad input, say) is stopped at exit.

When `tvda run` is done (its outputs written and closed, its stdout and stderr flushed,
the atexit handlers run), the process ends at once (`os._exit`) instead of having
Python free every object and module one by one. This skips what only an interpreter's
own shutdown does: joining non-daemon threads (tvda run starts none), profilers and
tracers that write at exit (so under `sys.setprofile` / `sys.settrace`, e.g.
`python -m cProfile -m tvda_mj run ...`, the process ends the usual way), and Python's
exit code 120 for a stdout that cannot be flushed at exit (a failed flush here is
ignored: the run's outputs are its files).
"""

from __future__ import annotations

import atexit
import os
import sys

_NOT_RECORDING = ("--no-rrd", "--spawn", "--connect")
"""`tvda run` options under which the run writes no recording file of its own (a live
viewer is opened in place)."""


def writer_roles(argv: list[str]) -> tuple[str, ...]:
    """The writer processes these arguments look like they need (tvda_mj.sinks.recorder
    ROLES): ("csv", "rrd") for a `tvda run` writing recording.rrd, ("csv",) for one that
    does not, () for anything else or help. A guess: an option abbreviated to 4
    characters or more, as argparse allows, counts; a wrong guess only costs a child
    that is stopped unused, or a fork when the sink opens."""
    if argv[:1] != ["run"]:
        return ()
    names = [arg.split("=", 1)[0] for arg in argv[1:]]
    if any(n == "-h" or (len(n) >= 3 and "--help".startswith(n)) for n in names):
        return ()
    if any(len(n) >= 4 and o.startswith(n) for n in names for o in _NOT_RECORDING):
        return ("csv",)
    return ("csv", "rrd")


def main(argv: list[str] | None = None) -> int:
    """Entry point of the `tvda` console script (argv None: sys.argv, and this is the
    process's program: a `tvda run` then ends the process itself when done)."""
    program = argv is None
    argv = sys.argv[1:] if argv is None else argv
    if roles := writer_roles(argv):
        import numpy  # noqa: F401 - imported once, for this process and its writers

        from tvda_mj.sinks.recorder import prestart

        prestart(roles)
    from tvda_mj.cli import main as cli_main

    code = cli_main(argv)
    if program and argv[:1] == ["run"] and sys.getprofile() is None and sys.gettrace() is None:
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
