"""ProbeScript: the probe protocol as the station's command inputs."""

from __future__ import annotations

import bisect
import math

import numpy as np
from pydrake.systems.framework import LeafSystem

from vfm_drake.calibration.protocol import (
    MOTOR_OFF,
    RECENTRE_FREQUENCY_HZ,
    RECENTRE_TOLERANCE_M,
    motor_at,
    schedule,
    steering_at,
)

# The script's tick [s]: the station's command period and fused block.
TICK_S = 0.01
# How fast the script slews the shaft outside the segments' actions (the rests and the
# recentring) [rad/s]: 40 % of the gearmotor's no-load speed, so that the position loop
# does not saturate and wind up, and the shaft is still when the action starts.
SLEW_RATE_RAD_S = 2 * math.pi
# The script's state: the shaft command [rad], the recentring's ERM on (0/1), the whole
# turns added to the running segment's angles [rad] (the branch nearest the shaft when
# it began), that segment's index and the station's time at the script's start [s] (NaN
# until the station's first reading).
_ALPHA, _RECENTRE_ON, _OFFSET, _SEGMENT, _ORIGIN = 0, 1, 2, 3, 4


class ProbeScript(LeafSystem):
    """The protocol's commands against the station's time since the start.

    .. pydrake_system::

        name: ProbeScript
        input_ports:
        - estimated_state
        - station_time
        output_ports:
        - steering_angle_command
        - motor_command
        - clock

    The schedule runs on ``station_time`` [s], the station's own clock (StationClock: the
    simulated station's time, or the driver's or the SIL's status timestamps; NaN before
    its first reading), from its first reading: a station that runs slower than the
    probe's wall clock (a loaded SIL) gets every rest and action whole on its own clock.
    ``clock`` is (the station's time since the start [s], the station's time at the
    start [s]); before the first reading (0, NaN), the motor off.

    In a segment's action the commands are the protocol's, functions of time alone (each
    angle plus the whole turns that put the segment's first angle nearest the shaft), so
    that the station and a recorder sampling at the same instant see the same command.
    In the rests the shaft command slews to the action's first angle at SLEW_RATE_RAD_S,
    updated every TICK_S. The recentring reads ``estimated_state`` (r [m], phi [rad], psi
    [rad] in O) every TICK_S: the shaft slewing to -r-hat and the ERM on at
    RECENTRE_FREQUENCY_HZ while r > RECENTRE_TOLERANCE_M, else the ERM off and the shaft
    held. Once the protocol is over the motor is off and the shaft held.
    """

    def __init__(self, segments):
        LeafSystem.__init__(self)
        self.segments = list(segments)
        self.starts = schedule(self.segments)
        self._estimate_port = self.DeclareVectorInputPort("estimated_state", 3)
        self._clock_port = self.DeclareVectorInputPort("station_time", 1)
        self._state_index = self.DeclareDiscreteState([0.0, 0.0, 0.0, -1.0, math.nan])
        self.DeclarePeriodicDiscreteUpdateEvent(TICK_S, 0.0, self._update)
        state = {self.xd_ticket(), self._clock_port.ticket()}
        self.DeclareVectorOutputPort("steering_angle_command", 1, self._calc_steering,
                                     prerequisites_of_calc=state)
        self.DeclareVectorOutputPort("motor_command", 3, self._calc_motor,
                                     prerequisites_of_calc=state)
        self.DeclareVectorOutputPort("clock", 2, self._calc_clock,
                                     prerequisites_of_calc=state)

    @property
    def duration_s(self) -> float:
        return self.starts[-1]

    def segment_at(self, t: float) -> int:
        """The index of the segment running at ``t`` [s] (len(segments) after the end)."""
        return bisect.bisect_right(self.starts, t + 1e-9) - 1

    def _clock(self, context) -> tuple:
        """(the station's time since the start [s], its time at the start [s]): (0, NaN)
        before its first reading."""
        now = float(self._clock_port.Eval(context)[0])
        origin = context.get_discrete_state(self._state_index).value()[_ORIGIN]
        origin = now if math.isnan(origin) else origin
        return (0.0, math.nan) if math.isnan(now) else (now - origin, origin)

    def _active(self, context):
        """(segment index, segment or None after the end, time into it [s])."""
        elapsed = self._clock(context)[0]
        k = self.segment_at(elapsed)
        if k >= len(self.segments):
            return k, None, 0.0
        return k, self.segments[k], elapsed - self.starts[k]

    def _update(self, context, discrete_state):
        x = context.get_discrete_state(self._state_index).value().copy()
        x[_ORIGIN] = self._clock(context)[1]
        if math.isnan(x[_ORIGIN]):  # no reading of the station's clock yet: hold
            discrete_state.get_mutable_vector(self._state_index).SetFromVector(x)
            return
        k, segment, t = self._active(context)
        if k != x[_SEGMENT]:
            x[_SEGMENT] = k
            if segment is not None:
                first = segment.steering[0][1]
                x[_OFFSET] = 2 * math.pi * round((x[_ALPHA] - first) / (2 * math.pi))
        x[_RECENTRE_ON] = 0.0
        step = SLEW_RATE_RAD_S * TICK_S
        if segment is None:
            pass
        elif segment.kind == "recentre":
            r, phi = self._estimate_port.Eval(context)[:2]
            if r > RECENTRE_TOLERANCE_M:
                x[_RECENTRE_ON] = 1.0
                x[_ALPHA] += np.clip(math.remainder(phi + math.pi - x[_ALPHA], 2 * math.pi),
                                     -step, step)
        elif t < segment.rest_s:
            target = segment.steering[0][1] + x[_OFFSET]
            x[_ALPHA] += np.clip(target - x[_ALPHA], -step, step)
        else:
            x[_ALPHA] = steering_at(segment, t) + x[_OFFSET]
        discrete_state.get_mutable_vector(self._state_index).SetFromVector(x)

    def _calc_steering(self, context, output):
        k, segment, t = self._active(context)
        x = context.get_discrete_state(self._state_index).value()
        in_action = (segment is not None and segment.kind != "recentre"
                     and t >= segment.rest_s and x[_SEGMENT] == k)
        output.SetAtIndex(0, steering_at(segment, t) + x[_OFFSET] if in_action
                          else x[_ALPHA])

    def _calc_motor(self, context, output):
        _, segment, t = self._active(context)
        if segment is None or math.isnan(self._clock(context)[1]):
            command = MOTOR_OFF
        elif segment.kind == "recentre":
            on = context.get_discrete_state(self._state_index).value()[_RECENTRE_ON]
            command = (RECENTRE_FREQUENCY_HZ, 1.0, 0.1) if on else MOTOR_OFF
        else:
            command = motor_at(segment, t)
        output.SetFromVector(np.asarray(command, dtype=float))

    def _calc_clock(self, context, output):
        output.SetFromVector(self._clock(context))
