"""`tvda efficiency` (tvda_mj.tools.efficiency): the cost of a delivered rear wheel-torque
difference per torque-vectoring driveline, on short runs (3 s, the last 1 s averaged).

The fixtures run the measurement once with lossy gears (every kind, every case) and once
with lossless gears and no bearing drag (the three kinds on the straight).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from tvda_mj.cli import main
from tvda_mj.config.params import RPM_PER_RAD_S
from tvda_mj.sinks.csv_file import read_telemetry
from tvda_mj.tools.efficiency import CASES, KINDS, EfficiencyOptions, run_efficiency

SHORT = {"duration_s": 3.0, "window_s": 1.0}


@pytest.fixture(scope="module")
def lossy(tmp_path_factory):
    out = tmp_path_factory.mktemp("efficiency") / "lossy"
    path, document = run_efficiency(EfficiencyOptions(**SHORT), out)
    return path, document


@pytest.fixture(scope="module")
def lossless(tmp_path_factory):
    out = tmp_path_factory.mktemp("efficiency") / "lossless"
    options = EfficiencyOptions(eta=1.0, bearing_drag=0.0, cases=("straight",), **SHORT)
    return run_efficiency(options, out)


def _window(path: Path, result: dict, tag: str = "matched") -> tuple[dict, dict]:
    """(the run's params, its logged channels' means over the averaging window)."""
    run_dir = path.parent / result["runs"][tag]["run"]
    params = json.loads((run_dir / "params.json").read_text())["params"]
    header, rows = read_telemetry(run_dir / "telemetry.csv")
    col = {n: rows[:, i] for i, n in enumerate(header)}
    w = col["time_s"] >= col["time_s"][-1] - SHORT["window_s"] - 1e-9
    means = {n: float(np.mean(v[w])) for n, v in col.items()}
    for side in ("left", "right", "housing"):
        key = f"{side}_shaft_speed_rpm" if side != "housing" else "housing_speed_rpm"
        means[f"{side}_rad_s"] = means[key] / RPM_PER_RAD_S
    return params, means


def test_clutch_slip_heat_is_clutch_torque_times_slip_speed(lossy):
    """clutch_tvd, straight, the matched run: the clutch part of the drive loss (the clutch
    loss energy's growth over the window) = the mean of sum over sides of
    T_c (r w_housing - w_side), from the run's own logged channels (within 0.5 %)."""
    path, document = lossy
    result = document["results"]["clutch_tvd"]["straight"]["runs"]["matched"]
    run_dir = path.parent / result["run"]
    r = json.loads((run_dir / "params.json").read_text())["params"]["driveline"][
        "clutch_tvd_overdrive"]
    header, rows = read_telemetry(run_dir / "telemetry.csv")
    col = {n: rows[:, i] for i, n in enumerate(header)}
    w = col["time_s"] >= col["time_s"][-1] - SHORT["window_s"] - 1e-9
    housing = col["housing_speed_rpm"][w] / RPM_PER_RAD_S
    heat = sum(col[f"{side}_clutch_torque_Nm"][w]
               * (r * housing - col[f"{side}_shaft_speed_rpm"][w] / RPM_PER_RAD_S)
               for side in ("left", "right"))
    assert result["clutch_W"] > 1000.0  # the clutch is slipping under its torque
    assert result["clutch_W"] == pytest.approx(float(np.mean(heat)), rel=5e-3)


@pytest.mark.parametrize("kind", KINDS)
def test_delivered_difference_is_the_requested_one_after_scaling(lossy, kind):
    """Every case: the matched run's delivered T_left - T_right is the target (within 1 %)."""
    for case, result in lossy[1]["results"][kind].items():
        assert result["delivered_dT_Nm"] == pytest.approx(result["target_dT_Nm"], rel=1e-2), case


def test_lossless_tvda_costs_under_5_percent_of_the_clutch_unit(lossless):
    """eta = 1, no drag: the TVDa's cost of dT (its TV motor nearly at rest) is < 5 % of the
    clutch superposition unit's (whose clutch slips at (r - 1) w_housing)."""
    tvda = lossless[1]["results"]["tvda"]["straight"]["cost_of_dT_W"]
    clutch = lossless[1]["results"]["clutch_tvd"]["straight"]["cost_of_dT_W"]
    assert clutch > 1000.0
    assert abs(tvda) < 0.05 * clutch


def test_lossless_clutch_unit_heats_its_clutch_by_dt_times_its_slip(lossless):
    """eta = 1, no drag, straight: only the right clutch slips, carrying T_c = |dT|
    (T_left - T_right = T_cl - T_cr, driveline_theory.clutch_tvd_shaft_torques), so the
    cost of dT's clutch part is |dT| (r w_housing - w_right) = (r - 1) |dT| w_housing less
    |dT| times the right side's lead over the housing: the speeds are the matched run's,
    the clutch torque is not read. Measured -0.10 % (tolerance 0.5 %); the lead (the tyres'
    slip under +-250 N m) takes 12.7 % off (r - 1) |dT| w_housing, so that form alone
    would fail."""
    path, document = lossless
    result = document["results"]["clutch_tvd"]["straight"]
    params, m = _window(path, result)
    r = params["driveline"]["clutch_tvd_overdrive"]
    dt = abs(result["delivered_dT_Nm"])
    heat = dt * (r * m["housing_rad_s"] - m["right_rad_s"])
    assert dt == pytest.approx(500.0, rel=1e-6) and heat > 1000.0
    assert result["cost_of_dT_parts_W"]["clutches"] == pytest.approx(heat, rel=5e-3)


def test_lossless_clutch_units_cost_is_its_clutch_heat_through_the_main_motor(lossless):
    """eta = 1, no drag, straight: the main motor supplies the clutch heat P_c and the
    shafts' extra power dP (the tyres' slip under dT) at its efficiency eta_m, so the cost of
    dT = (P_c + dP) / eta_m - dP. Measured +0.18 % (tolerance 0.5 %; the car's kinetic
    energy, 0.18 km/h slower in the matched run's window, is the rest)."""
    path, document = lossless
    result = document["results"]["clutch_tvd"]["straight"]
    params, _ = _window(path, result)
    eta_m = params["main_motor"]["efficiency"]
    heat = result["cost_of_dT_parts_W"]["clutches"]
    d_shaft = result["runs"]["matched"]["shaft_W"] - result["runs"]["zero"]["shaft_W"]
    assert 0.0 < d_shaft < 0.5 * heat
    assert result["cost_of_dT_W"] == pytest.approx((heat + d_shaft) / eta_m - d_shaft,
                                                   rel=5e-3)


def test_lossless_twin_motors_cost_is_the_regenerating_motors_round_trip(lossless):
    """eta = 1, no drag, straight, twin motors at eta_m each: the mean wheel torque T0 and
    dT/2 either side, |dT|/2 > T0, so one motor regenerates. Against dT = 0 (both at T0):
    cost = (T0 + |dT|/2) w (1/eta_m - 1) + (|dT|/2 - T0) w (1 - eta_m) - 2 T0 w (1/eta_m - 1)
    = (|dT|/2 - T0) w (1/eta_m - eta_m), T0 and w the matched run's means. Measured
    +0.81 %, tolerance 2 %: the form takes one T0 and one w for both runs and both wheels,
    where the matched run's T0 is 2 % above the zero run's (44.6 against 43.7 N m, the
    tyres' slip under dT) and its wheels turn 2.6 % apart. It fails without T0 (+21 %),
    with eta_m 0.95 for 0.92 (-39 %), or with the regenerating motor losing
    |P| (1/eta_m - 1) instead of |P| (1 - eta_m) (about +4 %)."""
    path, document = lossless
    result = document["results"]["twin_motor"]["straight"]
    params, m = _window(path, result)
    eta_m = params["main_motor"]["efficiency"]
    half_dt = 0.5 * abs(result["delivered_dT_Nm"])
    t0 = 0.5 * (m["left_shaft_torque_Nm"] + m["right_shaft_torque_Nm"])
    w = 0.5 * (m["left_rad_s"] + m["right_rad_s"])
    assert half_dt == pytest.approx(250.0, rel=1e-6) and 0.0 < t0 < half_dt
    assert result["cost_of_dT_parts_W"]["gears"] == 0.0
    assert result["cost_of_dT_W"] == pytest.approx((half_dt - t0) * w * (1 / eta_m - eta_m),
                                                   rel=2e-2)


def test_efficiency_json_has_every_kind_and_case_with_its_figures(lossy):
    document = lossy[1]
    assert list(document) == ["options", "case_labels", "results"]
    assert list(document["results"]) == list(KINDS)
    for kind in KINDS:
        assert list(document["results"][kind]) == list(CASES)
        for result in document["results"][kind].values():
            assert list(result) == ["target_dT_Nm", "delivered_dT_Nm", "drive_loss_W",
                                    "drive_efficiency", "cost_of_dT_W", "cost_of_dT_parts_W",
                                    "runs"]
            assert list(result["cost_of_dT_parts_W"]) == ["gears", "clutches", "motors"]
            assert list(result["runs"]) == ["zero", "asked", "matched"]


@pytest.mark.parametrize("option, value", [
    ("--dt-Nm", "0"), ("--speed-kmh", "500"), ("--eta", "1.5"), ("--bearing-drag", "-1"),
    ("--duration-s", "1"), ("--window-s", "10"), ("--kinds", "tvda,open"),
    ("--cases", "slalom"), ("--jobs", "0")])
def test_bad_option_is_one_line_naming_it_exit_2_nothing_written(tmp_path, capsys, option,
                                                                 value):
    out = tmp_path / "efficiency"
    code = main(["efficiency", "--out", str(out), option, value])
    err = capsys.readouterr().err
    assert (code, len(err.splitlines())) == (2, 1)
    assert option in err and value in err
    assert not out.exists()


def test_existing_output_needs_force(tmp_path, capsys):
    """A marked efficiency directory is not replaced without --force (exit 2, one line)."""
    out = tmp_path / "efficiency"
    out.mkdir()
    (out / ".tvda-efficiency").write_text('{"kind": "efficiency", "tvda_version": "x"}')
    (out / "efficiency.json").write_text("{}")
    code = main(["efficiency", "--out", str(out), "--kinds", "tvda", "--cases", "straight",
                 "--duration-s", "3", "--window-s", "1"])
    err = capsys.readouterr().err
    assert (code, len(err.splitlines()), "--force" in err) == (2, 1, True)
    assert (out / "efficiency.json").read_text() == "{}"


def test_nothing_delivered_is_a_one_line_run_error_exit_1(tmp_path, capsys, monkeypatch):
    """An asked run that delivers no torque difference (here every run measures dT = 0):
    no matched request can be made, so exit 1 with one line, not a ZeroDivisionError."""
    from types import SimpleNamespace

    from tvda_mj.run import loop
    from tvda_mj.tools import efficiency

    monkeypatch.setattr(loop, "run", lambda scenario, options: SimpleNamespace(
        status="ok", run_dir=tmp_path, summary={}))
    monkeypatch.setattr(efficiency, "window_means", lambda run_dir, window_s: {"dT_Nm": 0.0})
    code = main(["efficiency", "--out", str(tmp_path / "efficiency"), "--kinds", "tvda",
                 "--cases", "straight", "--duration-s", "3", "--window-s", "1"])
    err = capsys.readouterr().err.strip().splitlines()
    assert (code, len(err)) == (1, 1) and "delivered 0 N m" in err[0]


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("case", tuple(CASES))
def test_drive_loss_is_the_sum_of_motor_gear_and_clutch_losses(lossy, kind, case):
    """Energy balance of the drive in the matched run's window: electrical power in less the
    half shafts' power out (drive_loss_W) = the motors' own loss (electrical less their
    mechanical power) + the gear and clutch losses of the ledger, each measured on its own;
    the drive's kinetic energy barely changes at the held speed (2 %)."""
    r = lossy[1]["results"][kind][case]["runs"]["matched"]
    assert r["drive_loss_W"] == pytest.approx(r["motor_W"] + r["gear_W"] + r["clutch_W"],
                                              rel=2e-2)
