"""The car as a `dm_env.Environment`: the TV motor's torque is the action.

The environment (`TvdaEnvironment`) runs the car the way the closed loop of
tvda_mj.control.ecu does: a `ClosedLoopPlant` (the driver keeping the speed or the lane)
around a `VehiclePlant`, sampled at the scenario's control rate (100 Hz, ten 1 ms physics
steps a period, run by the compiled step). params.control.yaw_controller is "none" and
traction control "off", so the only TV command is the action. One `step(action)`:

1. holds the driver's setpoints of the last control call (steering, main motor, brakes)
   together with tv_motor_torque_Nm = action (N m, clipped to the TV motor's peak torque;
   the motor model clamps it further to its envelope at the motor's speed);
2. runs the physics for one control period (`VehiclePlant.advance_steps`);
3. calls the driver for the next period (`ClosedLoopPlant.control`), which reads the one
   telemetry row of the step; the observation, the reward and the termination come from
   that row and from the Sensors built from it.

So the action chosen from an observation at t acts over [t, t + period): an agent sits
exactly where the ECU's yaw controller sits (`tests/test_env.py` checks that the TVDa
controller through the environment reproduces the built-in closed loop bit for bit).

Observations (`OBSERVATION_NAMES`) are what the ECU sees, never the model's true state:
the fields of `Sensors` (float64; wheel_speed_rad_s of shape (4,), the others of shape
()) and the yaw-rate reference r_ref the yaw controllers compute from those sensors
(`YawRateReference`). Rewards and terminations may use the true state (the sideslip,
the car's place on the road), as a test engineer scoring the run would.

Episodes: each `reset` builds the scenario (its random parts drawn from the environment's
generator, seeded by `seed`) and a fresh plant, so episodes are independent and the same
seed gives the same sequence of episodes bit for bit. An episode ends at the end of its
duration (truncation, discount 1) or when the car spins or leaves the road (termination,
discount 0); a MuJoCo warning (a diverged step) terminates it too.

Tasks (`yaw_tracking`, `mu_split_launch`; their classes below document the reward).
"""

from __future__ import annotations

import collections
import dataclasses
import math
from typing import Any

import dm_env
import numpy as np
from dm_env import specs

from tvda_mj.config.params import DEG_PER_RAD, KMH_PER_M_S, Params, build_params
from tvda_mj.config.scenario import Scenario, validate
from tvda_mj.control.driver import Path
from tvda_mj.control.ecu import ClosedLoopPlant
from tvda_mj.control.reference import YawRateReference, steady_steering_wheel_angle_deg
from tvda_mj.plants.signals import Sensors
from tvda_mj.plants.vehicle import VehiclePlant

__all__ = ["SENSOR_NAMES", "OBSERVATION_NAMES", "TRUE_STATE_NAMES", "Task", "YawTracking",
           "MuSplitLaunch", "TvdaEnvironment", "sensors_from_observation", "steering_profile"]

SENSOR_NAMES = tuple(f.name for f in dataclasses.fields(Sensors))
"""The Sensors fields, in their order: the first observations."""

OBSERVATION_NAMES = (*SENSOR_NAMES, "yaw_rate_reference_rad_s")
"""Every observation, in order."""

TRUE_STATE_NAMES = ("x_m", "y_m", "yaw_deg", "sideslip_angle_deg", "lateral_velocity_m_s",
                    "longitudinal_velocity_m_s", "speed_kmh")
"""Channels of the model's true state: never observed (rewards and terminations may read
them)."""

TIMESTEP_S = 0.001
"""The physics step of every task (the paper's 1 ms)."""

CONTROL_RATE_HZ = 100.0
"""The control rate: one action per 10 ms (ten physics steps)."""

SIDESLIP_CHECK_SPEED_M_S = 2.0
"""Below this true speed the sideslip is not checked (atan2(v, u) of a car at rest means
nothing)."""


