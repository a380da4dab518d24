"""Design-study figures: maneuver sweeps drawn against their swept parameter.

`tvda report RUNS` finds every maneuver sweep in RUNS (`RUNS/<sweep>/sweep.csv` beside a
sweep.json of kind "maneuver", `tvda sweep` over a maneuver scenario) and draws

- `study_<sweep name>.png`: the standard's metrics (one panel each, its limit dashed)
  against the swept parameter, one line per value of the other swept parameters. The
  parameter on the horizontal axis is the TV motor's peak torque when it is swept, else
  the swept parameter with the most values. A grid value that is a table
  (`params.tv_motor = {peak_torque_Nm = 90.0, peak_power_W = 5000.0}`) counts as each of
  its numbers (params.tv_motor.peak_torque_Nm, ...).
- `study_pareto_<sine with dwell sweep>.png`, when a sine-with-dwell sweep and a lane-change
  sweep over the same grid are both there (the two halves of
  scenarios/study_tv_motor_*.toml): per point its TV motor peak torque, its stability
  margin in the sine with dwell (the smaller of 35 % - the yaw-rate ratio at 1.0 s and
  20 % - the ratio at 1.75 s, in percentage points; >= 0 passes them) and the TV motor
  energy of the sine with dwell (at its final amplitude, the standard's hardest runs).
  Points that pass both tests (sine with dwell passed, and the lane change passed at its
  entry speed, the passive car's best) are filled; the Pareto front of those (no other
  passing point has less torque, as much margin and less energy) is joined by a line,
  and the smallest passing motor is named in the title (`study_answer`).

Only sweep.csv and the first point's maneuver.json are read: a figure needs no run.
"""

from __future__ import annotations

import csv
import json
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tvda_mj.maneuvers.metrics import (LATERAL_DISPLACEMENT_LIMIT_M,
                                       YAW_RATE_RATIO_1_0S_LIMIT_PCT,
                                       YAW_RATE_RATIO_1_75S_LIMIT_PCT)
from tvda_mj.tools.plotting import new_figure

SWD = "fmvss126_sine_with_dwell"
DLC = "iso3888_2_double_lane_change"

METRICS: dict[str, tuple[tuple[str, str, float, float | None, str | None], ...]] = {
    SWD: (("yaw_rate_ratio_1_0s_pct", "yaw-rate ratio 1.0 s (%)", 1.0,
           YAW_RATE_RATIO_1_0S_LIMIT_PCT, "<="),
          ("yaw_rate_ratio_1_75s_pct", "yaw-rate ratio 1.75 s (%)", 1.0,
           YAW_RATE_RATIO_1_75S_LIMIT_PCT, "<="),
          ("lateral_displacement_m", "lateral displacement (m)", 1.0,
           LATERAL_DISPLACEMENT_LIMIT_M, ">="),
          ("tv_motor_energy_J", "TV motor energy (kJ)", 1e-3, None, None)),
    DLC: (("max_passing_speed_kmh", "highest speed passed (km/h)", 1.0, None, None),
          ("tv_motor_energy_J", "TV motor energy (kJ)", 1e-3, None, None)),
}
"""Per standard, the panels of its study figure: (sweep.csv column, axis label, scale,
the standard's limit or None, which side of it passes)."""

TORQUE_TAIL = "peak_torque_Nm"
POWER_TAIL = "peak_power_W"


@dataclass
class StudySweep:
    """One maneuver sweep: its rows, the swept parameters as numbers, its standard."""

    name: str
    path: Path
    standard: str
    controller: str
    entry_speed_kmh: float | None
    rows: list[dict[str, str]]
    params: list[dict[str, float]]
    """Per row, each swept number by dotted key (tables flattened)."""

    def varying(self) -> list[str]:
        keys = list(self.params[0]) if self.params else []
        return [k for k in keys if len({p[k] for p in self.params}) > 1]

    def x_key(self) -> str | None:
        varying = self.varying()
        torque = [k for k in varying if k.endswith(TORQUE_TAIL)]
        if torque:
            return torque[0]
        return max(varying, key=lambda k: len({p[k] for p in self.params}), default=None)

    def value(self, i: int, column: str) -> float | None:
        return _number(self.rows[i].get(column, ""))


def _number(text: str) -> float | None:
    if text in ("", None):
        return None
    if text in ("true", "false"):
        return 1.0 if text == "true" else 0.0
    try:
        return float(text)
    except ValueError:
        return None


