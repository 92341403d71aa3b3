"""The probe's LCM messages as systems: the station's clock, segment markers and, on the
simulated station, the pose estimates and the status a driver would publish (the hardware
probe's pose estimates: frame_poses.FramePoseEstimator)."""

from __future__ import annotations

import math

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from vfm_drake.lcmtypes import lcmt_vfm_pose, lcmt_vfm_probe_segment, lcmt_vfm_status


class StationClock(LeafSystem):
    """The station's own clock [s]: the simulated station's time (the context time), or
    with ``from_status`` the ``utime`` of the latest ``vfm_status`` (the driver's or the
    SIL's clock; NaN before the first status: the subscriber's default has utime 0).

    .. pydrake_system::

        name: StationClock
        input_ports:
        - vfm_status (from_status only)
        output_ports:
        - station_time
    """

    def __init__(self, *, from_status: bool):
        LeafSystem.__init__(self)
        if from_status:
            self._status = self.DeclareAbstractInputPort(
                "vfm_status", AbstractValue.Make(lcmt_vfm_status()))
            self.DeclareVectorOutputPort("station_time", 1, self._calc_from_status)
        else:
            self.DeclareVectorOutputPort("station_time", 1, self._calc_from_context,
                                         prerequisites_of_calc={self.time_ticket()})

    def _calc_from_status(self, context, output):
        utime = self._status.Eval(context).utime
        output.SetAtIndex(0, 1e-6 * utime if utime > 0 else math.nan)

    def _calc_from_context(self, context, output):
        output.SetAtIndex(0, context.get_time())


class SegmentMarkerEncoder(LeafSystem):
    """The running segment of ``script`` (a ProbeScript, its ``clock`` output on the
    input ``clock``) as an lcmt_vfm_probe_segment (kind "end" after the last; index -1,
    kind "wait", before the station's first reading), stamped with the context time; the
    segment's times are the station's clock.

    The segment shown advances by at most one every ``period_s`` (a discrete update), so
    that every segment gets its markers even when the station's clock jumps over a short
    one (a probe stalled on a loaded machine for 1.5 s skipped a recentring's, and the
    log was unusable); ``shown`` is the index shown (len(segments): the end).

    .. pydrake_system::

        name: SegmentMarkerEncoder
        input_ports:
        - clock
        output_ports:
        - segment_marker
    """

    def __init__(self, script, protocol: str, period_s: float):
        LeafSystem.__init__(self)
        self._script = script
        self._protocol = protocol
        self._clock = self.DeclareVectorInputPort("clock", 2)
        self._shown_index = self.DeclareDiscreteState([-1.0])
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._advance)
        self.DeclareAbstractOutputPort(
            "segment_marker", lambda: AbstractValue.Make(lcmt_vfm_probe_segment()),
            self._calc)

    def shown(self, context) -> int:
        """The index of the segment the markers show (this system's ``context``)."""
        return int(context.get_discrete_state(self._shown_index).value()[0])

    def _advance(self, context, discrete_state):
        elapsed, origin = (float(v) for v in self._clock.Eval(context))
        if not math.isnan(origin):
            running = self._script.segment_at(elapsed)
            discrete_state.get_mutable_vector(self._shown_index).SetAtIndex(
                0, float(min(running, self.shown(context) + 1)))

    def _calc(self, context, output):
        _, origin = (float(v) for v in self._clock.Eval(context))
        script = self._script
        k = self.shown(context)
        m = lcmt_vfm_probe_segment()
        m.utime = int(round(1e6 * context.get_time()))
        m.protocol, m.segment_count, m.index = self._protocol, len(script.segments), k

        def utime(t):  # a time of the schedule on the station's clock [us]
            return int(round(1e6 * (origin + t)))

        if math.isnan(origin) or k < 0:
            m.index, m.kind, m.name = -1, "wait", "waiting for the station's clock"
        elif k >= len(script.segments):
            m.kind = m.name = "end"
            m.start_utime = m.action_utime = m.end_utime = utime(script.starts[-1])
        else:
            segment = script.segments[k]
            m.kind, m.name, m.fit = segment.kind, segment.name, segment.fit
            m.start_utime = utime(script.starts[k])
            m.action_utime = utime(script.starts[k] + segment.rest_s)
            m.end_utime = utime(script.starts[k + 1])
        output.set_value(m)


class PoseMessageEncoder(LeafSystem):
    """The simulated station's pose estimator's outputs and measured shaft angle as an
    lcmt_vfm_pose stamped with the context time (capture_utime -1 and not valid before
    the first frame).

    ``capture_time`` [s] is the estimator's ``measurement_time``. The station's
    object_state holds, through each fused block (``state_period_s``), the state at the
    block's end, so a frame captured within a block shows that end's state; capture_utime
    is then that end (a frame on a block's start shows the start's), the time of the state
    the estimate is of (the SIL stamps its frames so itself, as a camera stamps its
    exposure: vfm_drake.hardware.camera_publisher.ExposureClock).

    .. pydrake_system::

        name: PoseMessageEncoder
        input_ports:
        - estimated_state
        - measurement_valid
        - capture_time
        - steering_angle_measured
        output_ports:
        - pose
    """

    def __init__(self, state_period_s: float):
        LeafSystem.__init__(self)
        self._period = state_period_s
        self._estimate = self.DeclareVectorInputPort("estimated_state", 3)
        self._valid = self.DeclareVectorInputPort("measurement_valid", 1)
        self._time = self.DeclareVectorInputPort("capture_time", 1)
        self._shaft = self.DeclareVectorInputPort("steering_angle_measured", 1)
        self.DeclareAbstractOutputPort("pose", lambda: AbstractValue.Make(lcmt_vfm_pose()),
                                       self._calc)

    def _calc(self, context, output):
        m = lcmt_vfm_pose()
        m.utime = int(round(1e6 * context.get_time()))
        capture = float(self._time.Eval(context)[0])
        if math.isfinite(capture):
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
