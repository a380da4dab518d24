"""tvda_mj.env: the car as a dm_env.Environment (the TV motor's torque is the action).

dm_env's own contract (EnvironmentTestMixin) for both tasks on short episodes, then the
environment's claims: determinism for a seed, independent random steering, truncation and
termination discounts, observations made of the sensors only, the action's bounds, and the
TVDa controller through the environment being the closed loop's own.
"""

from __future__ import annotations

import dataclasses
import unittest

import dm_env
import numpy as np
import pytest
from dm_env import test_utils

from tvda_mj import env as tvda_env
from tvda_mj.control.ecu import DRIVER_CHANNELS, SENSOR_CHANNELS, ClosedLoopPlant
from tvda_mj.control.yaw import make_yaw_controller
from tvda_mj.plants.vehicle import VehiclePlant

SHORT_S = 0.3  # 30 actions: the mixin's action sequences reach the end of an episode


class _Mixin(test_utils.EnvironmentTestMixin):
    task = ""

    def make_object_under_test(self):
        return tvda_env.load(self.task, seed=0, duration_s=SHORT_S)

    def make_action_sequence(self):
        rng = np.random.default_rng(1)
        spec = self.environment.action_spec()
        for _ in range(45):
            yield np.array(rng.uniform(spec.minimum, spec.maximum) * 0.1)


class YawTrackingEnvironmentTest(_Mixin, unittest.TestCase):
    task = "yaw_tracking"


class MuSplitLaunchEnvironmentTest(_Mixin, unittest.TestCase):
    task = "mu_split_launch"


def rollout(environment, actions):
    """Observations and rewards of one episode under a list of actions (stops at LAST)."""
    step = environment.reset()
    observations, rewards = [step.observation], []
    for action in actions:
        step = environment.step(action)
        observations.append(step.observation)
        rewards.append(step.reward)
        if step.last():
            break
    return observations, rewards, step


@pytest.mark.parametrize("task", sorted(tvda_env.TASKS))
def test_the_same_seed_gives_the_same_episodes_bit_for_bit(task):
    actions = np.random.default_rng(3).uniform(-60.0, 60.0, 100)
    runs = []
    for _ in range(2):
        environment = tvda_env.load(task, seed=11, duration_s=1.0)
        runs.append([rollout(environment, actions)[:2] for _ in range(2)])  # two episodes
    (first_a, second_a), (first_b, second_b) = runs
    for (obs_a, rew_a), (obs_b, rew_b) in ((first_a, first_b), (second_a, second_b)):
        assert rew_a == rew_b and len(obs_a) == len(obs_b) == 101
        for a, b in zip(obs_a, obs_b):
            assert set(a) == set(b) == set(tvda_env.OBSERVATION_NAMES)
            assert all(np.array_equal(a[k], b[k]) for k in a)


def test_different_seeds_and_episodes_draw_different_steering():
    def steering(environment):
        observations, _, _ = rollout(environment, [0.0] * 150)
        return np.array([float(o["steering_wheel_angle_rad"]) for o in observations]), \
            environment.task.steering[2]
    seed_0 = tvda_env.load("yaw_tracking", seed=0, duration_s=1.5)
    seed_1 = tvda_env.load("yaw_tracking", seed=1, duration_s=1.5)
    measured_0, profile_0 = steering(seed_0)
    measured_1, profile_1 = steering(seed_1)
    assert not np.array_equal(profile_0, profile_1)
    assert np.abs(measured_0 - measured_1).max() > 0.01  # rad at the steering wheel
    _, profile_0_next = steering(seed_0)  # the next episode of the same environment
    assert not np.array_equal(profile_0, profile_0_next)
    # the robot steers within the linear range: at most 4 m/s^2 in the linear steady state
    assert 0.05 < np.abs(measured_0).max() < 0.6


def test_the_end_of_the_episode_truncates_with_discount_one():
    environment = tvda_env.load("yaw_tracking", seed=0, duration_s=SHORT_S)
    _, rewards, last = rollout(environment, [0.0] * 100)
    assert len(rewards) == 30 and last.last() and last.discount == 1.0
    assert environment.time_s == pytest.approx(SHORT_S)
    assert all(r <= 0.0 for r in rewards)
    assert environment.step(0.0).first()  # a step after the last one starts an episode


def test_a_spin_terminates_with_discount_zero():
    """The TV motor's full torque held: the car spins out in about half a second."""
    environment = tvda_env.load("yaw_tracking", seed=0, duration_s=2.0)
    peak = environment.action_spec().maximum
    _, rewards, last = rollout(environment, [peak] * 200)
    assert last.step_type is dm_env.StepType.LAST and last.discount == 0.0
    assert len(rewards) < 100
    assert abs(environment.true_state()["sideslip_angle_deg"]) > 15.0


def test_leaving_the_lane_terminates_with_discount_zero():
    """A TV torque pulling the launching car sideways, a lane of +-2 mm."""
    environment = tvda_env.load("mu_split_launch", seed=0, duration_s=3.0,
                                max_lateral_error_m=0.002)
    _, rewards, last = rollout(environment, [-150.0] * 300)
    assert last.last() and last.discount == 0.0 and len(rewards) < 300
    assert abs(environment.task.lateral_error_m(environment)) > 0.002
    assert abs(environment.true_state()["sideslip_angle_deg"]) < 15.0