def _flatten(key: str, text: str) -> dict[str, float]:
    """A sweep.csv grid cell as numbers by dotted key (a table gives each of its numbers)."""
    try:
        value = tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return {}
    if isinstance(value, dict):
        return {f"{key}.{k}": float(v) for k, v in value.items()
                if isinstance(v, (int, float)) and not isinstance(v, bool)}
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return {key: float(value)}
    return {}


def load_study_sweep(sweep_dir: Path) -> StudySweep | None:
    """A maneuver sweep's data, or None if sweep_dir is not one (or is unreadable)."""
    try:
        info = json.loads((sweep_dir / "sweep.json").read_text(encoding="utf-8"))
        with open(sweep_dir / "sweep.csv", encoding="utf-8", newline="") as f:
            reader = csv.DictReader(f)
            rows = list(reader)
            header = reader.fieldnames or []
    except (OSError, ValueError):
        return None
    if info.get("kind") != "maneuver" or not rows or "status" not in header:
        return None
    grid = header[1:header.index("status")]
    document = None
    for row in rows:
        try:
            document = json.loads((sweep_dir / row["point"] / "maneuver.json").read_text())
            break
        except (OSError, ValueError):
            continue
    if document is None:
        return None
    params = []
    for row in rows:
        p: dict[str, float] = {}
        for key in grid:
            p.update(_flatten(key, row[key]))
        params.append(p)
    entry = None
    try:
        source = tomllib.loads(Path(document["source"]).read_text(encoding="utf-8"))
        entry = source.get("maneuver", {}).get("start_speed_kmh")
    except (OSError, KeyError, tomllib.TOMLDecodeError):
        pass
    return StudySweep(name=sweep_dir.name, path=sweep_dir, standard=document["standard"],
                      controller=next(iter(document["results"]), "?"),
                      entry_speed_kmh=entry, rows=rows, params=params)


def find_study_sweeps(runs_dir: Path) -> list[StudySweep]:
    """Every maneuver sweep directly under runs_dir, by name."""
    out = []
    for info in sorted(Path(runs_dir).glob("*/sweep.json")):
        sweep = load_study_sweep(info.parent)
        if sweep is not None:
            out.append(sweep)
    return out


def _label(key: str) -> str:
    return key.removeprefix("params.")


def _series(sweep: StudySweep, x_key: str) -> dict[str, list[int]]:
    """Row indices by the values of the other swept parameters (one line each), x sorted."""
    others = [k for k in sweep.varying() if k != x_key and not (
        x_key.endswith(TORQUE_TAIL) and k.rsplit(".", 1)[0] == x_key.rsplit(".", 1)[0])]
    groups: dict[str, list[int]] = {}
    for i, p in enumerate(sweep.params):
        name = ", ".join(f"{_label(k)} = {p[k]:g}" for k in others) or sweep.controller
        groups.setdefault(name, []).append(i)
    for idx in groups.values():
        idx.sort(key=lambda i: sweep.params[i][x_key])
    return groups


COLORS = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b")


def draw_metrics(sweep: StudySweep, path: Path) -> Path | None:
    """study_<sweep>.png: each metric of the standard against the swept parameter."""
    x_key = sweep.x_key()
    panels = [p for p in METRICS.get(sweep.standard, ())
              if any(sweep.value(i, p[0]) is not None for i in range(len(sweep.rows)))]
    if x_key is None or not panels:
        print(f"skipped {path.name}: no swept number or no metric of {sweep.standard}")
        return None
    fig, axes = new_figure(rows=len(panels), figsize=(7.0, 1.9 * len(panels) + 1.2), sharex=True)
    groups = _series(sweep, x_key)
    for ax, (column, label, scale, limit, side) in zip(axes, panels):
        for color, (name, idx) in zip(COLORS * 4, groups.items()):
            xs = [sweep.params[i][x_key] for i in idx]
            ys = [sweep.value(i, column) for i in idx]
            ys = [math.nan if y is None else y * scale for y in ys]
            ax.plot(xs, ys, "o-", color=color, label=name, markersize=4)
            bad = [(x, y) for x, y, i in zip(xs, ys, idx) if sweep.rows[i]["status"] != "ok"]
            if bad:
                ax.plot(*zip(*bad), "x", color=color, markersize=7)
        if limit is not None:
            ax.axhline(limit, color="black", linestyle="--", linewidth=1.0,
                       label=f"limit ({side} {limit:g})")
        if column == "max_passing_speed_kmh" and sweep.entry_speed_kmh is not None:
            ax.axhline(sweep.entry_speed_kmh, color="black", linestyle=":", linewidth=1.2,
                       label=f"entry speed {sweep.entry_speed_kmh:g} km/h")
        ax.set_ylabel(label, fontsize=8.5)
    axes[-1].set_xlabel(_label(x_key))
    axes[0].set_title(f"{sweep.name}: {sweep.standard}, controller {sweep.controller}",
                      fontsize=10)
    handles, labels = [], []
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    fig.legend(handles, labels, loc="outside lower center", ncols=min(4, len(handles)))
    fig.savefig(path, format="png", metadata={"Software": None})
    return path


