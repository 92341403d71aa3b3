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

The functions are kernels (vfm_drake.physics.jit): interpreted on floats and lists, or
compiled into PoseFilter's loops (estimation/pose_filter_kernels.py) on arrays.
"""

from __future__ import annotations

import math

from vfm_drake.physics.jit import jitable


@jitable
def drive_on(command) -> bool:
    """Whether the command drives the motor at all (a frequency and a duty above 0)."""
    return command[0] > 0.0 and command[1] > 0.0


@jitable
def mean_gain(command) -> float:
    """g averaged over a pulse period under ``command``: its duty cycle, 0 if off."""
    return min(1.0, command[1]) if drive_on(command) else 0.0


@jitable
def _relax(gain: float, tau: float, span: float, on: bool, spin_up_s: float,
           spin_down_s: float):
    """(g, tau) after ``span`` [s] of one piece between the pulse edges, g relaxing
    exponentially towards 1 (on, time constant spin_up_s) or 0 (off, spin_down_s), its
    integral added to tau exactly."""
    target = 1.0 if on else 0.0
    constant = spin_up_s if target > gain else spin_down_s
    decay = math.exp(-span / constant)
    tau += target * span + (gain - target) * constant * (1.0 - decay)
    return target + (gain - target) * decay, tau


@jitable
def advance(gain: float, t0: float, t1: float, command, spin_up_s: float,
            spin_down_s: float):
    """(g at t1, the drive time tau = integral of g over [t0, t1] [s]) from g = ``gain``
    at t0 under ``command`` held over the interval, piece by piece between the pulse
    train's edges (one piece when it is not pulsed)."""
    duty, period = command[1], command[2]
    if not drive_on(command) or duty >= 1.0 or period <= 0.0:
        return _relax(gain, 0.0, t1 - t0, drive_on(command), spin_up_s, spin_down_s)
    tau, t = 0.0, t0
    while t < t1:
        cycle = math.floor(t / period) * period
        on_end = cycle + duty * period
        on = t < on_end - 1e-12
        end = min(t1, on_end if on else cycle + period)
        if end <= t:  # rounding at an edge: step past it
            end = min(t1, t + 1e-9)
        gain, tau = _relax(gain, tau, end - t, on, spin_up_s, spin_down_s)
        t = end
    return gain, tau


# The drive's record, RECORD_SIZE floats PoseFilter keeps in its state from offset ``at``,
# over the last _TICKS updates: (the gain g at the last update, the drive time D [s]
# accumulated to it, whether the motor was commanded on over the interval before it, D at
# the filter's last taken frame's capture), then the update times [s] and D at each,
# newest first (a frame's capture time lies among them: the camera's latency is a frame or
# two). All zeros is the record of a motor never on.
_TICKS = 8
_GAIN, _DRIVE_TIME, _WAS_ON, FRAME_DRIVE_TIME, _TIMES = 0, 1, 2, 3, 4
_DRIVE_TIMES = _TIMES + _TICKS
RECORD_SIZE = _DRIVE_TIMES + _TICKS


@jitable
def starts(drive, at: int, command) -> bool:
    """Whether ``command``, read at an update, starts the drive: on after being off."""
    return drive_on(command) and drive[at + _WAS_ON] < 0.5


@jitable
def record(drive, at: int, now: float, command, spin_up_s: float,
           spin_down_s: float) -> bool:
    """Advances the record to the update at ``now`` under ``command``, held since the
    last update; returns whether it started the drive (``starts``)."""
    started = starts(drive, at, command)
    gain, tau = advance(drive[at + _GAIN], drive[at + _TIMES], now, command, spin_up_s,
                        spin_down_s)
    total = drive[at + _DRIVE_TIME] + tau
    drive[at + _GAIN], drive[at + _DRIVE_TIME] = gain, total
    drive[at + _WAS_ON] = 1.0 if drive_on(command) else 0.0
    for k in range(_TICKS - 1, 0, -1):
        drive[at + _TIMES + k] = drive[at + _TIMES + k - 1]
        drive[at + _DRIVE_TIMES + k] = drive[at + _DRIVE_TIMES + k - 1]
    drive[at + _TIMES], drive[at + _DRIVE_TIMES] = now, total
    return started


@jitable
def drive_time_at(drive, at: int, t: float) -> float:
    """D [s] at time t (a recent capture), linear between the recorded updates (the
    oldest's D if t is older still, the newest's if t is ahead of it)."""
    times, drive_times = at + _TIMES, at + _DRIVE_TIMES
    if t >= drive[times]:
        return drive[drive_times]
    for k in range(1, _TICKS):
        if t >= drive[times + k]:
            span = drive[times + k - 1] - drive[times + k]
            w = (t - drive[times + k]) / span if span > 0.0 else 1.0
            return drive[drive_times + k] + w * (drive[drive_times + k - 1]
                                                 - drive[drive_times + k])
    return drive[drive_times + _TICKS - 1]


@jitable
def drive_time_since_frame(drive, at: int, now: float, command, spin_up_s: float,
                           spin_down_s: float) -> float:
    """The drive time [s] from the last taken frame's capture to ``now`` (at or after the
    last update), ``command`` held since that update."""
    tau = advance(drive[at + _GAIN], drive[at + _TIMES], now, command, spin_up_s,
                  spin_down_s)[1]
    return drive[at + _DRIVE_TIME] + tau - drive[at + FRAME_DRIVE_TIME]
