"""Motor system model (paper, section 4.3, eq. 33-36) with Table 2's envelope.

Torque response, eq. (36)
    The paper reduces the PMSM with its SVPWM current loop (eq. 33-35, with
    the controller zero cancelling the motor pole and the current sampling
    time T_f neglected) to

        T_m(s) / T_m*(s) = 1 / (2 xi^2 s^2 + 2 xi s + 1),

    where xi is the motor's characteristic time (s), `MotorParams.
    torque_response_xi_s` (the paper gives no value). Written as
    omega_n^2 / (s^2 + 2 zeta omega_n s + omega_n^2) this is

        omega_n = 1 / (sqrt(2) xi),   zeta = 1 / sqrt(2) = 0.707,

    so zeta is fixed by the paper's form, not a free parameter: the poles are
    -a +- j a with a = 1/(2 xi), the unit step response is

        y(t) = 1 - exp(-t / (2 xi)) (cos(t / (2 xi)) + sin(t / (2 xi))),

    its peak at t = 2 pi xi overshoots by exp(-pi) = 4.32 %, and the DC gain
    is 1.

Discretisation
    The state x = (T, dT/dt) is advanced exactly under a zero-order hold of
    the command over one timestep h: x_{k+1} = Phi x_k + Gamma u_k with the
    closed-form matrix exponential of this underdamped system (c = cos(a h),
    s = sin(a h), e = exp(-a h)):

        Phi   = e [[c + s, s / a], [-2 a s, c - s]],
        Gamma = (1 - e (c + s), 2 a e s)   (the unit step response and its
                                            slope at t = h).

    Phi and Gamma are computed once in `Motor.__init__`, with the envelope's
    constants (`MotorConst`, the peak speed in rad/s); `Motor.step` is a
    handful of float multiplications. `Motor.step` returns the response at
    the end of the step, y(t_k + h), as the torque to apply during the step,
    so after n steps the torque equals y(n h) of the continuous model exactly
    (to rounding), whatever the ratio h / xi.

Envelope and clamps
    `envelope_torque_Nm` is Table 2's peak envelope: peak torque up to the
    base speed peak_power / peak_torque, peak power / |omega| above it, and 0
    beyond the peak speed. It is symmetric in the sign of speed (four
    quadrants; regeneration has the same limit as motoring). The clamp acts
    twice in `Motor.step`, both times at the speed given to that step:

    1. on the command, before the filter (the inverter never asks for more
       than the envelope);
    2. on the filter output, so the 4.3 % overshoot of a command at the
       envelope, or a command that was legal at a lower speed, is cut to the
       envelope. The filter state itself is not clamped (that would break the
       exact discretisation); the applied torque is.

Power and energy
    Mechanical power P_mech = T omega. The efficiency is a constant,
    `MotorParams.efficiency` (motor + inverter): the paper's Fig. 10 shows an
    efficiency map, but without numbers. Electrical (battery-side) power is
    P_mech / eff when motoring (P_mech >= 0) and P_mech * eff when generating.
    Energies integrate these powers with the rectangle rule: each step adds
    this step's torque times the given speed times h.

Speed mode
    `SpeedController` is the PI loop of the TV motor's speed control mode
    (section 5.2: hold a commanded TV motor speed; 0 = lock the TV motor,
    which makes the TVDa act as a differential lock). Its output is a torque
    command to feed to `Motor.step`.
"""

from __future__ import annotations

import ctypes
import math

from tvda_mj.config.params import RAD_S_PER_RPM, MotorParams
from tvda_mj.physics.state import MotorConst, MotorState, SpeedLoopState

__all__ = ["envelope_torque_Nm", "torque_table_warnings", "Motor", "SpeedController"]



def envelope_torque_Nm(params: MotorParams, speed_rad_s: float) -> float:
    """Table 2's torque limit at a motor speed.

    Args:
        params: the motor's envelope (peak power, peak torque, peak speed).
        speed_rad_s: motor speed (rad/s), either sign.

    Returns:
        The largest torque magnitude (N m) the motor can give at this speed:
        peak torque up to the base speed peak_power / peak_torque, peak power
        / |speed| above it, 0 beyond the peak speed.
    """
    return _envelope_Nm(params.peak_torque_Nm, params.peak_power_W,
                        params.peak_speed_rpm * RAD_S_PER_RPM, speed_rad_s)


def _envelope_Nm(peak_torque_Nm: float, peak_power_W: float, peak_speed_rad_s: float,
                 speed_rad_s: float) -> float:
    """envelope_torque_Nm from the envelope's constants (the C twin's `envelope`)."""
    speed = abs(speed_rad_s)
    if speed > peak_speed_rad_s:
        return 0.0
    if speed * peak_torque_Nm <= peak_power_W:
        return peak_torque_Nm
    return peak_power_W / speed