def _same_grid(a: StudySweep, b: StudySweep) -> bool:
    return sorted(map(_key, a.params)) == sorted(map(_key, b.params))


def _key(p: dict[str, float]) -> tuple:
    return tuple(sorted(p.items()))


def study_points(swd: StudySweep, dlc: StudySweep) -> list[dict[str, Any]]:
    """The joined points of a sine-with-dwell and a lane-change sweep over one grid:
    parameters, margin (percentage points), passes, energies (J), in the SWD's order."""
    lane = {_key(p): i for i, p in enumerate(dlc.params)}
    out = []
    for i, p in enumerate(swd.params):
        j = lane.get(_key(p))
        if j is None:
            continue
        r1, r175 = swd.value(i, "yaw_rate_ratio_1_0s_pct"), swd.value(i, "yaw_rate_ratio_1_75s_pct")
        margin = None if r1 is None or r175 is None else min(
            YAW_RATE_RATIO_1_0S_LIMIT_PCT - r1, YAW_RATE_RATIO_1_75S_LIMIT_PCT - r175)
        passed_swd = swd.rows[i]["status"] == "ok" and swd.rows[i].get("passed") == "true"
        speed = dlc.value(j, "max_passing_speed_kmh")
        entry = dlc.entry_speed_kmh
        passed_dlc = dlc.rows[j]["status"] == "ok" and speed is not None and (
            entry is None or speed >= entry)
        out.append({"params": p, "margin_pct": margin, "passed_swd": passed_swd,
                    "passed_dlc": passed_dlc, "passed": passed_swd and passed_dlc,
                    "swd_energy_J": swd.value(i, "tv_motor_energy_J"),
                    "dlc_energy_J": dlc.value(j, "tv_motor_energy_J"),
                    "dlc_speed_kmh": speed})
    return out


def _torque(p: dict[str, float]) -> float | None:
    return next((v for k, v in p.items() if k.endswith(TORQUE_TAIL)), None)


def _power(p: dict[str, float]) -> float | None:
    return next((v for k, v in p.items() if k.endswith(POWER_TAIL)), None)