@pytest.mark.parametrize("task", sorted(tvda_env.TASKS))
def test_observations_are_the_sensors_and_the_reference_only(task, monkeypatch):
    environment = tvda_env.load(task, seed=0, duration_s=0.5)
    spec = environment.observation_spec()
    assert tuple(spec) == tvda_env.OBSERVATION_NAMES
    assert not set(spec) & set(tvda_env.TRUE_STATE_NAMES)
    assert not [k for k in spec if k.startswith(("x_", "y_", "yaw_deg", "sideslip"))]
    assert spec["wheel_speed_rad_s"].shape == (4,)
    assert all(s.dtype == np.float64 and (s.shape == () or k == "wheel_speed_rad_s")
               for k, s in spec.items())
    actions = [30.0] * 50
    clean, _, _ = rollout(environment, actions)
    obs = clean[-1]
    assert float(obs["vehicle_speed_m_s"]) > 0.1 and float(obs["t_s"]) == pytest.approx(0.5)
    sensors = tvda_env.sensors_from_observation(obs)
    assert sensors == environment.sensors

    # every channel that is neither a sensor nor the driver's view poisoned with NaN on its
    # way out of the plant: the observations are what they were
    real = VehiclePlant.measure
    from tvda_mj.plants.vehicle import CHANNELS
    keep = {CHANNELS.index(c) for c in SENSOR_CHANNELS + DRIVER_CHANNELS}
    poison = np.array([i not in keep for i in range(len(CHANNELS))])
    assert poison.any()

    def poisoned(self, out):
        real(self, out)
        out[poison] = np.nan
    monkeypatch.setattr(VehiclePlant, "measure", poisoned)
    poisoned_run, _, _ = rollout(tvda_env.load(task, seed=0, duration_s=0.5), actions)
    assert len(clean) == len(poisoned_run) == 51  # the first observation and 50 steps
    for a, b in zip(clean, poisoned_run):
        assert set(a) == set(tvda_env.OBSERVATION_NAMES)
        assert all(np.array_equal(a[k], b[k]) for k in a)


def test_the_action_is_bounded_by_the_tv_motors_peak_torque():
    environment = tvda_env.load("yaw_tracking", seed=0, duration_s=SHORT_S)
    spec = environment.action_spec()
    environment.reset()
    peak = environment.params.tv_motor.peak_torque_Nm
    assert spec.shape == () and spec.dtype == np.float64
    assert (float(spec.minimum), float(spec.maximum)) == (-peak, peak) == (-540.0, 540.0)
    environment.step(np.array(2.0 * peak))
    assert environment.action_Nm == peak  # clipped
    with pytest.raises(ValueError):
        environment.step(np.nan)
    smaller = tvda_env.load("mu_split_launch", duration_s=SHORT_S,
                            params={"tv_motor": {"peak_torque_Nm": 300.0}})
    assert float(smaller.action_spec().maximum) == 300.0
    smaller.reset()
    assert smaller.params.tv_motor.peak_torque_Nm == 300.0


def test_the_tvda_controller_through_the_env_is_the_closed_loop():
    """The closed loop's TVDa controller fed with the observations: the trajectory of the
    ECU's own loop with params.control.yaw_controller = "tvda", bit for bit."""
    environment = tvda_env.load("yaw_tracking", seed=5, duration_s=1.5)
    step = environment.reset()
    params = environment.params
    controller = make_yaw_controller(
        dataclasses.replace(params, control=dataclasses.replace(params.control,
                                                                yaw_controller="tvda")),
        environment.control_timestep())
    yaw_rate, index = [], environment.index["yaw_rate_deg_s"]
    total = 0.0
    while not step.last():
        action = controller.step(tvda_env.sensors_from_observation(step.observation))
        step = environment.step(action.tv_motor_torque_Nm)
        yaw_rate.append(environment.row[index])
        total += step.reward
    scenario = environment.scenario
    ecu = dataclasses.replace(scenario, params=controller.params)
    plant = VehiclePlant(ecu)
    loop = ClosedLoopPlant(plant, ecu)
    row = np.zeros(len(plant.channels))
    reference = []
    for k in range(len(yaw_rate)):
        loop.advance_steps(k * 10, 10)
        plant.measure(row)
        reference.append(row[index])
    assert len(yaw_rate) == 150  # 1.5 s of 10 ms control steps
    assert np.array_equal(yaw_rate, reference)
    assert max(abs(r) for r in yaw_rate) > 1.0  # deg/s: the car turned


def test_the_tasks_and_their_options():
    assert set(tvda_env.TASKS) == {"yaw_tracking", "mu_split_launch"}
    with pytest.raises(ValueError, match="unknown"):
        tvda_env.load("cartpole")
    with pytest.raises(ValueError, match="yaw_controller"):
        tvda_env.load("yaw_tracking", params={"control": {"yaw_controller": "tvda"}})
    with pytest.raises(ValueError, match="profile"):
        tvda_env.load("yaw_tracking", profile="slalom")
    lane = tvda_env.load("yaw_tracking", seed=2, duration_s=SHORT_S, profile="lane_change")
    lane.reset()
    assert lane.task.steering[0] == "lane_change"
    assert lane.control_timestep() == 0.01
