"""The ERM vibration motor: drive envelope, rotor-speed lag and the force of eqs. 3-4.

Spin-sense convention (DESIGN.md section 3). With the rotor phase vartheta the in-plane
force along the shaft direction alpha and the normal force into the object are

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

TWO_PI = 2.0 * math.pi


def check_motor_command(frequency_hz: float, duty_cycle: float, pulse_period_s: float) -> None:
    """Raises ValueError naming the field if a motor command is out of range."""
    if not math.isfinite(frequency_hz) or frequency_hz < 0:
        raise ValueError(f"motor_command frequency_hz = {frequency_hz} is not allowed: "
                         "must be a finite number >= 0 (0 = off)")
    if not math.isfinite(duty_cycle) or not 0.0 <= duty_cycle <= 1.0:
        raise ValueError(f"motor_command duty_cycle = {duty_cycle} is not allowed: "
                         "must be in [0, 1]")
    if duty_cycle < 1.0 and frequency_hz > 0 and (
            not math.isfinite(pulse_period_s) or pulse_period_s <= 0):
        raise ValueError(f"motor_command pulse_period_s = {pulse_period_s} is not allowed: "
                         "must be a finite number > 0 when duty_cycle < 1")


def drive_on(t: float, duty_cycle: float, pulse_period_s: float) -> bool:
    """The duty-cycle pulse train Omega(t): powered during the first duty_cycle fraction
    of every pulse period, counted from t = 0."""
    if duty_cycle >= 1.0:
        return True
    if duty_cycle <= 0.0:
        return False
    return math.fmod(t, pulse_period_s) < duty_cycle * pulse_period_s


def target_rotor_speed(t: float, frequency_hz: float, duty_cycle: float,
                       pulse_period_s: float) -> float:
    """The rotor speed [rad/s] the motor is driven towards at time t [s]."""
    if frequency_hz <= 0.0 or not drive_on(t, duty_cycle, pulse_period_s):
        return 0.0
    return TWO_PI * frequency_hz


class RotorLag:
    """Exact zero-order-hold update of the first-order rotor-speed lag over a fixed step.

    w' = (w_target - w) / tau, with tau the spin-up constant when w_target > w and the
    spin-down constant otherwise. Over a step h with w_target held, both the speed and the
    rotor phase (the integral of the speed) are integrated exactly.
    """

    __slots__ = ("h", "_up", "_down")

    def __init__(self, time_step_s: float, spin_up_time_constant_s: float,
                 spin_down_time_constant_s: float):
        self.h = time_step_s
        self._up = self._factors(time_step_s, spin_up_time_constant_s)
        self._down = self._factors(time_step_s, spin_down_time_constant_s)

    @staticmethod
    def _factors(h, tau):
        decay = math.exp(-h / tau)
        return decay, tau * (1.0 - decay)

    def step(self, speed: float, phase: float, target: float) -> tuple[float, float]:
        """Returns (speed [rad/s], phase [rad] wrapped to [0, 2 pi)) one step later."""
        decay, gain = self._up if target > speed else self._down
        delta = speed - target
        phase = math.fmod(phase + target * self.h + delta * gain, TWO_PI)
        return target + delta * decay, phase


def vibration_forces(eccentric_moment_kg_m: float, normal_force_ratio: float, speed: float,
                     phase: float) -> tuple[float, float]:
    """(f_v, f_n) [N] of eqs. 3-4 with our spin sense, for rotor speed [rad/s] and phase."""
    amplitude = eccentric_moment_kg_m * speed * speed
    return amplitude * math.cos(phase), -normal_force_ratio * amplitude * math.sin(phase)
