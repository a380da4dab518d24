"""The drivelines of issue 14 in the car: every params.driveline.kind on the same reducer,
the gear losses and the clutches, against closed forms (tvda_mj/physics/driveline_losses.py,
tvda_mj/paper/driveline_theory.py) and the energy ledger.

The bench checks the same laws on the rig (tests/test_drivelines.py); here the claims are
that the car carries them: its wheels, tyres and road in place of the dynamometers. The
compiled step's bit identity with the Python one is tests/test_kernel.py's.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import drive, vehicle_scenario
from tvda_mj.config.params import DRIVELINE_KINDS, RPM_PER_RAD_S
from tvda_mj.config.scenario import ScenarioError
from tvda_mj.plants.vehicle import VehiclePlant

REPO = Path(__file__).resolve().parent.parent
SPLIT = {"mu_left": 0.2, "mu_right": 1.0}
LAUNCH = {"main_motor_torque_Nm": [[0.0, 0.0], [0.5, 60.0]]}
LOSSY = {"mesh_efficiency": 0.98, "bearing_drag_Nm_s_per_rad": 1e-4}


def run(duration_s: float, **kwargs) -> tuple[VehiclePlant, dict]:
    plant = VehiclePlant(vehicle_scenario(duration_s=duration_s, **kwargs))
    return plant, drive(plant, duration_s, every_s=0.01)


def rad_s(rows: dict, name: str) -> float:
    return rows[name][-1] / RPM_PER_RAD_S


@pytest.mark.parametrize("kind", DRIVELINE_KINDS)
def test_every_kind_drives_the_car_with_lossy_gears_and_its_ledger_closes(kind):
    """Each kind (passive: no clutch command, the twin motors' torques equal) accelerates the
    car from 40 km/h with eta = 0.98 and bearing drag: faster at the end, gear losses taken,
    and the energy balance closes to 0.1 % of the work in."""
    plant, rows = run(1.0, initial_speed_kmh=40.0, params={"driveline": {"kind": kind, **LOSSY}},
                      inputs={"main_motor_torque_Nm": [[0.0, 50.0]]})
    balance = plant.energy.balance()
    assert rows["speed_kmh"][-1] > 41.0
    assert balance["gear_loss_J"] > 0.01 * balance["main_motor_mech_J"]
    assert abs(balance["residual_fraction_of_work_in"]) < 1e-3


def test_energy_balance_closes_on_the_mu_split_with_an_lsd_and_lossy_gears():
    """Mu-split launch at 30 km/h with a plate LSD slipping, eta = 0.98 and bearing drag: the
    ledger (gear_loss_J and clutch_loss_J taken from the friction rows) closes to 0.1 %."""
    plant, _ = run(3.0, initial_speed_kmh=30.0, road=SPLIT,
                   params={"driveline": {"kind": "clutch_lsd", **LOSSY}},
                   inputs={"main_motor_torque_Nm": [[0.0, 0.0], [0.5, 100.0]]})
    balance = plant.energy.balance()
    assert balance["clutch_loss_J"] > 0.01 * balance["main_motor_mech_J"]
    assert balance["gear_loss_J"] > 0.01 * balance["main_motor_mech_J"]
    assert abs(balance["residual_fraction_of_work_in"]) < 1e-3
    summary = plant.summary({"speed_kmh": 0.0, "yaw_rate_deg_s": 0.0, "main_motor_energy_J": 0.0,
                             "tv_motor_energy_J": 0.0, "brake_energy_J": 0.0})
    assert summary["gear_loss_energy_J"] == balance["gear_loss_J"]
    assert summary["clutch_loss_energy_J"] == balance["clutch_loss_J"]


def test_gear_loss_is_the_lossy_gear_law_of_both_reducer_stages():
    """Open differential accelerating straight, eta = 0.98: stage 1 loses (1 - eta) of the
    power the motor passes on (its work less the rotor's kinetic energy gain), stage 2
    (1 - eta) of what stage 1 delivers less the second axle's gain (within 0.2 %: the
    bounds lag one step)."""
    plant, rows = run(2.0, initial_speed_kmh=50.0,
                      params={"driveline": {"kind": "open", "mesh_efficiency": 0.98}},
                      inputs={"main_motor_torque_Nm": [[0.0, 60.0]]})
    d, eta = plant.params.driveline, 0.98
    balance = plant.energy.balance()

    def kinetic_gain(inertia, channel):
        w0, w1 = rows[channel][0] / RPM_PER_RAD_S, rows[channel][-1] / RPM_PER_RAD_S
        return 0.5 * inertia * (w1 * w1 - w0 * w0)

    into_stage1 = balance["main_motor_mech_J"] - kinetic_gain(d.main_motor_rotor_inertia_kg_m2,
                                                              "main_motor_speed_rpm")
    into_stage2 = eta * into_stage1 - kinetic_gain(d.second_axle_inertia_kg_m2,
                                                   "second_axle_speed_rpm")
    expected = (1.0 - eta) * (into_stage1 + into_stage2)
    assert balance["gear_loss_J"] == pytest.approx(expected, rel=2e-3)


def test_open_differential_splits_the_torque_equally_on_the_mu_split():
    """The open differential on 0.2 / 1.0: both shafts carry the same torque (what the
    spinning low-mu wheel holds)."""
    _, rows = run(1.5, road=SPLIT, params={"driveline": {"kind": "open"}}, inputs=LAUNCH)
    left, right = rows["left_shaft_torque_Nm"][-1], rows["right_shaft_torque_Nm"][-1]
    assert left == pytest.approx(right, rel=1e-3)
    assert rows["rl_speed_rpm"][-1] > 1.1 * rows["rr_speed_rpm"][-1]


def test_locked_axle_turns_both_wheels_at_one_speed_on_the_mu_split():
    _, rows = run(1.5, road=SPLIT, params={"driveline": {"kind": "locked"}}, inputs=LAUNCH)
    assert rows["rl_speed_rpm"][-1] == pytest.approx(rows["rr_speed_rpm"][-1], rel=1e-5)
    assert rows["right_shaft_torque_Nm"][-1] > 2.0 * rows["left_shaft_torque_Nm"][-1]


def test_plate_lsd_locks_preload_plus_coefficient_times_the_input_torque():
    """Lossless plate LSD on the mu split: T_fast-side deficit T_right - T_left = preload +
    coefficient x |T_in|, with T_in the final drive's torque on the housing, i1 i2 T_m less
    what accelerates the reducer (within 1 %)."""
    plant, rows = run(1.5, road=SPLIT, params={"driveline": {"kind": "clutch_lsd"}},
                      inputs=LAUNCH)
    d = plant.params.driveline
    t_in = rows["shaft_torque_sum_Nm"][-1]  # = the housing's input less its own acceleration
    difference = rows["right_shaft_torque_Nm"][-1] - rows["left_shaft_torque_Nm"][-1]
    assert rows["rl_speed_rpm"][-1] > rows["rr_speed_rpm"][-1]  # slipping: the law applies
    assert difference == pytest.approx(d.lsd_preload_Nm + d.lsd_locking_coefficient * t_in,
                                       rel=1e-2)


def test_torsen_holds_its_bias_ratio_while_slipping():
    """Lossless Torsen on the mu split: T_right / T_left = torsen_bias_ratio (within 1 %)."""
    plant, rows = run(1.5, road=SPLIT, params={"driveline": {"kind": "torsen"}}, inputs=LAUNCH)
    assert rows["rl_speed_rpm"][-1] > rows["rr_speed_rpm"][-1]
    ratio = rows["right_shaft_torque_Nm"][-1] / rows["left_shaft_torque_Nm"][-1]
    assert ratio == pytest.approx(plant.params.driveline.torsen_bias_ratio, rel=1e-2)


def test_clutch_tvd_delivers_the_clutch_torque_and_heats_by_its_slip_power():
    """clutch_tvd at 60 km/h, 300 N m asked to the left: T_left - T_right = the clutch torque
    (300 N m), and the clutch's heat is T_c (r omega_housing - omega_left)."""
    plant, rows = run(1.5, initial_speed_kmh=60.0,
                      params={"driveline": {"kind": "clutch_tvd"}, "control": {"yaw_mode": "tvda"}},
                      inputs={"main_motor_torque_Nm": [[0.0, 30.0]],
                              "wheel_torque_difference_Nm": [[0.0, 0.0], [0.5, 300.0]]})
    r = plant.params.driveline.clutch_tvd_overdrive
    delivered = rows["left_shaft_torque_Nm"][-1] - rows["right_shaft_torque_Nm"][-1]
    assert delivered == pytest.approx(300.0, rel=1e-3)
    slip = r * rad_s(rows, "housing_speed_rpm") - rad_s(rows, "left_shaft_speed_rpm")
    assert rows["clutch_loss_power_W"][-1] == pytest.approx(300.0 * slip, rel=1e-3)


def test_clutch_tvd_without_commands_is_an_open_differential():
    _, rows = run(1.5, road=SPLIT, params={"driveline": {"kind": "clutch_tvd"}}, inputs=LAUNCH)
    assert rows["left_shaft_torque_Nm"][-1] == pytest.approx(rows["right_shaft_torque_Nm"][-1],
                                                             rel=1e-3)
    assert rows["clutch_loss_energy_J"][-1] == 0.0


def test_twin_motors_deliver_the_asked_wheel_torque_difference():
    """twin_motor at 60 km/h: the driver's torque split equally, +-dT / (2 i1 i2) on each
    motor: T_left - T_right = dT = 300 N m (within 0.1 %)."""
    _, rows = run(1.5, initial_speed_kmh=60.0,
                  params={"driveline": {"kind": "twin_motor"}, "control": {"yaw_mode": "tvda"}},
                  inputs={"main_motor_torque_Nm": [[0.0, 30.0]],
                          "wheel_torque_difference_Nm": [[0.0, 0.0], [0.5, 300.0]]})
    delivered = rows["left_shaft_torque_Nm"][-1] - rows["right_shaft_torque_Nm"][-1]
    assert delivered == pytest.approx(300.0, rel=1e-3)
    # the second motor (tv_motor_* channels) is the right wheel's: -15 N m = 30/2 - 300/18
    assert rows["tv_motor_torque_Nm"][-1] == pytest.approx(15.0 - 300.0 / 18.0, rel=1e-9)


@pytest.mark.parametrize("params, needle", [
    ({"driveline": {"kind": "open"}, "control": {"yaw_mode": "tvda"}},
     "params.control.yaw_mode = 'tvda': needs a torque-vectoring driveline"),
    ({"driveline": {"kind": "torsen"}, "control": {"yaw_controller": "tvda"}},
     "params.control.yaw_controller = 'tvda': needs a torque-vectoring driveline"),
    ({"driveline": {"kind": "twin_motor"}, "powertrain": {"main_drive": "engine"}},
     "params.driveline.kind = 'twin_motor': not with params.powertrain.main_drive = 'engine'"),
    ({"driveline": {"kind": "clutch_tvd"}, "control": {"tv_mode": "speed"}},
     "params.control.tv_mode = 'speed': needs params.driveline.kind = 'tvda'"),
], ids=["yaw_mode_passive", "controller_passive", "twin_engine", "tv_speed_no_tv"])
def test_a_setting_the_kind_cannot_work_with_is_a_one_line_error(params, needle):
    with pytest.raises(ScenarioError, match=needle) as err:
        vehicle_scenario(duration_s=0.1, params=params)
    assert "\n" not in str(err.value)


def test_cli_refuses_a_tv_input_on_a_kind_without_tv_motor_with_exit_2(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "tvda_mj", "run",
                           str(REPO / "scenarios/mu_split_tv_torque.toml"),
                           "--set", "params.driveline.kind=open", "--out", str(tmp_path)],
                          capture_output=True, text=True)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "inputs.tv_motor_torque_Nm" in lines[0] and "'open'" in lines[0]


