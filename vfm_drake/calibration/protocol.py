"""The probe protocol of ``vfm-drake probe``: a fixed schedule of open-loop segments that
excite what the model's pivotal parameters decide, the same on every station.

Every segment but the recentring starts with a motor-off rest (``REST_S``): the shaft
slews to the segment's first angle and the object settles; identification takes the
start pose and its rates from its last ``HOLD_S``. Then the segment's action:

- ``drift``: the ERM at a constant frequency, the shaft at a fixed direction alpha in O
  (the drift speed against frequency gives the eccentric moment, the grip and the friction
  through the slip threshold of eq. 9 and the drift law);
- ``pulsed_drift``: the same with duty-cycle pulses (the rotor's spin-up and spin-down);
- ``spin``: short bursts of the ERM (spin-up and spin-down);
- ``stroke``: the motor off and the shaft swung under the object and back (the patch's
  torsional stick and slip: rho mu f_N against the object's inertia), slowly or at the
  gearmotor's full speed;
- ``vibrating_stroke``: the same with the ERM on (the dithered patch's torsional
  resistance, which with the drift law separates the patch radius from the friction);
- ``steering_step``: the motor off and steps of the shaft command (the steering loop);
- ``recentre``: closed loop on the pose estimate, the shaft along -r-hat and the ERM on
  while the COM is farther than ``RECENTRE_TOLERANCE_M`` from O, so that the object never
  leaves the finger (not fitted: its commands depend on the estimate).

Times are multiples of 10 ms, the station's command period and fused block, so the
recorded commands replay exactly. Angles [rad], frequencies [Hz], durations [s].
"""

from __future__ import annotations

import dataclasses as dc
import math

PROTOCOLS = ("full", "short")
REST_S = 1.5
HOLD_S = 0.3
RECENTRE_S = 3.0
RECENTRE_FREQUENCY_HZ = 220.0
# The recentring's target and hysteresis [m]: the ERM runs while r > the tolerance.
RECENTRE_TOLERANCE_M = 0.0015
MOTOR_OFF = (0.0, 0.0, 0.1)
# The longest protocol allowed (the issue: a lab calibrates in minutes) [s].
MAX_PROTOCOL_S = 180.0


@dc.dataclass(frozen=True)
class Segment:
    """One segment: its action lasts ``action_s`` after the rest. ``steering`` is (time
    [s] from the action's start, alpha [rad]) knots, linear in between and held after the
    last (the rest holds the first); ``motor`` is (time [s], frequency [Hz], duty, pulse
    period [s]) knots, each held until the next."""

    kind: str
    name: str
    action_s: float
    steering: tuple = ((0.0, 0.0),)
    motor: tuple = ((0.0, *MOTOR_OFF),)
    fit: bool = True
    rest_s: float = REST_S

    @property
    def duration_s(self) -> float:
        return round(self.rest_s + self.action_s, 2)


def _deg(value: float) -> float:
    return math.radians(value)


def drift(frequency_hz: float, direction_deg: float, seconds: float, *, duty: float = 1.0,
          period_s: float = 0.1) -> Segment:
    """The ERM at ``frequency_hz`` (pulsed when ``duty`` < 1), the shaft along
    ``direction_deg`` in O."""
    pulsed = duty < 1.0
    name = (f"{'pulsed ' if pulsed else ''}drift {frequency_hz:g} Hz "
            f"{direction_deg:g} deg" + (f" duty {duty:g}/{period_s:g} s" if pulsed else ""))
    return Segment(kind="pulsed_drift" if pulsed else "drift", name=name, action_s=seconds,
                   steering=((0.0, _deg(direction_deg)),),
                   motor=((0.0, frequency_hz, duty, period_s),))


def stroke(amplitude_deg: float, speed_deg_s: float, *, start_deg: float = 0.0,
           hold_s: float = 0.8, frequency_hz: float = 0.0) -> Segment:
    """The shaft from ``start_deg`` to ``start_deg + amplitude_deg`` at ``speed_deg_s`` (a
    step command when it is faster than the gearmotor), held, and back; the motor off, or
    vibrating at ``frequency_hz`` (the dithered patch's torsional resistance, which
    separates the patch radius from the kinetic friction)."""
    ramp = round(abs(amplitude_deg) / speed_deg_s, 2)
    a0, a1 = _deg(start_deg), _deg(start_deg + amplitude_deg)
    knots = ((0.0, a0), (ramp, a1), (ramp + hold_s, a1), (2 * ramp + hold_s, a0))
    if ramp == 0.0:  # a step: hold the jump exactly on the 10 ms grid
        knots = ((0.0, a1), (hold_s, a1), (hold_s + 0.01, a0))
    vibrating = f" vibrating at {frequency_hz:g} Hz" if frequency_hz > 0.0 else ""
    return Segment(kind="vibrating_stroke" if vibrating else "stroke",
                   name=f"stroke {amplitude_deg:g} deg at {speed_deg_s:g} deg/s{vibrating}",
                   steering=knots, action_s=round(2 * ramp + 2 * hold_s, 2),
                   motor=((0.0, frequency_hz if vibrating else 0.0, 1.0, 0.1),))


