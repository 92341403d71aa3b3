"""The commanded drive as PoseFilter's known input: how much of each interval the object's
contact was driven to slip (the motor on, through its duty pulses and the rotor's lag).

With the motor off the contact of a gripped thin object sticks: the object can only turn
about it (the COM orbiting O with psi), it does not drift. With the motor on the contact
slips and the COM drifts at the averaged law's speed, which the pulse train switches on
and off: at the translation drive (240 Hz, 50 % of 0.1 s pulses) the ruler moves about
1.8 mm in each 50 ms pulse and not at all in between. A constant-velocity filter sees the
mean, 18 mm/s, and its small process noise (tuned for the cyclic motion's 5 mm/s^2) makes
it lag a drive that starts and stops by about 1.4 mm (docs/cyclic.md, "Table II").

The drive gain g(t) in [0, 1] is the rotor's speed as a fraction of the commanded one: the
first-order lag of the station's ERM (physics/erm.py: spin-up and spin-down time
constants) towards 1 while the pulse train is on, towards 0 while it is off or the motor
is commanded off. Its integral over an interval, the drive time tau [s], is what the
filter multiplies its drift velocity by. The pulse train's phase is the station's: on
during the first duty fraction of every pulse period counted from t = 0
(physics.erm.drive_on). Times [s]; ``command`` is the station's motor_command
(frequency_hz, duty_cycle, pulse_period_s; frequency 0 = off).
"""

from __future__ import annotations

import math


def drive_on(command) -> bool:
    """Whether the command drives the motor at all (a frequency and a duty above 0)."""
    return command[0] > 0.0 and command[1] > 0.0


def mean_gain(command) -> float:
    """g averaged over a pulse period under ``command``: its duty cycle, 0 if off."""
    return min(1.0, command[1]) if drive_on(command) else 0.0


def _segments(t0: float, t1: float, command):
    """(start, end, pulse on) pieces of [t0, t1] between the pulse train's edges."""
    frequency, duty, period = command
    if not drive_on(command) or duty >= 1.0 or period <= 0.0:
        yield t0, t1, drive_on(command)
        return
    t = t0
    while t < t1:
        cycle = math.floor(t / period) * period
        on_end = cycle + duty * period
        on = t < on_end - 1e-12
        end = min(t1, on_end if on else cycle + period)
        if end <= t:  # rounding at an edge: step past it
            end = min(t1, t + 1e-9)
        yield t, end, on
        t = end


def advance(gain: float, t0: float, t1: float, command, spin_up_s: float,
            spin_down_s: float) -> tuple[float, float]:
    """(g at t1, the drive time tau = integral of g over [t0, t1] [s]) from g = ``gain``
    at t0 under ``command`` held over the interval: on each piece between the pulse edges
    g relaxes exponentially towards 1 (on, time constant spin_up_s) or 0 (off,
    spin_down_s), integrated exactly."""
    tau = 0.0
    for start, end, on in _segments(t0, t1, command):
        target = 1.0 if on else 0.0
        constant = spin_up_s if target > gain else spin_down_s
        span = end - start
        decay = math.exp(-span / constant)
        tau += target * span + (gain - target) * constant * (1.0 - decay)
        gain = target + (gain - target) * decay
    return gain, tau


# The drive's record, a float list PoseFilter keeps as discrete state over the last
# _TICKS updates: (the gain g at the last update, the drive time D [s] accumulated to it,
# whether the motor was commanded on over the interval before it, D at the filter's last
# taken frame's capture), then the update times [s] and D at each, newest first (a
# frame's capture time lies among them: the camera's latency is a frame or two).
_TICKS = 8
_GAIN, _DRIVE_TIME, _WAS_ON, FRAME_DRIVE_TIME, _TIMES = 0, 1, 2, 3, 4
_DRIVE_TIMES = _TIMES + _TICKS
RECORD_SIZE = _DRIVE_TIMES + _TICKS


def record(drive: list, now: float, command, spin_up_s: float,
           spin_down_s: float) -> tuple[list, bool]:
    """(the record advanced to the update at ``now`` under ``command``, held since the
    last update; whether the motor was commanded on after being off)."""
    on = drive_on(command)
    gain, tau = advance(drive[_GAIN], drive[_TIMES], now, command, spin_up_s, spin_down_s)
    total = drive[_DRIVE_TIME] + tau
    return ([gain, total, 1.0 if on else 0.0, drive[FRAME_DRIVE_TIME],
             now, *drive[_TIMES:_DRIVE_TIMES - 1], total, *drive[_DRIVE_TIMES:-1]],
            on and drive[_WAS_ON] < 0.5)


def drive_time_at(drive, t: float) -> float:
    """D [s] at time t (a recent capture), linear between the recorded updates (the
    oldest's D if t is older still, the newest's if t is ahead of it)."""
    times, drive_times = drive[_TIMES:_DRIVE_TIMES], drive[_DRIVE_TIMES:]
    if t >= times[0]:
        return drive_times[0]
    for k in range(1, _TICKS):
        if t >= times[k]:
            span = times[k - 1] - times[k]
            w = (t - times[k]) / span if span > 0.0 else 1.0
            return drive_times[k] + w * (drive_times[k - 1] - drive_times[k])
    return drive_times[-1]


def drive_time_since_frame(drive, now: float, command, spin_up_s: float,
                           spin_down_s: float) -> float:
    """The drive time [s] from the last taken frame's capture to ``now`` (at or after the
    last update), ``command`` held since that update."""
    _, tau = advance(drive[_GAIN], drive[_TIMES], now, command, spin_up_s, spin_down_s)
    return drive[_DRIVE_TIME] + tau - drive[FRAME_DRIVE_TIME]
