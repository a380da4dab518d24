"""Running a standard's procedure: many variants of one scenario, in parallel.

A procedure (tvda_mj.maneuvers.standards) asks for runs as changes to the
maneuver scenario's TOML (a nested dict merged over the file's, then validated
like any scenario), batch by batch: a later batch may depend on what an
earlier one measured (the sine with dwell's amplitude A, the lane change's
speed steps). Each run writes an ordinary run directory under
`<out>/<maneuver name>/<controller>/<run name>/`; the procedure reads its
telemetry back by channel name.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from tvda_mj.config.maneuver_keys import maneuver_settings
from tvda_mj.config.scenario import validate
from tvda_mj.run.sweep import ProcessExecutor
from tvda_mj.sinks.csv_file import read_telemetry

def merged(base: dict[str, Any], changes: dict[str, Any]) -> dict[str, Any]:
    """base with changes merged in, tables recursively, other values replaced (a copy)."""
    out = copy.deepcopy(base)
    for key, value in changes.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merged(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


@dataclass
class RunOutcome:
    """One run of a procedure: its status, summary, directory and telemetry."""

    name: str
    status: str
    message: str
    run_dir: Path
    summary: dict[str, Any] = field(default_factory=dict)
    _columns: dict[str, np.ndarray] | None = None

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def __getitem__(self, channel: str) -> np.ndarray:
        """A channel of the run's telemetry (time_s included), read on first use."""
        if self._columns is None:
            header, rows = read_telemetry(self.run_dir / "telemetry.csv")
            self._columns = {name: rows[:, i] for i, name in enumerate(header)}
        return self._columns[channel]


def run_task(task: dict[str, Any]) -> dict[str, Any]:
    """Worker: validate one variant and run it; never raises for a failed run."""
    from tvda_mj.run.loop import RunOptions, run

    out = {"name": task["name"], "status": "error", "message": "", "summary": {}}
    try:
        scenario = validate(task["raw"], task["origin"])
        result = run(scenario, RunOptions(out_dir=Path(task["out_dir"]), force=True,
                                          rerun=task["rerun"], progress=False,
                                          kernel=task["kernel"]))
        out.update(status=result.status, message=result.summary.get("message", ""),
                   summary={k: result.summary.get(k) for k in (
                       "max_speed_kmh", "final_speed_kmh", "main_motor_energy_J",
                       "tv_motor_energy_J", "brake_energy_J", "final", "kernel",
                       "gear_loss_energy_J", "clutch_loss_energy_J")})
    except KeyboardInterrupt:
        out["status"], out["message"] = "interrupted", "interrupted before the run started"
    except Exception as err:  # noqa: BLE001 - the procedure reports it
        out["message"] = f"{type(err).__name__}: {err}"
    return out


class ManeuverContext:
    """What a procedure sees: the scenario (TOML dict), its [maneuver] table (`table` as
    written, `settings` its standard's keys checked, defaults filled in: --quick's where
    they differ, tvda_mj.config.maneuver_keys), the run options, and `run_batch` to run
    variants of it for one controller.

    Raises:
        ParameterError: a [maneuver] table its standard's keys refuse.
    """

    def __init__(self, raw: dict[str, Any], origin: str, out_dir: Path, *, controller: str,
                 jobs: int = 1, rerun: bool = False, kernel: str = "auto", quick: bool = False,
                 progress=None):
        self.raw, self.origin = raw, origin
        self.table: dict[str, Any] = dict(raw.get("maneuver", {}))
        self.settings = maneuver_settings(self.table, quick)
        self.controller = controller
        self.out_dir = Path(out_dir)
        self.jobs, self.rerun, self.kernel, self.quick = jobs, rerun, kernel, quick
        self.progress = progress
        self.runs: list[RunOutcome] = []

    def run_batch(self, variants: list[tuple[str, dict[str, Any]]]) -> list[RunOutcome]:
        """Run each (name, changes) variant of the scenario; outcomes in the same order."""
        tasks = []
        for name, changes in variants:
            raw = merged(self.raw, changes)
            raw.pop("maneuver", None)
            raw = merged(raw, {"scenario": {"name": name}})
            tasks.append({"name": name, "raw": raw, "origin": self.origin,
                          "out_dir": str(self.out_dir.resolve()), "rerun": self.rerun,
                          "kernel": self.kernel})
        if self.jobs > 1 and len(tasks) > 1:
            results = {r["name"]: r for r in ProcessExecutor(self.jobs).map(run_task, tasks)}
        else:
            results = {}
            for task in tasks:
                results[task["name"]] = run_task(task)
                if self.progress is not None:
                    self.progress(task["name"], results[task["name"]]["status"])
        outcomes = [RunOutcome(name=n, status=results[n]["status"],
                               message=results[n]["message"], run_dir=self.out_dir / n,
                               summary=results[n]["summary"]) for n, _ in variants]
        if self.jobs > 1 and self.progress is not None:
            for o in outcomes:
                self.progress(o.name, o.status)
        self.runs += outcomes
        return outcomes
