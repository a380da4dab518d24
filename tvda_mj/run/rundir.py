"""Output directories made safely: the one place that creates, and replaces, the
directories tvda writes (a run's `<out>/<scenario name>/`, a sweep's
`<out>/<sweep name>/`).

Every such directory carries a marker file written first thing when the
directory is made: `.tvda-run` in a run directory, `.tvda-sweep` in a sweep
directory, JSON such as

    {"kind": "run", "tvda_version": "0.1.0"}

`--force` (force=True) replaces only a directory that tvda wrote (see
`tvda_kind`: marked, or a run or sweep directory from before markers existed)
and an empty one. Any other existing non-empty directory, a file or a symbolic
link in the way is a one-line ScenarioError naming the path (exit code 2 in the
CLI), and nothing is touched. A sweep directory holds point run directories,
each marked as a run: replacing a marked sweep directory removes them with it.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path
from typing import TYPE_CHECKING, Any

from tvda_mj.resources import VERSION
from tvda_mj.config.error_text import first_line
from tvda_mj.config.scenario import ScenarioError

if TYPE_CHECKING:  # no import cycle with loop.py, which imports this module
    from tvda_mj.config.scenario import Scenario
    from tvda_mj.run.loop import RunOptions

MARKERS = {"run": ".tvda-run", "sweep": ".tvda-sweep", "maneuver": ".tvda-maneuver",
           "tire": ".tvda-tire", "efficiency": ".tvda-efficiency"}
"""Directory kind -> the name of its marker file."""

RUN_MARKER, SWEEP_MARKER = MARKERS["run"], MARKERS["sweep"]

LEGACY_RUN_FILES = frozenset({"summary.json", "params.json", "telemetry.csv"})
"""What a run directory written before markers existed must hold (tvda 0.1.0, e.g. left by
`make demo` in runs/)."""

LEGACY_RUN_OPTIONAL = frozenset({"recording.rrd", "summary.json.tmp", "params.json.tmp"})
"""What else such a run directory may hold; anything more and it is not taken for tvda's."""


def tvda_version() -> str:
    """The tvda_mj version that writes (tvda_mj.resources.VERSION)."""
    return VERSION


def write_json_atomic(path: Path, obj: Any) -> None:
    """Write JSON to a temporary file, then rename it into place."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(obj, indent=2, sort_keys=False) + "\n", encoding="utf-8")
    os.replace(tmp, path)


def write_marker(directory: Path, kind: str) -> None:
    """Mark `directory` as a tvda `kind` ("run" or "sweep") directory."""
    write_json_atomic(Path(directory) / MARKERS[kind],
                      {"kind": kind, "tvda_version": tvda_version()})


def read_marker(directory: Path) -> str | None:
    """The kind of the directory's valid marker ("run" or "sweep"), else None.

    A marker is valid when it is a JSON object whose "kind" matches its file name.
    """
    for kind, name in MARKERS.items():
        try:
            data = json.loads((Path(directory) / name).read_text(encoding="utf-8"))
        except (OSError, ValueError):
            continue
        if isinstance(data, dict) and data.get("kind") == kind:
            return kind
    return None


def _is_legacy_run(directory: Path) -> bool:
    """A run directory written before markers existed: summary.json, params.json and
    telemetry.csv as files, and nothing but recording.rrd or a JSON temporary besides."""
    try:
        entries = {p.name: p for p in directory.iterdir()}
    except OSError:
        return False
    return (LEGACY_RUN_FILES <= set(entries)
            and set(entries) <= LEGACY_RUN_FILES | LEGACY_RUN_OPTIONAL
            and all(entries[n].is_file() and not entries[n].is_symlink() for n in entries))


def _is_legacy_sweep(directory: Path) -> bool:
    """A sweep directory written before markers existed: a sweep.csv, and otherwise only
    point run directories (marked or legacy) and sweep.csv's temporary."""
    try:
        entries = list(directory.iterdir())
    except OSError:
        return False
    if not any(p.name == "sweep.csv" and p.is_file() for p in entries):
        return False
    for p in entries:
        if p.name in ("sweep.csv", "sweep.csv.tmp") and p.is_file() and not p.is_symlink():
            continue
        if p.is_dir() and not p.is_symlink() and tvda_kind(p) in ("run", "legacy run"):
            continue
        return False
    return True


