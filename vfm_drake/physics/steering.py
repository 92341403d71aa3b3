"""The VFM's steering shaft: a geared DC motor under the firmware's encoder position loop.

As in the public VFM firmware (Controller.cpp, PID.cpp, main.cpp of noamnh/VFM_Firmware):
each control tick (period h) reads the quadrature encoder, compares it with the commanded
absolute angle converted to counts, and runs a PI law whose output is clipped to +-L
(L = 360) and mapped linearly to the motor's PWM duty in [-1, 1]:

    i = clip(i + ki e h, -L, L),   u = clip(kp e + i, -L, L),   duty = u / L,

with e = target_counts - measured_counts (the target is a fractional count, the encoder a
whole one). With kp = 5 the duty saturates beyond 72 counts (9 degrees) of error; inside
that the loop is proportional with a velocity gain of w_max kp / L per count. The
firmware's loop runs free with its PID's Ts = 10 us rolled into ki; we tick at 1 kHz with
ki per second, which keeps the integral rate.

The geared motor's output shaft follows the first-order model

    tau_m alphaddot = w_max (|duty| - d_0) / (1 - d_0) sign(duty) - alphadot,

zero drive for |duty| <= d_0: the gearbox's Coulomb friction, which a small gearmotor's PWM
must exceed before it turns (the breakaway duty d_0), integrated exactly over the tick with
the duty held. Without it, the fractional-count error would creep the shaft at a fraction
of a degree per second forever, and with it any object stuck to the patch.

The shaft turns without end stops: the absolute command is not wrapped, so a command that
jumps by 2 pi turns the shaft a full turn (the controller's SteeringFrame keeps it
continuous).
"""

from __future__ import annotations

import math
from typing import NamedTuple

from vfm_drake.physics.jit import jitable


class SteeringParams(NamedTuple):
    """The loop's numbers for steering_ticks, from SteeringParams of the scenario."""

    h: float                 # control tick [s]
    counts_per_rad: float    # encoder counts per shaft radian
    kp: float                # proportional gain [output units per count]
    ki_h: float              # integral gain times the tick [output units per count]
    limit: float             # output limit L
    dead: float              # breakaway duty d_0 times L
    speed_per_output: float  # w_max / (L - dead) [rad/s per output unit]
    decay: float             # exp(-h / tau_m)
    gain: float              # tau_m (1 - decay) [s]


@jitable
def measured_angle(alpha, p):
    """The encoder reading [rad]: the shaft angle alpha [rad] floored to whole counts."""
    return math.floor(alpha * p.counts_per_rad) / p.counts_per_rad


@jitable
def steering_ticks(alpha, rate, integral, command, ticks, p):
    """``ticks`` control ticks with the command held. Args and returns: shaft angle
    [rad], rate [rad/s], integral term i [PID output units]; command is the absolute
    target angle [rad]; ``p``: SteeringParams."""
    counts_per_rad, kp, limit, dead = p.counts_per_rad, p.kp, p.limit, p.dead
    target_counts = command * counts_per_rad
    for _ in range(ticks):
        error = target_counts - math.floor(alpha * counts_per_rad)
        integral += p.ki_h * error
        if integral > limit:
            integral = limit
        elif integral < -limit:
            integral = -limit
        output = kp * error + integral
        if output > limit:
            output = limit
        elif output < -limit:
            output = -limit
        if output > dead:
            target_rate = (output - dead) * p.speed_per_output
        elif output < -dead:
            target_rate = (output + dead) * p.speed_per_output
        else:
            target_rate = 0.0
        delta = rate - target_rate
        alpha += target_rate * p.h + delta * p.gain
        rate = target_rate + delta * p.decay
    return alpha, rate, integral


class SteeringLoop:
    """Encoder quantisation, firmware PI loop and geared motor, one tick at a time; its
    attributes are the loop's numbers in SI units, ``params`` the kernels' view."""

    __slots__ = ("h", "counts_per_rad", "kp", "ki", "limit", "breakaway", "w_max", "decay",
                 "gain", "params")

    def __init__(self, steering):
        self.h = steering.control_period_s
        self.counts_per_rad = steering.counts_per_rev / (2.0 * math.pi)
        self.kp = steering.proportional_gain_per_count
        self.ki = steering.integral_gain_per_count_s
        self.limit = steering.output_limit
        self.breakaway = steering.breakaway_duty
        self.w_max = steering.no_load_speed_rad_s
        self.decay = math.exp(-self.h / steering.motor_time_constant_s)
        self.gain = steering.motor_time_constant_s * (1.0 - self.decay)
        dead = self.breakaway * self.limit
        self.params = SteeringParams(
            h=self.h, counts_per_rad=self.counts_per_rad, kp=self.kp, ki_h=self.ki * self.h,
            limit=self.limit, dead=dead, speed_per_output=self.w_max / (self.limit - dead),
            decay=self.decay, gain=self.gain)

    def measured_angle(self, alpha: float) -> float:
        """The encoder reading [rad]: the shaft angle floored to whole counts."""
        return measured_angle(alpha, self.params)

    def step(self, alpha, rate, integral, command, ticks=1):
        """steering_ticks with this loop's parameters."""
        return steering_ticks(alpha, rate, integral, command, ticks, self.params)