def torque_table_warnings(inputs: dict, motors: dict[str, tuple[str, MotorParams]],
                          consequence: str) -> list[str]:
    """One warning per torque input table that asks more than its motor's peak torque.

    Args:
        inputs: the scenario's time tables by input name.
        motors: input name -> (parameter group, that motor's parameters).
        consequence: what happens to the excess, for the message.
    """
    out = []
    for name, (group, motor) in motors.items():
        table = inputs.get(name)
        if table is None:
            continue
        peak = table.peak_magnitude
        if peak > motor.peak_torque_Nm:
            out.append(f"inputs.{name} reaches {peak:g} N m, beyond {group}.peak_torque_Nm = "
                       f"{motor.peak_torque_Nm:g}; {consequence}")
    return out


class Motor:
    """A PMSM with eq. (36)'s torque response inside Table 2's envelope.

    The torque state and the outputs live in `state` (a MotorState, shared with the
    compiled step in the car); the outputs below read it.

    Attributes:
        params: the motor's parameters.
        timestep_s: the step h of `step` (s).
        const: the discretisation and envelope (MotorConst).
        state: the torque state and last-step outputs (MotorState).
        torque_Nm: torque applied during the last step (N m).
        command_Nm: the last command after the envelope clamp (N m).
        mech_power_W: torque_Nm times the last speed (W).
        elec_power_W: electrical power of the last step (W), > 0 drawn.
        mech_energy_J: integral of mech_power_W since the last reset (J).
        elec_energy_J: integral of elec_power_W since the last reset (J).
    """

    def __init__(self, params: MotorParams, timestep_s: float, state: MotorState | None = None):
        """Precompute the exact zero-order-hold discretisation of eq. (36).

        Args:
            params: the motor's parameters (envelope, xi, efficiency).
            timestep_s: the step h of `step` (s), > 0.
            state: where the torque state and outputs live (tvda_mj.physics.state);
                default: a struct of its own.

        Raises:
            ValueError: if timestep_s is not a positive finite number.
        """
        if not (isinstance(timestep_s, (int, float)) and math.isfinite(timestep_s)
                and timestep_s > 0.0):
            raise ValueError(f"timestep_s = {timestep_s!r}: must be a positive number")
        self.params = params
        self.timestep_s = float(timestep_s)
        a = 0.5 / params.torque_response_xi_s  # decay rate = damped frequency (1/s)
        ah = a * self.timestep_s
        e = math.exp(-ah)
        c, s = math.cos(ah), math.sin(ah)
        phi11, phi21 = e * (c + s), -2.0 * a * e * s
        self.const = MotorConst(phi11=phi11, phi12=e * s / a, phi21=phi21, phi22=e * (c - s),
                                gamma1=1.0 - phi11, gamma2=-phi21,
                                efficiency=float(params.efficiency),
                                peak_torque_Nm=params.peak_torque_Nm,
                                peak_power_W=params.peak_power_W,
                                peak_speed_rad_s=params.peak_speed_rpm * RAD_S_PER_RPM)
        """The discretisation and the envelope (what the compiled step reads)."""
        self.state = MotorState() if state is None else state
        self.reset()

    def reset(self) -> None:
        """Zero the torque state, the last-step outputs and the energies."""
        ctypes.memset(ctypes.addressof(self.state), 0, ctypes.sizeof(self.state))

    torque_Nm = property(lambda self: self.state.torque_Nm,
                         doc="Torque applied during the last step (N m).")
    command_Nm = property(lambda self: self.state.command_Nm,
                          doc="The last command after the envelope clamp (N m).")
    mech_power_W = property(lambda self: self.state.mech_power_W,
                            doc="torque_Nm times the last speed (W).")
    elec_power_W = property(lambda self: self.state.elec_power_W,
                            doc="Electrical power of the last step (W), > 0 drawn.")
    mech_energy_J = property(lambda self: self.state.mech_energy_J,
                             doc="Integral of mech_power_W since the last reset (J).")
    elec_energy_J = property(lambda self: self.state.source_energy_J,
                             doc="Integral of elec_power_W since the last reset (J).")
    source_energy_J = property(lambda self: self.state.source_energy_J,
                               doc="Energy drawn from the source (the battery): the electrical "
                                   "energy (J).")

    def envelope_torque_Nm(self, speed_rad_s: float) -> float:
        """Table 2's torque limit at speed_rad_s (N m): `envelope_torque_Nm(params, speed)`,
        from the constants `const` computed once at construction."""
        k = self.const
        return _envelope_Nm(k.peak_torque_Nm, k.peak_power_W, k.peak_speed_rad_s, speed_rad_s)

    def step(self, command_Nm: float, speed_rad_s: float) -> float:
        """Advance one timestep and return the torque to apply during it.

        Args:
            command_Nm: torque command T* (N m), held over the step.
            speed_rad_s: motor speed during the step (rad/s).

        Returns:
            The applied torque (N m): eq. (36)'s response at the end of the
            step, clamped to +-envelope(speed).
        """
        k, st = self.const, self.state
        limit = self.envelope_torque_Nm(speed_rad_s)
        u = command_Nm
        if u > limit:
            u = limit
        elif u < -limit:
            u = -limit
        y = st.state_Nm
        v = st.rate_Nm_per_s
        st.state_Nm = k.phi11 * y + k.phi12 * v + k.gamma1 * u
        st.rate_Nm_per_s = k.phi21 * y + k.phi22 * v + k.gamma2 * u
        torque = st.state_Nm
        if torque > limit:
            torque = limit
        elif torque < -limit:
            torque = -limit
        p_mech = torque * speed_rad_s
        if p_mech >= 0.0:
            p_elec = p_mech / k.efficiency
        else:
            p_elec = p_mech * k.efficiency
        st.command_Nm = u
        st.torque_Nm = torque
        st.mech_power_W = p_mech
        st.elec_power_W = p_elec
        st.mech_energy_J += p_mech * self.timestep_s
        st.source_energy_J += p_elec * self.timestep_s
        return torque