def tvda_kind(directory: Path) -> str | None:
    """What tvda directory this is: "run" or "sweep" (marked), "legacy run" or "legacy
    sweep" (written before markers existed, recognised by their files), None: not tvda's.

    A legacy run directory holds exactly tvda 0.1.0's run files: summary.json,
    params.json and telemetry.csv, optionally recording.rrd (as `make demo` left them in
    runs/). A legacy sweep directory holds sweep.csv and only such run directories.
    """
    directory = Path(directory)
    kind = read_marker(directory)
    if kind is not None:
        return kind
    if _is_legacy_run(directory):
        return "legacy run"
    if _is_legacy_sweep(directory):
        return "legacy sweep"
    return None


def _is_empty(directory: Path) -> bool:
    """No entries, or only a valid marker (a directory made and left before any result)."""
    names = [p.name for p in directory.iterdir()]
    return not names or (set(names) <= set(MARKERS.values()) and read_marker(directory) is not None)


def check_output_dir(path: Path, kind: str, *, force: bool) -> bool:
    """Whether `make_output_dir(path, kind, force=force)` would replace a directory
    (True) or make or reuse an empty one (False); reads only, touches nothing.

    Raises:
        ScenarioError: one line naming the path, when it would refuse: a file or a
            symbolic link in the way, a non-empty directory tvda did not write (with or
            without force), one it did write without force, or one it cannot read.
    """
    path = Path(path)
    label = f"a {kind} directory"
    try:
        for parent in path.parents:  # the nearest existing ancestor must be a directory
            if parent.exists() or parent.is_symlink():
                if not parent.is_dir():
                    raise ScenarioError(f"--out {path.parent}: {parent} is not a directory; "
                                        f"cannot make {label} in it")
                break
        if path.is_symlink():
            if path.is_dir() and _is_empty(path):
                return False
            raise ScenarioError(f"{path}: is a symbolic link; tvda does not replace it (even "
                                f"with --force): remove it or choose another --out")
        if not path.exists():
            return False
        if not path.is_dir():
            raise ScenarioError(f"{path}: exists and is not a directory; tvda writes {label} "
                                f"there: remove it or choose another --out")
        if _is_empty(path):
            return False
        found = tvda_kind(path)
        if found is None:
            raise ScenarioError(f"{path}: exists and was not written by tvda (no {MARKERS[kind]} "
                                f"marker); tvda does not replace it, even with --force: "
                                f"choose another --out or scenario.name")
    except OSError as err:
        raise ScenarioError(f"{path}: cannot read it ({first_line(err)})") from None
    if not force:
        raise ScenarioError(f"{path}: a tvda {found} directory with results exists; pass "
                            "--force to overwrite it or --out DIR to write elsewhere")
    return True


def make_output_dir(path: Path, kind: str, *, force: bool) -> Path:
    """Make `path` an empty `kind` ("run" or "sweep") directory holding only its marker.

    An existing directory is replaced only when it is empty, or tvda wrote it and force
    is given (see check_output_dir; the check is made again here, right before).

    Raises:
        ScenarioError: one line naming the path: refused (nothing is touched), or a file
            system error (the parent is a file, permission denied, ...).
    """
    path = Path(path)
    replace = check_output_dir(path, kind, force=force)
    try:
        if replace:
            shutil.rmtree(path)
        path.mkdir(parents=True, exist_ok=True)
        write_marker(path, kind)
    except OSError as err:
        raise ScenarioError(f"--out {path.parent}: cannot make the {kind} directory {path} "
                            f"({first_line(err)})") from None
    return path


def prepare_run_dir(scenario: "Scenario", options: "RunOptions") -> Path:
    """The run directory `<options.out_dir>/<scenario.name>`, made empty and marked.

    An existing one is replaced only with options.force and only if tvda wrote it: it
    holds a `.tvda-run` (or `.tvda-sweep`) marker, or it is a run directory from before
    markers existed (summary.json, params.json, telemetry.csv and optionally
    recording.rrd, nothing else; see tvda_kind).

    Raises:
        ScenarioError: if it exists with results and --force was not given, if it is
            not tvda's (nothing is touched then), or it cannot be made.
    """
    return make_output_dir(Path(options.out_dir) / scenario.name, "run", force=options.force)
