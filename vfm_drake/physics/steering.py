"""The VFM's steering shaft: a geared DC motor under the firmware's encoder position loop.

Each control tick (period h) the firmware reads the quadrature encoder, compares it with the
commanded absolute angle converted to counts, and sets the PWM duty

    u = clip(kp e + ki integral(e dt), -1, 1),   e = target_counts - measured_counts,

with the integral held while u saturates (anti-windup). The motor's output shaft follows the
first-order model  tau_m alphaddot = u w_max - alphadot, integrated exactly over the tick with
u held. With kp = 5 per count the loop saturates for any error of a count or more, so the
shaft slews at w_max and then dithers within a count of the target, as a high-gain firmware
loop on a 2800 count/rev encoder does.

The shaft turns without end stops: the absolute command is not wrapped, so a command that
jumps by 2 pi turns the shaft a full turn (the controller's SteeringFrame keeps it
continuous).
"""

from __future__ import annotations

import math


class SteeringLoop:
    """Encoder quantisation, firmware PI loop and geared motor, one tick at a time."""

    __slots__ = ("h", "counts_per_rad", "kp", "ki", "w_max", "decay", "gain")

    def __init__(self, steering):
        self.h = steering.control_period_s
        self.counts_per_rad = steering.counts_per_rev / (2.0 * math.pi)
        self.kp = steering.proportional_gain_per_count
        self.ki = steering.integral_gain_per_count_s
        self.w_max = steering.no_load_speed_rad_s
        self.decay = math.exp(-self.h / steering.motor_time_constant_s)
        self.gain = steering.motor_time_constant_s * (1.0 - self.decay)

    def measured_angle(self, alpha: float) -> float:
        """The encoder reading [rad]: the shaft angle floored to whole counts."""
        return math.floor(alpha * self.counts_per_rad) / self.counts_per_rad

    def step(self, alpha, rate, integral, command, ticks=1):
        """``ticks`` control ticks with the command held. Args and returns: shaft angle
        [rad], rate [rad/s], error integral [count s]; command is the absolute target angle
        [rad]."""
        counts_per_rad, kp, ki, h = self.counts_per_rad, self.kp, self.ki, self.h
        w_max, gain, decay = self.w_max, self.gain, self.decay
        target_counts = math.floor(command * counts_per_rad + 0.5)
        for _ in range(ticks):
            error = target_counts - math.floor(alpha * counts_per_rad)
            duty = kp * error + ki * integral
            if -1.0 < duty < 1.0:
                integral += error * h
            else:
                duty = 1.0 if duty > 0 else -1.0
            target_rate = duty * w_max
            delta = rate - target_rate
            alpha += target_rate * h + delta * gain
            rate = target_rate + delta * decay
        return alpha, rate, integral