def test_maneuver_compares_the_drivelines_with_their_drive_energies(tmp_path, capsys):
    """`tvda maneuver step_steer --drivelines open,twin_motor`: the passive kind runs only
    the controllers it can have; each result carries the drive's energies, the twin motors'
    electrical energy being both motors' (main + second)."""
    from tvda_mj.cli import main

    code = main(["maneuver", "step_steer", "--drivelines", "open,twin_motor", "--controllers",
                 "none,tvda", "--quick", "--out", str(tmp_path),
                 "--set", "params.driveline.mesh_efficiency=0.98"])
    assert code == 0
    document = json.loads((tmp_path / "step_steer__drivelines/drivelines.json").read_text())
    kinds = document["drivelines"]
    assert list(kinds["open"]["results"]) == ["none"]
    assert list(kinds["twin_motor"]["results"]) == ["none", "tvda"]
    twin = kinds["twin_motor"]["results"]["tvda"]
    assert twin["gear_loss_energy_J"] > 0.0
    assert twin["drive_electrical_energy_J"] == pytest.approx(
        twin["main_motor_energy_J"] + twin["tv_motor_energy_J"], rel=1e-12)
    assert "| twin_motor | tvda |" in capsys.readouterr().out


def test_maneuver_refuses_an_unknown_driveline_with_exit_2(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "tvda_mj", "maneuver", "step_steer",
                           "--drivelines", "open,spool", "--out", str(tmp_path)],
                          capture_output=True, text=True)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "--drivelines 'open,spool'" in lines[0]