def sensors_from_observation(observation: dict[str, Any]) -> Sensors:
    """The `Sensors` an observation was made of (what a controller of tvda_mj.control reads)."""
    values = {name: float(observation[name]) for name in SENSOR_NAMES
              if name != "wheel_speed_rad_s"}
    wheels = tuple(float(w) for w in np.asarray(observation["wheel_speed_rad_s"]).ravel())
    return Sensors(wheel_speed_rad_s=wheels, **values)


class Task:
    """What an episode is: its scenario, reward and end (dm_control's Task in spirit).

    Subclasses set `name` and provide `raw_scenario`, `get_reward` and
    `get_termination`; `initialize_episode` runs after the plant is built.

    Attributes:
        duration_s: the episode's length (s); the last step truncates it.
        max_sideslip_deg: |sideslip at the CG| beyond which the car has spun (termination).
        params_overrides: extra {group: {field: value}} parameter overrides.
    """

    name = "task"

    def __init__(self, *, duration_s: float, max_sideslip_deg: float = 15.0,
                 params: dict[str, dict[str, Any]] | None = None):
        if not (math.isfinite(duration_s) and duration_s > 0.0):
            raise ValueError(f"duration_s = {duration_s!r}: must be > 0")
        self.duration_s = float(duration_s)
        self.max_sideslip_deg = float(max_sideslip_deg)
        self.params_overrides = {g: dict(t) for g, t in (params or {}).items()}
        control = self.params_overrides.get("control", {})
        for key, off in (("yaw_controller", "none"), ("traction_control", "off")):
            if control.get(key, off) != off:
                raise ValueError(f"params.control.{key} = {control[key]!r}: must stay {off!r} "
                                 "(the action is the only TV command)")

    def params_raw(self, rng: np.random.Generator) -> dict[str, dict[str, Any]]:
        """[params] of the scenario: the overrides, torque mode, no controllers, and the
        sensor noise's seed drawn from the episode's generator (noise, if any is set, differs
        from episode to episode and repeats for a seed)."""
        out = {g: dict(t) for g, t in self.params_overrides.items()}
        control = out.setdefault("control", {})
        control.update(tv_mode="torque", yaw_mode="direct", yaw_controller="none",
                       traction_control="off")
        out.setdefault("sensor_noise", {})["seed"] = int(rng.integers(2 ** 62))
        return out

    def base_raw(self, rng: np.random.Generator, *, initial_speed_kmh: float) -> dict[str, Any]:
        return {"scenario": {"name": f"env_{self.name}", "model": "vehicle",
                             "duration_s": self.duration_s, "timestep_s": TIMESTEP_S,
                             "log_rate_hz": CONTROL_RATE_HZ, "control_rate_hz": CONTROL_RATE_HZ,
                             "initial_speed_kmh": initial_speed_kmh},
                "params": self.params_raw(rng)}

    def raw_scenario(self, rng: np.random.Generator) -> dict[str, Any]:
        """The episode's scenario as a raw dict (what a TOML file would hold)."""
        raise NotImplementedError

    def initialize_episode(self, env: TvdaEnvironment, rng: np.random.Generator) -> None:
        """After the plant is built and the first control call made."""

    def get_reward(self, env: TvdaEnvironment) -> float:
        raise NotImplementedError

    def get_termination(self, env: TvdaEnvironment) -> float | None:
        """0.0 when the episode ends here with no future (discount 0), else None."""
        return None

    def spun(self, env: TvdaEnvironment) -> bool:
        """|sideslip_angle_deg| beyond max_sideslip_deg (above SIDESLIP_CHECK_SPEED_M_S)."""
        row, i = env.row, env.index
        return (row[i["speed_kmh"]] > SIDESLIP_CHECK_SPEED_M_S * KMH_PER_M_S
                and abs(row[i["sideslip_angle_deg"]]) > self.max_sideslip_deg)


