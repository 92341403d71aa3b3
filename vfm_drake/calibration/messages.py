"""The probe's LCM messages as systems: segment markers, pose estimates and, on the
simulated station (which has no driver), the status a driver would publish."""

from __future__ import annotations

import math

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from vfm_drake.lcmtypes import lcmt_vfm_pose, lcmt_vfm_probe_segment, lcmt_vfm_status


class SegmentMarkerEncoder(LeafSystem):
    """The running segment of ``script`` (a ProbeScript) as an lcmt_vfm_probe_segment
    (kind "end" after the last), stamped with the context time.

    .. pydrake_system::

        name: SegmentMarkerEncoder
        output_ports:
        - segment_marker
    """

    def __init__(self, script, protocol: str):
        LeafSystem.__init__(self)
        self._script = script
        self._protocol = protocol
        self.DeclareAbstractOutputPort(
            "segment_marker", lambda: AbstractValue.Make(lcmt_vfm_probe_segment()),
            self._calc, prerequisites_of_calc={self.time_ticket()})

    def _calc(self, context, output):
        now = context.get_time()
        script = self._script
        k = script.segment_at(now)
        m = lcmt_vfm_probe_segment()
        m.utime = int(round(1e6 * now))
        m.protocol, m.segment_count, m.index = self._protocol, len(script.segments), k
        if k >= len(script.segments):
            m.kind = m.name = "end"
            m.start_utime = m.action_utime = m.end_utime = int(round(1e6 * script.starts[-1]))
        else:
            segment = script.segments[k]
            m.kind, m.name, m.fit = segment.kind, segment.name, segment.fit
            m.start_utime = int(round(1e6 * script.starts[k]))
            m.action_utime = int(round(1e6 * (script.starts[k] + segment.rest_s)))
            m.end_utime = int(round(1e6 * script.starts[k + 1]))
        output.set_value(m)


class PoseMessageEncoder(LeafSystem):
    """A pose estimator's outputs and the station's measured shaft angle as an
    lcmt_vfm_pose stamped with the context time (capture_utime -1 and not valid before
    the first frame).

    ``state_period_s``, for the simulated station: its object_state holds, through each
    fused block, the state at the block's end, so a frame captured within a block shows
    that end's state; capture_utime is then that end (a frame on a block's start shows
    the start's), the time of the state the estimate is of.

    .. pydrake_system::

        name: PoseMessageEncoder
        input_ports:
        - estimated_state
        - measurement_valid
        - measurement_time
        - steering_angle_measured
        output_ports:
        - pose
    """

    def __init__(self, state_period_s: float | None = None):
        LeafSystem.__init__(self)
        self._period = state_period_s
        self._estimate = self.DeclareVectorInputPort("estimated_state", 3)
        self._valid = self.DeclareVectorInputPort("measurement_valid", 1)
        self._time = self.DeclareVectorInputPort("measurement_time", 1)
        self._shaft = self.DeclareVectorInputPort("steering_angle_measured", 1)
        self.DeclareAbstractOutputPort("pose", lambda: AbstractValue.Make(lcmt_vfm_pose()),
                                       self._calc)

    def _calc(self, context, output):
        m = lcmt_vfm_pose()
        m.utime = int(round(1e6 * context.get_time()))
        capture = float(self._time.Eval(context)[0])
        if self._period is not None and math.isfinite(capture):
            capture = math.ceil(capture / self._period - 1e-6) * self._period
        m.r_m, m.phi_rad, m.psi_rad = (float(v) for v in self._estimate.Eval(context))
        m.valid = bool(self._valid.Eval(context)[0] > 0.5) and math.isfinite(capture)
        m.capture_utime = int(round(1e6 * capture)) if math.isfinite(capture) else -1
        m.steering_angle_measured_rad = float(self._shaft.Eval(context)[0])
        output.set_value(m)


class StatusMessageEncoder(LeafSystem):
    """The simulated station's measured shaft angle and applied motor command as the
    lcmt_vfm_status a started, healthy driver publishes, stamped with the context time.

    .. pydrake_system::

        name: StatusMessageEncoder
        input_ports:
        - steering_angle_measured
        - motor_command
        output_ports:
        - vfm_status
    """

    def __init__(self):
        LeafSystem.__init__(self)
        self._shaft = self.DeclareVectorInputPort("steering_angle_measured", 1)
        self._motor = self.DeclareVectorInputPort("motor_command", 3)
        self.DeclareAbstractOutputPort("vfm_status",
                                       lambda: AbstractValue.Make(lcmt_vfm_status()),
                                       self._calc)

    def _calc(self, context, output):
        s = lcmt_vfm_status()
        s.utime = int(round(1e6 * context.get_time()))
        s.steering_angle_measured_rad = float(self._shaft.Eval(context)[0])
        s.homed = s.running = True
        s.motor_frequency_hz = float(self._motor.Eval(context)[0])
        s.motor_state = (lcmt_vfm_status.MOTOR_ON if s.motor_frequency_hz > 0.0
                         else lcmt_vfm_status.MOTOR_OFF)
        output.set_value(s)