def test_energy_balance_closes_with_the_tv_clutches_slipping_and_lossy_overdrives():
    """clutch_tvd delivering 300 N m at 60 km/h, eta = 0.98 (the overdrive stages' mesh
    losses on the housing, the clutch slip heat): the ledger closes to 0.1 %."""
    plant, _ = run(2.0, initial_speed_kmh=60.0,
                   params={"driveline": {"kind": "clutch_tvd", **LOSSY},
                           "control": {"yaw_mode": "tvda"}},
                   inputs={"main_motor_torque_Nm": [[0.0, 30.0]],
                           "wheel_torque_difference_Nm": [[0.0, 0.0], [0.5, 300.0]]})
    balance = plant.energy.balance()
    assert balance["clutch_loss_J"] > 0.05 * balance["main_motor_mech_J"]
    assert abs(balance["residual_fraction_of_work_in"]) < 1e-3


def test_a_tv_input_held_at_zero_is_accepted_without_a_tv_motor():
    """The paper's TV-off runs (tv_motor_torque_Nm = [[0, 0]]) run on every kind; a TV input
    that asks something is refused (test above)."""
    scenario = vehicle_scenario(duration_s=0.1, params={"driveline": {"kind": "torsen"}},
                                inputs={"tv_motor_torque_Nm": [[0.0, 0.0]]})
    assert scenario.params.driveline.kind == "torsen"