def steering_profile(rng: np.random.Generator, params: Params, speed_m_s: float,
                     duration_s: float, kind: str = "random", *,
                     max_lateral_accel_m_s2: float = 4.0, sample_s: float = 0.01
                     ) -> tuple[str, np.ndarray, np.ndarray]:
    """A steering robot's smooth random steering-wheel profile (kind, times s, angles deg).

    The amplitude scale is the steering-wheel angle that gives max_lateral_accel_m_s2 in
    the passive car's linear steady state at speed_m_s, A = ratio (L + K V^2) a / V^2
    (`steady_steering_wheel_angle_deg`, V at least 1 m/s; the linear range of the tyres at
    4 m/s^2); each profile stays within +-A:

    * "sines": two or three sines of 0.2-1.0 Hz with random phases, their amplitudes a
      random split of 0.4-1.0 A, faded in over the first second (raised cosine);
    * "lane_change": one steering-wheel sine period (a lane change, either side) of
      0.4-1.0 A lasting 2-3.5 s, starting at 0.5-1.5 s, and, when it fits, the way back
      (the opposite period) after a 0.5-1.5 s hold: a double bump;
    * "random": one of the two, even odds.
    """
    if kind == "random":
        kind = "sines" if rng.random() < 0.5 else "lane_change"
    amplitude_deg = steady_steering_wheel_angle_deg(params, max(speed_m_s, 1.0),
                                                    max_lateral_accel_m_s2)
    t = np.arange(0.0, duration_s + 2.0 + 0.5 * sample_s, sample_s)
    if kind == "sines":
        n = int(rng.integers(2, 4))
        freq = rng.uniform(0.2, 1.0, n)
        phase = rng.uniform(0.0, 2.0 * math.pi, n)
        amp = rng.dirichlet(np.ones(n)) * rng.uniform(0.4, 1.0) * amplitude_deg
        angle = (amp[:, None] * np.sin(2.0 * math.pi * freq[:, None] * t + phase[:, None])
                 ).sum(axis=0)
        angle *= np.where(t < 1.0, 0.5 * (1.0 - np.cos(math.pi * np.minimum(t, 1.0))), 1.0)
    elif kind == "lane_change":
        sign = 1.0 if rng.random() < 0.5 else -1.0
        amp = sign * rng.uniform(0.4, 1.0) * amplitude_deg
        period, start, hold = rng.uniform(2.0, 3.5), rng.uniform(0.5, 1.5), rng.uniform(0.5, 1.5)
        angle = np.zeros_like(t)
        for a, t0 in ((amp, start), (-amp, start + period + hold)):
            on = (t >= t0) & (t <= t0 + period)
            angle[on] += a * np.sin(2.0 * math.pi * (t[on] - t0) / period)
    else:
        raise ValueError(f"steering profile {kind!r}: must be 'random', 'sines' or "
                         "'lane_change'")
    return kind, t, angle


