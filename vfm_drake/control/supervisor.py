"""Algorithm1Supervisor: the paper's Algorithm 1 as a Drake state machine, with our
additions each in a module of its own (pause, aiming, rotation_stop, fine_alignment)."""

from __future__ import annotations

import math
import operator

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from vfm_drake.config import ControllerParams
from vfm_drake.config.schema import KERNELS
from vfm_drake.control import aiming, circle, fine_alignment, pause, rotation_stop, slew_drag
from vfm_drake.control.fine_alignment import Stroke
from vfm_drake.control.phases import Failure, Phase
from vfm_drake.control.readings import at_goal, goal_distance, target_distance, translation_aim
from vfm_drake.control.rotation_stop import RotationState
from vfm_drake.control.supervisor_compiled import compile_decisions
from vfm_drake.control.supervisor_ports import (
    Readings,
    RecordCache,
    SupervisorInputs,
    SupervisorOutputs,
    shared_layout,
)
from vfm_drake.control.supervisor_state import MotorCommand, SupervisorState
from vfm_drake.control.supervisor_steering import SupervisorSteering
from vfm_drake.systems.state_view import state_view

_ROTATION_PHASES = (Phase.INITIATE_CIRCLE, Phase.KICK, Phase.ROTATE)
_TRANSLATIONS = (Phase.MOVE_TO_COM, Phase.RETURN_TO_COM, Phase.MOVE_TO_GOAL)
_STOPPED = (Phase.DONE, Phase.FAILED)
# The slots the steering aim reads, and the phases it tells apart as floats (its state slots).
_AIM_FIELDS = ("phase", "kick_sign", "bearing_rad", "alignment.aim_rad", "alignment.offset_rad",
               "alignment.stage", "alignment.stage_start_s", "alignment.stroke_rad",
               "pause.paused", "pause.released", "pause.hold_rad", "goal.x_m", "goal.y_m",
               "motor.frequency_hz", "motor.duty_cycle", "motor.pulse_period_s")
_INITIATE_CIRCLE, _KICK, _ROTATE, _ALIGN = (
    float(phase) for phase in (Phase.INITIATE_CIRCLE, Phase.KICK, Phase.ROTATE, Phase.ALIGN))
_FORWARD = float(Stroke.FORWARD)