def test_esc_brakes_the_rear_wheel_on_a_passive_driveline():
    """yaw_mode 'esc' on the plate LSD: the asked -150 N m difference is a 150 N m brake on
    the left rear wheel (a passive kind's only yaw actuator)."""
    _, rows = run(1.0, initial_speed_kmh=50.0,
                  params={"driveline": {"kind": "clutch_lsd"}, "control": {"yaw_mode": "esc"}},
                  inputs={"main_motor_torque_Nm": [[0.0, 40.0]],
                          "wheel_torque_difference_Nm": [[0.0, 0.0], [0.3, -150.0]]})
    assert rows["rl_brake_torque_Nm"][-1] == pytest.approx(150.0, rel=1e-9)
    assert rows["rr_brake_torque_Nm"][-1] == 0.0


def _twin_motor_yaw_controller():
    from tvda_mj.config.params import ControlParams, DrivelineParams, Params
    from tvda_mj.control.yaw import make_yaw_controller
    p = Params(driveline=DrivelineParams(kind="twin_motor"),
               control=ControlParams(yaw_controller="tvda"))
    return p, make_yaw_controller(p, 0.01)


def _twin_motor_limit_at_standstill(main_Nm: float):
    """The params and the twin-motor yaw controller's torque-difference limit after one
    step at 20 m/s with both motors at standstill (envelope = peak torque)."""
    from tvda_mj.plants.signals import Sensors
    p, ctrl = _twin_motor_yaw_controller()
    w = 20.0 / p.vehicle.wheel_radius_m
    sensors = Sensors(t_s=0.0, yaw_rate_rad_s=0.0, longitudinal_accel_m_s2=0.0,
                      lateral_accel_m_s2=0.0, wheel_speed_rad_s=(w, w, w, w),
                      steering_wheel_angle_rad=0.0, main_motor_speed_rad_s=0.0,
                      tv_motor_speed_rad_s=0.0, vehicle_speed_m_s=20.0)
    ctrl.step(sensors, main_Nm)
    return p, ctrl.last.tv_motor_limit_Nm