def pareto_front(points: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The passing points no other passing point dominates (torque <=, margin >=,
    energy <=, one of them strictly), by torque."""
    ok = [q for q in points if q["passed"] and _torque(q["params"]) is not None
          and q["margin_pct"] is not None and q["swd_energy_J"] is not None]

    def objectives(q):
        return (_torque(q["params"]), -q["margin_pct"], q["swd_energy_J"])

    front = [q for q in ok if not any(
        all(a <= b for a, b in zip(objectives(o), objectives(q)))
        and objectives(o) != objectives(q) for o in ok)]
    return sorted(front, key=objectives)


def study_answer(points: list[dict[str, Any]]) -> dict[str, Any] | None:
    """The smallest TV motor (peak torque; ties: least energy) that passes both tests."""
    ok = [q for q in points if q["passed"] and _torque(q["params"]) is not None]
    if not ok:
        return None
    best = min(ok, key=lambda q: (_torque(q["params"]), q["swd_energy_J"] or 0.0))
    return {**best, "peak_torque_Nm": _torque(best["params"]),
            "peak_power_W": _power(best["params"])}


def draw_pareto(swd: StudySweep, dlc: StudySweep, path: Path) -> Path | None:
    """study_pareto_<swd sweep>.png: torque vs stability margin vs energy (see module)."""
    points = [q for q in study_points(swd, dlc) if _torque(q["params"]) is not None]
    if not points:
        print(f"skipped {path.name}: the sweeps share no point with a TV motor peak torque")
        return None
    fig, axes = new_figure(rows=2, figsize=(7.0, 6.4), sharex=True)
    energies = [q["swd_energy_J"] * 1e-3 for q in points if q["swd_energy_J"] is not None]
    lo, hi = (min(energies), max(energies)) if energies else (0.0, 1.0)
    from matplotlib.colors import Normalize

    norm = Normalize(vmin=lo, vmax=hi if hi > lo else lo + 1.0)
    others = [k for k in swd.varying() if not k.endswith(TORQUE_TAIL)
              and not k.endswith(POWER_TAIL) and not k.endswith("rated_power_W")]
    markers = ("o", "s", "^", "D", "v", "P")
    values = sorted({tuple(q["params"][k] for k in others) for q in points})
    scatter = None
    for marker, value in zip(markers * 4, values):
        group = [q for q in points if tuple(q["params"][k] for k in others) == value]
        name = ", ".join(f"{_label(k)} = {v:g}" for k, v in zip(others, value)) or "points"
        for passed in (True, False):
            sel = [q for q in group if q["passed"] == passed and q["margin_pct"] is not None
                   and q["swd_energy_J"] is not None]
            if not sel:
                continue
            xs = [_torque(q["params"]) for q in sel]
            cs = [q["swd_energy_J"] * 1e-3 for q in sel]
            style = ({"c": cs, "cmap": "viridis", "norm": norm, "edgecolors": "black"}
                     if passed else {"facecolors": "none", "edgecolors": "0.4"})
            label = name + ("" if passed else " (fails)")
            drawn = axes[0].scatter(xs, [q["margin_pct"] for q in sel], marker=marker, s=36,
                                    label=label, **style)
            axes[1].scatter(xs, cs, marker=marker, s=36, **style)
            scatter = drawn if passed else scatter
    front = pareto_front(points)
    if front:
        fx = [_torque(q["params"]) for q in front]
        axes[0].plot(fx, [q["margin_pct"] for q in front], "-", color="black", linewidth=0.9,
                     label="Pareto front (passing)")
        axes[1].plot(fx, [q["swd_energy_J"] * 1e-3 for q in front], "-", color="black",
                     linewidth=0.9)
    axes[0].axhline(0.0, color="black", linestyle="--", linewidth=1.0,
                    label="FMVSS 126 limit (margin 0)")
    axes[0].set_ylabel("stability margin (% points)", fontsize=8.5)
    axes[1].set_ylabel("TV motor energy, sine\nwith dwell (kJ)", fontsize=8.5)
    axes[1].set_xlabel("TV motor peak torque (N m)")
    answer = study_answer(points)
    if answer is None:
        verdict = "no point passes both tests"
    else:
        extra = ", ".join(f"{_label(k)} = {answer['params'][k]:g}" for k in others)
        power = answer["peak_power_W"]
        verdict = (f"smallest passing: {answer['peak_torque_Nm']:g} N m"
                   + (f", {power / 1e3:.2f} kW" if power else "")
                   + (f" ({extra})" if extra else "")
                   + f", margin {answer['margin_pct']:.1f} % points"
                   + f", {answer['swd_energy_J'] / 1e3:.1f} kJ")
    entry = f" at {dlc.entry_speed_kmh:g} km/h" if dlc.entry_speed_kmh else ""
    axes[0].set_title(f"TV motor study: sine with dwell and lane change{entry}, "
                      f"controller {swd.controller}\n{verdict}", fontsize=10)
    if scatter is not None:
        fig.colorbar(scatter, ax=axes, label="TV motor energy (kJ)", shrink=0.8)
    axes[0].legend(fontsize=7, loc="best")
    fig.savefig(path, format="png", metadata={"Software": None})
    return path


def write_study_figures(runs_dir: Path, out_dir: Path) -> list[Path]:
    """Draw every maneuver sweep of runs_dir, and the Pareto figure of each sine-with-dwell
    sweep that has a lane-change sweep over the same grid. Returns the PNGs written."""
    sweeps = find_study_sweeps(runs_dir)
    if not sweeps:
        return []
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for sweep in sweeps:
        path = draw_metrics(sweep, out_dir / f"study_{sweep.name}.png")
        if path:
            written.append(path)
    for swd in (s for s in sweeps if s.standard == SWD):
        dlc = next((s for s in sweeps if s.standard == DLC and _same_grid(swd, s)), None)
        if dlc is None:
            continue
        path = draw_pareto(swd, dlc, out_dir / f"study_pareto_{swd.name}.png")
        if path:
            written.append(path)
            answer = study_answer(study_points(swd, dlc))
            print(f"study {swd.name} + {dlc.name}: " + (
                "no point passes both tests" if answer is None else
                f"smallest passing TV motor {answer['peak_torque_Nm']:g} N m"
                + (f", {answer['peak_power_W'] / 1e3:.2f} kW" if answer["peak_power_W"] else "")
                + f" ({', '.join(f'{_label(k)} = {v:g}' for k, v in answer['params'].items())}"
                f"), TV motor energy {answer['swd_energy_J'] / 1e3:.2f} kJ (sine with dwell), "
                f"{(answer['dlc_energy_J'] or 0.0) / 1e3:.2f} kJ (lane change)"))
    return written