class YawTracking(Task):
    """``yaw_tracking``: follow the yaw-rate reference at 80 km/h under a steering robot.

    The car rolls at speed_kmh (80 km/h) on a dry road (road_mu 1.0), the driver keeping the
    speed with the main motor and the brakes; a steering robot turns the wheel along a
    smooth random profile drawn at reset (`steering_profile`: sines or a lane change,
    within the linear range). duration_s 8 s (800 actions).

    Reward per step (rad/s, J):
        r = -(r_ref - r)^2 - energy_weight |T_tv omega_tv| dt
    with r_ref the observation's reference (`YawRateReference` of the sensors), r the true
    yaw rate, T_tv the action as applied (clipped), omega_tv the TV motor's measured speed
    at the end of the period, dt the control period. energy_weight = 1e-5 per J: 1 kJ of
    the TV motor's work (540 N m at 18.5 rad/s for 0.1 s) costs 0.01, what a 0.1 rad/s
    (5.7 deg/s) yaw-rate error costs for one step; the default TVDa controller spends about
    0.4 kJ in an 8 s episode, 1 % of its tracking cost.

    Termination (discount 0): |sideslip| > max_sideslip_deg (15 deg: spun), or the CG more
    than max_lateral_offset_m (4 m) beside the road: the path the reference car drives
    under the same steering (r_ref of the profile at speed_kmh, integrated from the car's
    start; `road`).
    """

    name = "yaw_tracking"

    def __init__(self, *, duration_s: float = 8.0, speed_kmh: float = 80.0,
                 road_mu: float = 1.0, profile: str = "random", energy_weight: float = 1e-5,
                 max_lateral_accel_m_s2: float = 4.0, max_sideslip_deg: float = 15.0,
                 max_lateral_offset_m: float = 4.0,
                 params: dict[str, dict[str, Any]] | None = None):
        super().__init__(duration_s=duration_s, max_sideslip_deg=max_sideslip_deg,
                         params=params)
        if profile not in ("random", "sines", "lane_change"):
            raise ValueError(f"profile = {profile!r}: must be 'random', 'sines' or "
                             "'lane_change'")
        self.speed_kmh = float(speed_kmh)
        self.road_mu = float(road_mu)
        self.profile = profile
        self.energy_weight = float(energy_weight)
        self.max_lateral_accel_m_s2 = float(max_lateral_accel_m_s2)
        self.max_lateral_offset_m = float(max_lateral_offset_m)
        self.steering: tuple[str, np.ndarray, np.ndarray] | None = None
        """This episode's steering profile (kind, times s, steering-wheel angles deg)."""
        self.road: Path | None = None
        self.lateral_offset_m = 0.0
        """The CG's distance from the road at the last step, > 0 left (m)."""

    def raw_scenario(self, rng):
        raw = self.base_raw(rng, initial_speed_kmh=self.speed_kmh)
        params = build_params(raw["params"])  # the profile's scale: the car of the episode
        self.steering = kind, t, angle = steering_profile(
            rng, params, self.speed_kmh / KMH_PER_M_S, self.duration_s, self.profile,
            max_lateral_accel_m_s2=self.max_lateral_accel_m_s2)
        raw.update(road={"mu": self.road_mu}, driver={"path": "none"},
                   inputs={"target_speed_kmh": [[0.0, self.speed_kmh]],
                           "steering_wheel_angle_deg": np.column_stack((t, angle)).tolist()})
        return raw

    def initialize_episode(self, env, rng):
        _, t, angle = self.steering
        reference = env.reference
        v = self.speed_kmh / KMH_PER_M_S
        rate = np.array([reference.reference_rad_s(v, math.radians(a) / reference.steering_ratio)
                         for a in angle])
        dt = np.diff(t)
        heading = np.concatenate(([0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * dt)))
        x0, y0 = env.row[env.index["x_m"]], env.row[env.index["y_m"]]
        x = x0 + np.concatenate(([0.0], np.cumsum(v * np.cos(0.5 * (heading[1:] + heading[:-1]))
                                                  * dt)))
        y = y0 + np.concatenate(([0.0], np.cumsum(v * np.sin(0.5 * (heading[1:] + heading[:-1]))
                                                  * dt)))
        self.road = Path(np.concatenate(([x0 - 10.0], x)), np.concatenate(([y0], y)))
        self._road_index = 0
        self.lateral_offset_m = 0.0

    def get_reward(self, env):
        error = env.reference_rad_s - env.row[env.index["yaw_rate_deg_s"]] / DEG_PER_RAD
        power = abs(env.action_Nm * env.sensors.tv_motor_speed_rad_s)
        return -error * error - self.energy_weight * power * env.control_period_s

    def get_termination(self, env):
        row, i = env.row, env.index
        x, y = float(row[i["x_m"]]), float(row[i["y_m"]])
        self._road_index = self.road.nearest(x, y, self._road_index)
        self.lateral_offset_m = self.road.lateral_offset_m(x, y, self._road_index)
        if self.spun(env) or abs(self.lateral_offset_m) > self.max_lateral_offset_m:
            return 0.0
        return None