@pytest.mark.parametrize("main_Nm", [0.0, 300.0, -300.0, 370.0, 400.0])
def test_twin_motor_yaw_capacity_is_what_the_driver_torque_leaves_of_the_motors(main_Nm):
    """twin_motor: each motor carries half the driver's torque, so the largest wheel-torque
    difference is 2 i1 i2 (T_peak - |T_main| / 2), floored at 0, with both motors at
    standstill (envelope = peak torque): 3330 N m at 0, 630 N m at +-300 N m, none at
    370 N m and beyond."""
    p, limit_Nm = _twin_motor_limit_at_standstill(main_Nm)
    d = p.driveline
    expected = 2.0 * d.i1 * d.i2 * max(d.twin_motor_peak_torque_Nm - abs(main_Nm) / 2.0, 0.0)
    assert limit_Nm == pytest.approx(expected, rel=1e-12, abs=1e-9)


def test_the_ecu_hands_the_driver_main_torque_to_the_yaw_controller():
    """Closed loop, twin_motor, yaw controller tvda, no driver: the main-motor torque the
    controller is told is the scenario's inputs.main_motor_torque_Nm (the car follows it)."""
    from tvda_mj.control.ecu import with_controllers
    scenario = vehicle_scenario(duration_s=0.05, initial_speed_kmh=60.0,
                                params={"driveline": {"kind": "twin_motor"},
                                        "control": {"yaw_controller": "tvda"}},
                                inputs={"main_motor_torque_Nm": [[0.0, 0.0], [0.1, 300.0]]})
    plant = with_controllers(VehiclePlant(scenario), scenario)
    plant.advance_steps(0, 51)
    assert plant.yaw.main_motor_torque_command_Nm == pytest.approx(150.0, rel=1e-12)


@pytest.mark.parametrize("main_Nm, capacity_Nm", [(0.0, 3330.0), (300.0, 630.0),
                                                  (-300.0, 630.0), (370.0, 0.0)])
def test_twin_motor_capacity_in_numbers(main_Nm, capacity_Nm):
    """The docstring's figures, written out: 2 x 9 x (185 - |T_main| / 2) N m, floored at 0;
    3330 N m at rest is i1 i2 x Table 2's 370 N m main motor (two half motors)."""
    p, limit_Nm = _twin_motor_limit_at_standstill(main_Nm)
    assert p.driveline.i1 * p.driveline.i2 * p.main_motor.peak_torque_Nm == 3330.0
    assert limit_Nm == pytest.approx(capacity_Nm, rel=1e-9, abs=1e-9)
