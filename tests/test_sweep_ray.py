"""Sweeps on a Ray cluster (a local one of 2 CPUs): the same files as the process executor.

Skipped when Ray is not installed (`pip install .[cluster]`). One small grid of three
short points, one cluster for the module: Ray's start-up costs seconds.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

ray = pytest.importorskip("ray", reason="Ray is not installed: pip install .[cluster] "
                          "(the Ray executor's tests need it)")

from tvda_mj.run.executors import RayExecutor  # noqa: E402
from tvda_mj.run.sweep import parse_grid, read_sweep, run_sweep, sweep_exit_code  # noqa: E402

REPO = Path(__file__).resolve().parent.parent
SCENARIO = REPO / "scenarios/speed_principle.toml"
BASE = ["scenario.duration_s=1.2", "scenario.summary_times_s=[1.2]",
        "inputs.left_shaft_speed_rpm=[[0,0],[0.5,500]]",
        "inputs.right_shaft_speed_rpm=[[0,0],[0.5,540]]"]
GRID = ["params.driveline.k=3,4,5.5"]
TIMING_FIELDS = ("wall_s", "real_time_factor", "wall_breakdown_s")
"""summary.json's wall-clock figures: the only ones that differ from run to run."""


@pytest.fixture(scope="module")
def cluster():
    ray.init(num_cpus=2, include_dashboard=False, logging_level="warning")
    yield
    ray.shutdown()


@pytest.fixture(scope="module")
def sweeps(cluster, tmp_path_factory):
    """The same sweep through Ray and through local processes."""
    out = tmp_path_factory.mktemp("ray_sweeps")
    grid = parse_grid(GRID)
    on_ray = run_sweep(SCENARIO, grid, out / "ray", executor=RayExecutor(), progress=False,
                       overrides=BASE)
    local = run_sweep(SCENARIO, grid, out / "process", jobs=2, progress=False, overrides=BASE)
    return on_ray, local


def _without_timing(summary_path: Path) -> dict:
    summary = json.loads(summary_path.read_text(encoding="utf-8"))
    return {k: v for k, v in summary.items() if k not in TIMING_FIELDS}


def test_every_point_ran_ok_on_the_cluster(sweeps):
    on_ray, _ = sweeps
    rows = read_sweep(on_ray)
    assert [r["status"] for r in rows] == ["ok"] * 3
    assert sweep_exit_code(on_ray) == 0


def test_telemetry_is_byte_identical_to_the_process_executor(sweeps):
    on_ray, local = sweeps
    rows = read_sweep(local)
    assert len(rows) == 3
    for row in rows:
        name = row["point"]
        a = (on_ray.parent / name / "telemetry.csv").read_bytes()
        b = (local.parent / name / "telemetry.csv").read_bytes()
        assert a == b, name


def test_summary_and_params_match_the_process_executor_but_for_timing(sweeps):
    on_ray, local = sweeps
    rows = read_sweep(local)
    assert len(rows) == 3
    for row in rows:
        name = row["point"]
        assert _without_timing(on_ray.parent / name / "summary.json") == \
            _without_timing(local.parent / name / "summary.json"), name
        assert (on_ray.parent / name / "params.json").read_bytes() == \
            (local.parent / name / "params.json").read_bytes(), name


def test_sweep_csv_matches_the_process_executor_but_for_timing(sweeps):
    on_ray, local = sweeps
    drop = lambda rows: [{k: v for k, v in r.items() if k not in TIMING_FIELDS}  # noqa: E731
                         for r in rows]
    rows = read_sweep(local)
    assert len(rows) == 3
    assert drop(read_sweep(on_ray)) == drop(rows)


def test_sweep_json_reports_each_points_cost_against_its_physics(sweeps):
    """sweep.json: per point its worker's wall time and its steps' (the physics) from
    summary.json's wall_breakdown_s, measured in the Ray worker."""
    on_ray, _ = sweeps
    doc = json.loads((on_ray.parent / "sweep.json").read_text(encoding="utf-8"))
    assert doc["executor"] == "RayExecutor" and doc["points_run"] == 3
    assert len(doc["per_point"]) == 3
    for p in doc["per_point"]:
        summary = json.loads((on_ray.parent / p["point"] / "summary.json").read_text())
        assert p["steps_wall_s"] == summary["wall_breakdown_s"]["steps"]
        assert p["point_wall_s"] > p["steps_wall_s"] > 0.0