class MuSplitLaunch(Task):
    """``mu_split_launch``: the paper's mu-split launch with the driver holding the lane.

    Left wheels on mu_left 0.2, right on mu_right 1.0 (a (low, high) pair for mu_left draws
    it at reset), the main motor's 60 N m ramped in 0.5 s from rest and held (as
    scenarios/mu_split_none.toml), the driver steering along a straight lane (y = 0).
    duration_s 10 s (1000 actions).

    Reward per step (m, m, rad/s):
        r = V_est dt - lateral_weight |e_y| - slip_weight (omega_rl - omega_rr)^2
    V_est the ECU's speed estimate (front wheels) and dt the control period (so the return's
    first term is the distance covered), e_y the CG's distance from the lane (the driver's
    path_lateral_error_m), omega_rl - omega_rr the measured rear wheel-speed difference.
    lateral_weight = 0.1 per m (a car 0.1 m off its lane for 1 s loses 1 m of progress),
    slip_weight = 1e-5 per (rad/s)^2 (a left wheel spinning 30 rad/s faster, about the
    uncontrolled launch, loses 0.9 m/s worth).

    Termination (discount 0): |sideslip| > max_sideslip_deg (15 deg) or |e_y| >
    max_lateral_error_m (2 m: a wheel in the next lane).
    """

    name = "mu_split_launch"

    def __init__(self, *, duration_s: float = 10.0, mu_left: float | tuple[float, float] = 0.2,
                 mu_right: float = 1.0, main_motor_torque_Nm: float = 60.0,
                 ramp_s: float = 0.5, lateral_weight: float = 0.1, slip_weight: float = 1e-5,
                 max_sideslip_deg: float = 15.0, max_lateral_error_m: float = 2.0,
                 params: dict[str, dict[str, Any]] | None = None):
        super().__init__(duration_s=duration_s, max_sideslip_deg=max_sideslip_deg,
                         params=params)
        self.mu_left = mu_left
        self.mu_right = float(mu_right)
        self.main_motor_torque_Nm = float(main_motor_torque_Nm)
        self.ramp_s = float(ramp_s)
        self.lateral_weight = float(lateral_weight)
        self.slip_weight = float(slip_weight)
        self.max_lateral_error_m = float(max_lateral_error_m)
        self.episode_mu_left = None

    def raw_scenario(self, rng):
        raw = self.base_raw(rng, initial_speed_kmh=0.0)
        if isinstance(self.mu_left, (tuple, list)):
            self.episode_mu_left = float(rng.uniform(*self.mu_left))
        else:
            self.episode_mu_left = float(self.mu_left)
        raw.update(road={"mu_left": self.episode_mu_left, "mu_right": self.mu_right},
                   driver={"path": "straight"},
                   inputs={"main_motor_torque_Nm": [[0.0, 0.0],
                                                    [self.ramp_s, self.main_motor_torque_Nm]]})
        return raw

    def lateral_error_m(self, env) -> float:
        return env.loop.driver.follower.lateral_error_m

    def get_reward(self, env):
        s = env.sensors
        slip = s.wheel_speed_rad_s[2] - s.wheel_speed_rad_s[3]
        return (s.vehicle_speed_m_s * env.control_period_s
                - self.lateral_weight * abs(self.lateral_error_m(env))
                - self.slip_weight * slip * slip)

    def get_termination(self, env):
        if self.spun(env) or abs(self.lateral_error_m(env)) > self.max_lateral_error_m:
            return 0.0
        return None