def spin(frequency_hz: float, direction_deg: float, *, on_s: float, off_s: float,
         bursts: int) -> Segment:
    """``bursts`` bursts of the ERM at ``frequency_hz``, ``on_s`` on and ``off_s`` off,
    the shaft along ``direction_deg``."""
    knots = []
    for k in range(bursts):
        t = round(k * (on_s + off_s), 2)
        knots += [(t, frequency_hz, 1.0, 0.1), (round(t + on_s, 2), *MOTOR_OFF)]
    return Segment(kind="spin", name=f"spin-up/down {bursts} x {on_s:g} s at "
                                      f"{frequency_hz:g} Hz", motor=tuple(knots),
                   steering=((0.0, _deg(direction_deg)),),
                   action_s=round(bursts * (on_s + off_s), 2))


def steering_steps(steps_deg, hold_s: float = 0.6) -> Segment:
    """The motor off; the shaft command stepping through ``steps_deg`` [deg], each held."""
    knots = []
    for k, angle in enumerate(steps_deg):
        knots += [(round(k * hold_s, 2), _deg(angle)),
                  (round((k + 1) * hold_s - 0.01, 2), _deg(angle))]
    return Segment(kind="steering_step", name="steering steps " + "/".join(
        f"{a:g}" for a in steps_deg) + " deg", steering=tuple(knots),
        action_s=round(len(steps_deg) * hold_s, 2))


def recentre() -> Segment:
    """Closed loop back towards O (no rest: it starts where the previous segment ends)."""
    return Segment(kind="recentre", name="recentre", action_s=RECENTRE_S, fit=False,
                   rest_s=0.0)


def probe_protocol(name: str = "full") -> list[Segment]:
    """The segments of the protocol ``name``: "full" (the lab's, under 2 minutes) or
    "short" (a minute: one drift per frequency; for tests and a quick check). The short
    one's second, 3 s drift at 130 Hz, nearer eq. 9's threshold than 140 Hz, pins mu_s,
    its flattest field: with the pose_noise camera the fit's mu_s sigma from 4.1 % to
    2.7 % (docs/calibration.md, "Through the SIL").

    Each drift is followed by a recentring, which leaves the shaft along the drift's
    opposite direction; the next segment starts there or a quarter turn away, so that
    the rests' shaft moves stay short."""
    if name == "short":
        body = [drift(140.0, 0.0, 2.0), drift(130.0, 180.0, 3.0), drift(280.0, 180.0, 1.2),
                drift(200.0, 90.0, 1.5),
                drift(220.0, 270.0, 1.5, duty=0.5, period_s=0.1),
                stroke(90.0, 30.0, start_deg=90.0),
                stroke(90.0, 90.0, start_deg=90.0, hold_s=0.3, frequency_hz=200.0),
                stroke(-90.0, 45.0, start_deg=90.0, hold_s=0.3, frequency_hz=160.0),
                stroke(-150.0, 10000.0, start_deg=90.0)]
    elif name == "full":
        body = [drift(frequency, direction, 2.0)
                for frequency, direction in ((140.0, 0.0), (140.0, 180.0), (170.0, 90.0),
                                             (170.0, 270.0), (200.0, 45.0),
                                             (200.0, 225.0), (240.0, 135.0),
                                             (240.0, 315.0))]
        body += [drift(280.0, 135.0, 1.2), drift(280.0, 315.0, 1.2),
                 drift(220.0, 135.0, 2.0, duty=0.5, period_s=0.1),
                 drift(220.0, 315.0, 2.0, duty=0.5, period_s=0.2),
                 drift(260.0, 135.0, 2.0, duty=0.3, period_s=0.3),
                 spin(250.0, 315.0, on_s=0.15, off_s=0.35, bursts=4),
                 stroke(90.0, 30.0, start_deg=135.0), stroke(-90.0, 90.0, start_deg=135.0),
                 stroke(150.0, 10000.0, start_deg=135.0),
                 stroke(-150.0, 10000.0, start_deg=135.0),
                 steering_steps((155.0, 95.0, 145.0, 135.0)),
                 stroke(90.0, 90.0, start_deg=135.0, hold_s=0.3, frequency_hz=200.0),
                 stroke(-90.0, 45.0, start_deg=135.0, hold_s=0.3, frequency_hz=160.0)]
    else:
        raise ValueError(f"protocol {name!r} is not allowed: must be one of "
                         f"{', '.join(PROTOCOLS)}")
    segments = []
    for segment in body:
        segments.append(segment)
        if segment.kind in ("drift", "pulsed_drift", "spin", "vibrating_stroke"):
            segments.append(recentre())
    return segments


def schedule(segments) -> list[float]:
    """The start time [s] of each segment and, last, the protocol's end."""
    starts = [0.0]
    for segment in segments:
        starts.append(round(starts[-1] + segment.duration_s, 2))
    return starts


def steering_at(segment: Segment, t: float) -> float:
    """The shaft command [rad] ``t`` [s] into the segment (the rest included)."""
    knots = segment.steering
    u = t - segment.rest_s
    if u <= knots[0][0]:
        return knots[0][1]
    for (t0, a0), (t1, a1) in zip(knots, knots[1:]):
        if u < t1:
            return a0 + (a1 - a0) * (u - t0) / (t1 - t0)
    return knots[-1][1]


def motor_at(segment: Segment, t: float) -> tuple:
    """The motor command (frequency [Hz], duty, pulse period [s]) ``t`` [s] into the
    segment: off in the rest."""
    u = t - segment.rest_s
    command = MOTOR_OFF
    for knot in segment.motor:
        if u + 1e-9 >= knot[0] and u >= 0.0:
            command = tuple(knot[1:])
    return command