class Algorithm1Supervisor(LeafSystem):
    """Algorithm 1 (docs/design.md, "Algorithm 1"): the position first through O, the
    orientation by the cyclic motion (then, by default, the fine alignment at O), then the
    position out to the goal, the translations steered by eq. 14.

    .. pydrake_system::

        name: Algorithm1Supervisor
        input_ports:
        - estimate
        - goal
        - steering_angle_measured (optional)
        - filter_state (with pose_filter)
        output_ports:
        - steering_aim
        - steering_deadband
        - motor_command
        - phase
        - failure
        - steering_alpha

    Inputs (frame O; supervisor_ports.py): ``estimate`` (7), PoseFilter's pose (x [m],
    y [m], psi [rad], psi unwrapped: every decision and every aim is taken from it), rates
    (vx, vy [m/s], psidot [rad/s], nan until known) and valid flag, predicted to the
    evaluation's time; ``goal`` (3): (r_g [m], phi_g [rad], psi_g [rad]), read at
    initialisation (a trial's goal is constant);
    ``steering_angle_measured`` (1, optional): the shaft's encoder angle [rad];
    ``filter_state`` (declared with ``pose_filter``, the PoseFilter feeding ``estimate``
    and driven by ``motor_command``, and then required): that filter's state, from which
    the supervisor then predicts the same estimate itself, under the motor command of its
    own state, which ``motor_command`` copies (SupervisorInputs); ``estimate`` is then
    not read.

    Outputs:

    - ``steering_aim`` (1): the shaft's absolute direction alpha [rad] the phase wants, for
      SteeringFrame: r-hat + theta in the rotation phases (theta = 0 out to r_c, r-hat by
      phi_hat; from the kick on r-hat by psi_hat plus the body-fixed bearing, circle.py,
      theta the kick's +-theta_dt, then pi); in the translations eq. 14's direction from
      the COM to the target (O, then the goal); in ALIGN the direction from the COM to
      the goal plus the stroke.
    - ``steering_deadband`` (1) [rad]: how far the aim may move before the shaft follows:
      infinite (held) while the motor is off and within steering_hold_radius_m of the
      target; 0 for the pause's aim, in the rotation phases and in ALIGN; in a running
      translation the miss deadband asin(eps_r / d) (aiming.miss_deadband), but infinite
      in MOVE_TO_GOAL within the drag hold distance k eps_r / eps_psi of the goal
      (aiming.drag_hold_distance_m, k learnt by slew_drag.py).
    - ``motor_command`` (3): frequency_hz, duty_cycle, pulse_period_s (the station's).
    - ``phase`` (1): the Phase; ``failure`` (1): the Failure.
    - ``steering_alpha`` (1) [rad]: the shaft command before the lead limit, as a
      SteeringFrame fed by ``steering_aim`` and ``steering_deadband`` would sample it
      every ``params.steering_period_s`` (supervisor_steering.py), for a LeadLimit.

    Updated every ``params.period_s`` (the camera rate). Every phase starts through a pause
    with the motor off (pause.py), but for ROTATE, into which the kick runs at omega_o; a
    running translation whose aim swings from the shaft by more than max_running_slew_rad,
    or whose object spins, starts again through one (aiming.py). The way out to r_c uses
    the translation drive. The rotation phases end by rotation_stop.py; the rotation is
    skipped when psi is already within its tolerance at O, and repeated (up to
    max_rotations) when the object settles outside it on its circle, or is outside it at O.
    With fine_alignment, ALIGN (fine_alignment.py) finishes the orientation at O. After
    timeout_s, or with the estimate invalid for longer than max_estimate_loss_s, the phase
    becomes FAILED and the motor stays off.

    ``kernels`` "compiled" (the default) runs the update, the steering and the aim as
    supervisor_kernel.py's compiled transcription of these methods (supervisor_compiled.py;
    the same trajectories bit for bit), "python" these methods, the reference.
    """

    def __init__(self, params: ControllerParams, pose_filter=None, *,
                 kernels: str = "compiled"):
        LeafSystem.__init__(self)
        if kernels not in KERNELS:
            raise ValueError(f"kernels = {kernels!r} is not allowed: must be one of "
                             f"{', '.join(KERNELS)}")
        if isinstance(params.cyclic_radius_m, str):
            raise ValueError(f"cyclic_radius_m = {params.cyclic_radius_m!r}: resolve it for "
                             "the object first (config.cyclic_radius.resolve_cyclic_radius)")
        self._params = params
        self._layout = shared_layout(SupervisorState)
        self._inputs = SupervisorInputs(self, pose_filter)
        initial = self._layout.pack(SupervisorState(RotationState(
            params.coast_deceleration_rad_s2)))
        # An int: the bindings take it faster than a DiscreteStateIndex, at every tick.
        self._state_index = int(self.DeclareDiscreteState(BasicVector(initial)))
        self._inputs.read_goal_at_initialization(self, self._state_index, self._layout)
        self._aim_slots = operator.itemgetter(*(self._layout.index(f) for f in _AIM_FIELDS))
        self._record = RecordCache(self._layout)  # the update's record, tick to tick
        self._compiled = compiled = (compile_decisions(params, self._inputs, self._state_index)
                                     if kernels == "compiled" else None)
        self._on_stop = None
        self._aim_port = self.DeclareVectorOutputPort(
            "steering_aim", 1, self._calc_aim if compiled is None else compiled.calc_aim,
            prerequisites_of_calc={self.all_state_ticket()} | self._inputs.tickets())
        self._outputs = SupervisorOutputs(self, self._layout, initial)
        if compiled is not None:
            compiled.connect_outputs(self._outputs.groups)
        self.DeclarePeriodicDiscreteUpdateEvent(
            params.period_s, 0.0, self._update if compiled is None else compiled.update)
        self._steering = SupervisorSteering(
            self, params.steering_period_s, shaft=self._inputs.shaft, read=self._read_state,
            deadband_slot=self._layout.index("steering_deadband_rad"), aim=self._aim,
            compiled=compiled)

    def call_on_stop(self, callback) -> None:
        """Has the update that enters DONE or FAILED call ``callback()`` (a run arms its
        monitor there, trial.RunMonitor: Drake calls it at the end of that step, where a
        monitor called after every step finds the phase)."""
        self._on_stop = callback
        if self._compiled is not None:
            self._compiled.call_on_stop(callback)

    @property
    def kernels(self) -> str:
        """The decisions' kernels: "compiled", or "python" (asked for, or numba missing)."""
        return "python" if self._compiled is None else "compiled"

    def coast_deceleration(self, context) -> float:
        """The coast deceleration beta [rad/s^2] learnt so far (initially
        ``coast_deceleration_rad_s2``), from this system's context."""
        return self._state(context).rotation.coast_deceleration_rad_s2

    def phase_view(self, context) -> np.ndarray:
        """The ``phase`` output in ``context`` (this system's) as a read-only numpy view of
        the state behind it, current as long as ``context`` lives (systems.state_view):
        for a monitor reading it at every step."""
        return state_view(context, self._outputs.state_index["phase"])

    def _state(self, context) -> SupervisorState:
        return self._layout.unpack(context.get_discrete_state(self._state_index).value())

    def _calc_aim(self, context, output):
        output.SetAtIndex(0, self._aim(context, self._read_state(context)))

    def _read_state(self, context) -> list:
        """This system's state vector in ``context``, as python floats."""
        return context.get_discrete_state(self._state_index).value().tolist()

    def _aim(self, context, values: list) -> float:
        """The ``steering_aim`` [rad] by ``values`` (_read_state's). A few slots read as
        python floats, the phase compared as a number (constructing the enum costs more
        than the comparisons), and the pose (the filter's estimate, predicted to now)
        evaluated only where the aim depends on it, not while a pause holds the shaft or
        in ALIGN."""
        (phase, kick_sign, bearing, align_aim, align_offset, stage, stage_start, stroke,
         paused, released, hold, goal_x, goal_y, *motor) = self._aim_slots(values)
        if paused > 0.5 and math.isfinite(hold) and released < 0.5:
            return hold  # pause.holds_where_it_was
        if phase == _ALIGN:  # the stroke about the aim
            offset = align_offset
            if stage == _FORWARD:
                offset = fine_alignment.forward_offset(
                    stroke, context.get_time() - stage_start, self._params)
            return align_aim + offset
        x, y, psi = self._inputs.pose(context, motor)
        if phase == _INITIATE_CIRCLE:
            return math.atan2(y, x)
        if phase == _KICK or phase == _ROTATE:
            theta = math.pi if phase == _ROTATE else kick_sign * self._params.kick_angle_rad
            return circle.rotation_aim(psi, bearing, theta)
        return translation_aim(x, y, phase, goal_x, goal_y)

    def _update(self, context, discrete_state):
        p = self._params
        # The next state arrives initialised to the current one, and no other event
        # writes this group: the current state read there, for less than from context.
        s = self._record.unpack(discrete_state.get_value(self._state_index))
        stopped, goal = s.phase in _STOPPED, s.goal
        now = self._inputs.read(
            context, lambda x, y: translation_aim(x, y, s.phase, goal.x_m, goal.y_m),
            (s.motor.frequency_hz, s.motor.duty_cycle, s.motor.pulse_period_s), goal)
        s.last_valid_s = now.t if now.valid else s.last_valid_s
        s.rate_known_s = now.t if math.isfinite(now.psi_rate) else s.rate_known_s
        if s.phase in (Phase.KICK, Phase.ROTATE):
            s.bearing_rad = circle.bearing_update(s.bearing_rad, now.phi, now.psi, p)
        if s.phase not in _STOPPED:
            if now.t >= p.timeout_s:
                s.failure = Failure.TIMEOUT
            elif now.t - s.last_valid_s > p.max_estimate_loss_s:
                s.failure = Failure.ESTIMATE_LOST
            if s.failure != Failure.NONE:
                self._enter(s, Phase.FAILED, now)
        if s.phase in _STOPPED:
            s.motor.frequency_hz, s.steering_deadband_rad = 0.0, pause.hold_deadband(s.pause)
        elif not s.pause.paused:
            self._run_phase(s, now)
        elif self._pause_over(s, now):  # the phase starts now
            s.pause.paused, s.phase_start_s = False, now.t
            self._run_phase(s, now)
        packed = self._layout.pack(s)
        discrete_state.set_value(self._state_index, packed)
        self._record.keep(s, packed, self._outputs.write(discrete_state, packed,
                                                         self._record.values))
        if self._on_stop is not None and s.phase in _STOPPED and not stopped:
            self._on_stop()

    def _pause_over(self, s: SupervisorState, now: Readings) -> bool:
        """One period of the pause before the current phase (pause.py), the motor off;
        whether it is over. After a rotation, the first rest also decides whether to
        rotate again, learning the coast."""
        p = self._params
        s.motor.frequency_hz, s.steering_deadband_rad = 0.0, pause.hold_deadband(s.pause)
        still = pause.at_rest(now.t - s.phase_start_s, now.psi_rate, p)
        if s.pause.aimed:
            if still:
                slew_drag.aim_settled(s.drag, now.psi, now.shaft)
            if still and self._aim_again(s, now):
                if self._re_aim_diverges(s, now, 0.0):
                    self._enter(s, Phase.RETURN_TO_COM, now)
                    return False
                slew_drag.aim_released(s.drag, now.psi, now.shaft)
                s.steering_deadband_rad, s.phase_start_s = 0.0, now.t
                s.pause.aims += 1
                return False
            return still
        if still and now.valid:
            if s.rotation.coasting and rotation_stop.rotate_again(
                    s.rotation, now.psi, now.psi_goal, p) and rotation_stop.on_circle(now.r, p):
                self._enter(s, Phase.INITIATE_CIRCLE, now)
            elif self._re_aim_diverges(s, now, s.pause.aim_deadband_rad):
                self._enter(s, Phase.RETURN_TO_COM, now)
            else:  # the aim: the shaft released for one period
                slew_drag.aim_released(s.drag, now.psi, now.shaft)
                s.steering_deadband_rad = s.pause.aim_deadband_rad
                s.pause.aimed, s.pause.released, s.phase_start_s = True, True, now.t
                if s.phase == Phase.ALIGN:
                    s.alignment.aim_rad = now.aim
        return False

    def _aim_again(self, s: SupervisorState, now: Readings) -> bool:
        """Whether a translation's shaft, aimed in this pause, must be aimed again (at most
        max_aims_per_pause aims)."""
        if s.phase not in _TRANSLATIONS or s.pause.aims >= self._params.max_aims_per_pause:
            return False
        return aiming.misses_target(now.aim, now.shaft, target_distance(s.phase, now),
                                    self._params)

    def _re_aim_diverges(self, s: SupervisorState, now: Readings, deadband_rad: float) -> bool:
        """Whether MOVE_TO_GOAL's aim due now (the shaft moving unless within
        ``deadband_rad`` [rad] of it) would drag the COM round the contact at least as far
        as it is from the goal (slew_drag.py): the way to the goal then goes back through O,
        where an aim has no lever arm, and the orientation is decided there again."""
        turn = aiming.slew(now.aim, now.shaft)
        if s.phase != Phase.MOVE_TO_GOAL or abs(turn) <= deadband_rad:
            return False
        fraction = self._drag_fraction(s)
        return slew_drag.re_aim_diverges(fraction, turn, now.r, goal_distance(now))

    def _drag_fraction(self, s: SupervisorState) -> float:
        """The drag fraction k learnt from the pauses' aims (slew_drag.py), nan until known."""
        return slew_drag.drag_fraction(
            s.drag, self._params.orientation_tolerance_rad / slew_drag.RESOLUTION)

    def _enter(self, s: SupervisorState, phase: Phase, now: Readings):
        """Starts the pause before ``phase``: motor off, the shaft held. At DONE and FAILED
        the shaft stays held; after ALIGN the shaft already points at the goal, so
        MOVE_TO_GOAL's aim moves it only if it would miss."""
        aligned = s.phase == Phase.ALIGN
        s.phase, s.phase_start_s = phase, now.t
        s.motor.frequency_hz = 0.0
        aim_deadband = 0.0
        if phase == Phase.ALIGN:
            fine_alignment.start(s.alignment)
        elif phase == Phase.MOVE_TO_GOAL and aligned:
            aim_deadband = aiming.miss_deadband(goal_distance(now),
                                                self._params.position_tolerance_m)
        elif phase == Phase.KICK:
            s.kick_sign = circle.kick_sign(now.psi, now.psi_goal, self._params)
            s.bearing_rad = circle.bearing_start(now.phi, now.psi)
        # The kick's slew is made with the motor on, so the pause before it holds the
        # shaft along r-hat, as DONE and FAILED hold theirs; every pause holds the shaft
        # where it is now until an aim releases it (pause.holds_where_it_was).
        pause.start(s.pause, aimed=phase in _STOPPED or phase == Phase.KICK,
                    aim_deadband_rad=aim_deadband, shaft_rad=now.shaft)
        s.steering_deadband_rad = pause.hold_deadband(s.pause)

    def _run_phase(self, s: SupervisorState, now: Readings):
        """One period of the current phase: its exit test, else its steering and drive."""
        p = self._params
        phase = s.phase
        rotating = phase == Phase.ROTATE
        if phase in _ROTATION_PHASES and (
                (rotating and (rotation_stop.collapsed(now.r, p) or rotation_stop.spin_stalled(
                    now.t - s.phase_start_s, now.psi_rate, now.t - s.rate_known_s, p)))
                or rotation_stop.should_stop(now.psi, now.psi_rate, now.psi_goal,
                                             s.rotation.coast_deceleration_rad_s2, p)):
            rotation_stop.record_stop(s.rotation, now.psi, now.psi_rate)
            self._enter(s, Phase.RETURN_TO_COM, now)
            return
        if phase == Phase.INITIATE_CIRCLE and rotation_stop.circle_initiation_stalled(
                now.t - s.phase_start_s, p):
            rotation_stop.give_up(s.rotation, p)  # the orientation is left to ALIGN, if any
            self._enter(s, Phase.RETURN_TO_COM, now)
            return
        if phase == Phase.ALIGN:
            s.motor.frequency_hz, s.steering_deadband_rad = 0.0, 0.0
            if fine_alignment.step(
                    s.alignment, now.t, now.psi, now.psi_rate, now.psi_goal, p, aim_rad=now.aim,
                    aim_tolerance_rad=aiming.miss_deadband(goal_distance(now),
                                                           p.position_tolerance_m)):
                self._enter(s, Phase.MOVE_TO_GOAL, now)
            return
        next_phase = self._exit(s, now)
        if next_phase == Phase.ROTATE:
            # No pause: the shaft's slew from theta_dt to pi under vibration starts the spin
            # (its drag through the patch); a pause would slew with the motor off.
            phase, s.phase, s.phase_start_s = next_phase, next_phase, now.t
        elif next_phase is not None:
            self._enter(s, next_phase, now)
            return
        if phase in _TRANSLATIONS and aiming.runaway_spin(now.psi_rate, p):
            self._enter(s, phase, now)
            return
        near = target_distance(phase, now)
        if near < p.steering_hold_radius_m:  # the direction is mostly noise: hold
            s.steering_deadband_rad = math.inf
        elif phase in _TRANSLATIONS:
            if aiming.runaway_slew(now.aim, now.shaft, p):
                self._enter(s, phase, now)
                return
            s.steering_deadband_rad = aiming.miss_deadband(near, p.position_tolerance_m)
            if phase == Phase.MOVE_TO_GOAL and near < aiming.drag_hold_distance_m(
                    self._drag_fraction(s), p):
                s.steering_deadband_rad = math.inf
        else:
            s.steering_deadband_rad = 0.0
        if phase in _TRANSLATIONS or phase == Phase.INITIATE_CIRCLE:
            # The way out to r_c too: at omega_o the drift under theta = 0 stops at r*
            # (stable there), short of r_c (physics/cyclic_radius.py).
            duty = p.duty_cycle if p.translation == "duty" else 1.0
            s.motor = MotorCommand(p.translation_frequency_hz, duty, p.pulse_period_s)
        else:
            s.motor = MotorCommand(p.rotation_frequency_hz, 1.0, p.pulse_period_s)

    def _exit(self, s: SupervisorState, now: Readings) -> Phase | None:
        """The phase that Algorithm 1 goes on to now, or None to stay (ROTATE ends by
        rotation_stop, ALIGN by fine_alignment)."""
        p = self._params
        at_o = now.r <= p.position_tolerance_m
        to_goal = Phase.ALIGN if p.fine_alignment else Phase.MOVE_TO_GOAL
        if s.phase == Phase.MOVE_TO_COM and at_o:
            rotated = rotation_stop.rotated(now.psi, now.psi_goal, p)
            return to_goal if rotated else Phase.INITIATE_CIRCLE
        if s.phase == Phase.INITIATE_CIRCLE and now.r >= p.cyclic_radius_m:
            return Phase.KICK
        if s.phase == Phase.KICK and now.t - s.phase_start_s >= p.kick_duration_s:
            return Phase.ROTATE
        if s.phase == Phase.RETURN_TO_COM and at_o:
            # Algorithm 1's do-while decided at O: the way back can turn the object.
            again = (not rotation_stop.rotated(now.psi, now.psi_goal, p)
                     and s.rotation.rotations < p.max_rotations)
            return Phase.INITIATE_CIRCLE if again else to_goal
        if s.phase == Phase.MOVE_TO_GOAL and at_goal(now, p):
            return Phase.DONE
        return None