class TvdaEnvironment(dm_env.Environment):
    """A Task's car as a dm_env.Environment (module docstring).

    Attributes (of the current episode, for analysis; not observations):
        task: the Task.
        scenario: the validated Scenario of the episode.
        plant: its VehiclePlant; loop: the ClosedLoopPlant around it.
        row: the telemetry row of the last step (plant.channels order; `true_state`).
        sensors: the Sensors of the last step; reference_rad_s: r_ref of them.
        action_Nm: the T_tv applied in the last step.
    """

    def __init__(self, task: Task, seed: int | np.random.Generator | None = None,
                 kernel: str = "auto"):
        self.task = task
        self.kernel = kernel
        self._rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
        self.control_period_s = 1.0 / CONTROL_RATE_HZ
        self.n_steps = max(1, round(task.duration_s * CONTROL_RATE_HZ))
        self.plant: VehiclePlant | None = None
        self.loop: ClosedLoopPlant | None = None
        self.scenario: Scenario | None = None
        self.params = build_params(task.params_overrides)
        """The car's parameters (of the current episode after a reset)."""
        self._peak_Nm = float(self.params.tv_motor.peak_torque_Nm)
        self._reset_next_step = True
        self.action_Nm = 0.0

    # -- specs -------------------------------------------------------------------------

    def action_spec(self) -> specs.BoundedArray:
        """T_tv (N m), within +- the TV motor's peak torque (params.tv_motor.peak_torque_Nm)."""
        return specs.BoundedArray(shape=(), dtype=np.float64, minimum=-self._peak_Nm,
                                  maximum=self._peak_Nm, name="tv_motor_torque_Nm")

    def observation_spec(self) -> collections.OrderedDict[str, specs.Array]:
        return collections.OrderedDict(
            (name, specs.Array(shape=(4,) if name == "wheel_speed_rad_s" else (),
                               dtype=np.float64, name=name)) for name in OBSERVATION_NAMES)

    def control_timestep(self) -> float:
        """Time between two actions (s)."""
        return self.control_period_s

    # -- episodes ----------------------------------------------------------------------

    def reset(self) -> dm_env.TimeStep:
        raw = self.task.raw_scenario(self._rng)
        self.scenario = scenario = validate(raw, f"<tvda_mj.env {self.task.name}>")
        self.params = scenario.params
        self.plant = VehiclePlant(scenario, kernel=self.kernel)
        self.loop = ClosedLoopPlant(self.plant, scenario)
        self.index = self.loop.index
        self.reference = YawRateReference(scenario.params)
        self._every = scenario.control_every_steps
        self._physics_step = 0
        self._step = 0
        self.action_Nm = 0.0
        self._driver_setpoints = self.loop.decide(0.0)
        self.row = self.loop.row
        self._observe()
        self.task.initialize_episode(self, self._rng)
        self._reset_next_step = False
        return dm_env.restart(self._observation())

    def step(self, action) -> dm_env.TimeStep:
        if self._reset_next_step:
            return self.reset()
        value = np.asarray(action, dtype=np.float64)
        if value.size != 1 or not np.isfinite(value).all():
            raise ValueError(f"action = {action!r}: one finite T_tv in N m")
        t_tv = float(value.reshape(()))
        self.action_Nm = t_tv = min(self._peak_Nm, max(-self._peak_Nm, t_tv))
        # the driver's setpoints with the action as T_tv (no yaw or traction controller, so
        # no wheel-torque difference: Task.params_raw)
        self.plant.apply(dataclasses.replace(self._driver_setpoints, tv_motor_torque_Nm=t_tv))
        done = self.plant.advance_steps(self._physics_step, self._every)
        self._physics_step += done
        self._step += 1
        self._driver_setpoints = self.loop.decide(self._physics_step * self.scenario.timestep_s)
        self._observe()
        reward = float(self.task.get_reward(self))
        diverged = done < self._every
        discount = 0.0 if diverged else self.task.get_termination(self)
        observation = self._observation()
        if discount is not None:
            self._reset_next_step = True
            return dm_env.termination(reward, observation)
        if self._step >= self.n_steps:
            self._reset_next_step = True
            return dm_env.truncation(reward, observation)
        return dm_env.transition(reward, observation)

    def _observe(self) -> None:
        self.sensors = self.loop.last_sensors
        self.reference_rad_s = self.reference(self.sensors)

    def _observation(self) -> collections.OrderedDict[str, np.ndarray]:
        s = self.sensors
        obs = collections.OrderedDict(
            (name, np.array(getattr(s, name), dtype=np.float64)) for name in SENSOR_NAMES)
        obs["yaw_rate_reference_rad_s"] = np.array(self.reference_rad_s)
        return obs

    def true_state(self) -> dict[str, float]:
        """The last step's telemetry row by channel (the true state: not observed)."""
        return dict(zip(self.plant.channels, self.row.tolist()))

    @property
    def time_s(self) -> float:
        """Simulation time of the current observation (s)."""
        return 0.0 if self.scenario is None else self._physics_step * self.scenario.timestep_s