class SpeedController:
    """PI speed loop of the TV motor's speed mode (section 5.2; 0 = lock).

    The output kp e + I is clamped to +-limit_Nm. Anti-windup by conditional
    integration: the integral does not grow further in the direction the
    output is saturated in, and it is kept within +-limit_Nm (so a limit that
    shrinks, e.g. the envelope at a higher speed, leaves no stored windup).

    Attributes:
        kp_Nm_s_per_rad: proportional gain (N m per rad/s).
        ki_Nm_per_rad: integral gain (N m per rad).
        timestep_s: the step between calls of `command` (s).
        integral_Nm: the integral term I (N m).
    """

    def __init__(self, kp_Nm_s_per_rad: float, ki_Nm_per_rad: float, timestep_s: float,
                 state: SpeedLoopState | None = None):
        """Store the gains and the step.

        Args:
            kp_Nm_s_per_rad: proportional gain (N m s/rad), >= 0.
            ki_Nm_per_rad: integral gain (N m/rad), >= 0.
            timestep_s: the step between calls of `command` (s), > 0.
            state: where the integral lives (tvda_mj.physics.state); default: its own.

        Raises:
            ValueError: for a negative gain or a non-positive timestep.
        """
        if not kp_Nm_s_per_rad >= 0.0 or not ki_Nm_per_rad >= 0.0:
            raise ValueError("gains must be >= 0")
        if not (math.isfinite(timestep_s) and timestep_s > 0.0):
            raise ValueError(f"timestep_s = {timestep_s!r}: must be a positive number")
        self.kp_Nm_s_per_rad = float(kp_Nm_s_per_rad)
        self.ki_Nm_per_rad = float(ki_Nm_per_rad)
        self.timestep_s = float(timestep_s)
        self.state = SpeedLoopState() if state is None else state
        self.state.integral_Nm = 0.0

    @property
    def integral_Nm(self) -> float:
        """The integral term I (N m)."""
        return self.state.integral_Nm

    def reset(self) -> None:
        """Zero the integral."""
        self.state.integral_Nm = 0.0

    def command(self, target_rad_s: float, speed_rad_s: float, limit_Nm: float) -> float:
        """One step of the loop.

        Args:
            target_rad_s: speed to hold (rad/s); 0 locks the motor.
            speed_rad_s: measured motor speed (rad/s).
            limit_Nm: output limit (N m), >= 0, e.g. the motor's envelope.

        Returns:
            The torque command kp e + I (N m), e = target - speed, clamped to
            +-limit_Nm.
        """
        error = target_rad_s - speed_rad_s
        proportional = self.kp_Nm_s_per_rad * error
        integral = self.integral_Nm
        trial = proportional + integral
        if not ((trial >= limit_Nm and error > 0.0) or (trial <= -limit_Nm and error < 0.0)):
            integral += self.ki_Nm_per_rad * error * self.timestep_s
        if integral > limit_Nm:
            integral = limit_Nm
        elif integral < -limit_Nm:
            integral = -limit_Nm
        self.state.integral_Nm = integral
        out = proportional + integral
        if out > limit_Nm:
            return limit_Nm
        if out < -limit_Nm:
            return -limit_Nm
        return out
