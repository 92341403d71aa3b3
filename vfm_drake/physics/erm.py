"""The ERM vibration motor: drive envelope, rotor-speed lag and the force of eqs. 3-4.

Spin-sense convention (docs/design.md, "ERM force source"). With the rotor phase vartheta
the in-plane force along the shaft direction alpha and the normal force into the object are

    f_v = m l w^2 cos(vartheta),     f_n = -k_n m l w^2 sin(vartheta),

with k_n = 1 in eqs. 3-4. The paper prints f_n = +m l w^2 sin(w t); integrating the
stick-slip law cycle by cycle with that sign drifts the object towards -theta-hat, because
the slip phase that pushes along +alpha would then start while the normal load is falling
less than the one pushing back. We fix the rotor's spin sense so that the object moves
along +alpha: theta is then the direction the object moves (tests/test_erm_force_source.py
and tests/test_stick_slip_contact.py check both).
"""

from __future__ import annotations

import math
from typing import NamedTuple

from vfm_drake.physics.jit import fmod, jitable

TWO_PI = 2.0 * math.pi


@jitable
def motor_command_error(frequency_hz, duty_cycle, pulse_period_s):
    """0 if a motor command is allowed, else 1, 2 or 3: its first field out of range
    (frequency, duty cycle, pulse period); check_motor_command says which and why."""
    if not math.isfinite(frequency_hz) or frequency_hz < 0:
        return 1
    if not math.isfinite(duty_cycle) or not 0.0 <= duty_cycle <= 1.0:
        return 2
    if duty_cycle < 1.0 and frequency_hz > 0 and (
            not math.isfinite(pulse_period_s) or pulse_period_s <= 0):
        return 3
    return 0


def check_motor_command(frequency_hz: float, duty_cycle: float, pulse_period_s: float) -> None:
    """Raises ValueError naming the field if a motor command is out of range."""
    error = motor_command_error(frequency_hz, duty_cycle, pulse_period_s)
    if error == 1:
        raise ValueError(f"motor_command frequency_hz = {frequency_hz} is not allowed: "
                         "must be a finite number >= 0 (0 = off)")
    if error == 2:
        raise ValueError(f"motor_command duty_cycle = {duty_cycle} is not allowed: "
                         "must be in [0, 1]")
    if error == 3:
        raise ValueError(f"motor_command pulse_period_s = {pulse_period_s} is not allowed: "
                         "must be a finite number > 0 when duty_cycle < 1")


@jitable
def drive_on(t: float, duty_cycle: float, pulse_period_s: float) -> bool:
    """The duty-cycle pulse train Omega(t): powered during the first duty_cycle fraction
    of every pulse period, counted from t = 0."""
    if duty_cycle >= 1.0:
        return True
    if duty_cycle <= 0.0:
        return False
    return fmod(t, pulse_period_s) < duty_cycle * pulse_period_s


@jitable
def target_rotor_speed(t: float, frequency_hz: float, duty_cycle: float,
                       pulse_period_s: float) -> float:
    """The rotor speed [rad/s] the motor is driven towards at time t [s]."""
    if frequency_hz <= 0.0 or not drive_on(t, duty_cycle, pulse_period_s):
        return 0.0
    return TWO_PI * frequency_hz


class RotorLagParams(NamedTuple):
    """decay = exp(-h / tau) and gain = tau (1 - decay) of the spin-up and spin-down time
    constants tau over the step h [s]."""

    h: float
    up_decay: float
    up_gain: float
    down_decay: float
    down_gain: float


@jitable
def rotor_lag_step(speed, phase, target, p):
    """Exact zero-order-hold update of the first-order rotor-speed lag over one step:
    w' = (w_target - w) / tau, with tau the spin-up constant when w_target > w and the
    spin-down constant otherwise; the speed and the rotor phase (its integral) are
    integrated exactly with w_target held. Returns (speed [rad/s], phase [rad] wrapped to
    [0, 2 pi)). ``p``: RotorLagParams."""
    if target > speed:
        decay, gain = p.up_decay, p.up_gain
    else:
        decay, gain = p.down_decay, p.down_gain
    delta = speed - target
    phase = phase + target * p.h + delta * gain
    if not 0.0 <= phase < TWO_PI:  # fmod is the identity in between, and costs
        phase = fmod(phase, TWO_PI)
    return target + delta * decay, phase


class RotorLag:
    """rotor_lag_step over a fixed step, with ``params`` from the time constants [s]."""

    __slots__ = ("h", "params")

    def __init__(self, time_step_s: float, spin_up_time_constant_s: float,
                 spin_down_time_constant_s: float):
        self.h = time_step_s
        up = math.exp(-time_step_s / spin_up_time_constant_s)
        down = math.exp(-time_step_s / spin_down_time_constant_s)
        self.params = RotorLagParams(time_step_s, up, spin_up_time_constant_s * (1.0 - up),
                                     down, spin_down_time_constant_s * (1.0 - down))

    def step(self, speed: float, phase: float, target: float) -> tuple[float, float]:
        """Returns (speed [rad/s], phase [rad] wrapped to [0, 2 pi)) one step later."""
        return rotor_lag_step(speed, phase, target, self.params)


@jitable
def vibration_forces(eccentric_moment_kg_m: float, normal_force_ratio: float, speed: float,
                     phase: float) -> tuple[float, float]:
    """(f_v, f_n) [N] of eqs. 3-4 with our spin sense, for rotor speed [rad/s] and phase."""
    amplitude = eccentric_moment_kg_m * speed * speed
    return amplitude * math.cos(phase), -normal_force_ratio * amplitude * math.sin(phase)
