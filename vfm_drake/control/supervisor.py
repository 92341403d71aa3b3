"""Algorithm1Supervisor: the paper's Algorithm 1 as a Drake state machine."""

from __future__ import annotations

import enum
import math
import typing

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from vfm_drake.config import ControllerParams
from vfm_drake.control.phases import Failure, Phase
from vfm_drake.physics.angles import wrap_to_pi

# Layout of the discrete state vector.
_PHASE, _PHASE_START, _FREQUENCY, _DUTY, _PERIOD = 0, 1, 2, 3, 4
_KICK_SIGN, _LAST_VALID, _FAILURE, _TARGET_R, _TARGET_PHI, _PAUSED = 5, 6, 7, 8, 9, 10
_DEADBAND, _EXIT_PSI, _EXIT_RATE, _COAST_DECELERATION, _ROTATIONS, _COASTING = (
    11, 12, 13, 14, 15, 16)
_ALIGN_STAGE, _STAGE_START, _STROKE, _OFFSET, _STROKES = 17, 18, 19, 20, 21
_AIMED, _AIM_DEADBAND = 22, 23  # the pause's aim done; the deadband it is done with
_ALIGN_AIM = 24  # ALIGN's shaft direction without stroke [rad]: from the COM to the goal
_AIMS = 25  # aims made in this pause
_HISTORY_COUNT = 26
_PSI_HISTORY = 27  # then the last psi_hat samples [rad], unwrapped, oldest first


class _Stroke(enum.IntEnum):
    """ALIGN's stages: measure, turn the shaft slowly (the object sticks to the patch
    and turns with it), hold until still, slew back quickly (the patch slips)."""

    MEASURE = 0
    FORWARD = 1
    HOLD = 2
    BACK = 3

_ROTATION_PHASES = (Phase.INITIATE_CIRCLE, Phase.KICK, Phase.ROTATE)

_TRANSLATIONS = (Phase.MOVE_TO_COM, Phase.RETURN_TO_COM, Phase.MOVE_TO_GOAL, Phase.DONE,
                 Phase.FAILED)


class Algorithm1Supervisor(LeafSystem):
    """Algorithm 1: position first through O, orientation by the cyclic motion (then, by
    default, a fine alignment at O), then the position along r-hat, with eq. 14 (a
    PositionController) steering the translations.

    .. pydrake_system::

        name: Algorithm1Supervisor
        input_ports:
        - estimated_state
        - measurement_valid
        - goal
        - position_theta
        - position_estimate (optional)
        - steering_angle_measured (optional)
        output_ports:
        - theta
        - motor_command
        - position_target
        - phase
        - failure
        - steering_deadband

    - ``estimated_state`` (3): (r [m], phi [rad], psi [rad]) from the pose estimator.
    - ``measurement_valid`` (1): 1 while the estimate is fresh.
    - ``goal`` (3): (r_g [m], phi_g [rad], psi_g [rad]).
    - ``position_theta`` (1): eq. 14's theta [rad] for ``position_target``, from a
      PositionController.
    - ``position_estimate`` (2, optional): the COM position (x, y) [m] in O now, from a
      PositionController's window, by which MOVE_TO_GOAL decides where the object is
      relative to the goal (at it, past it, the deadband's distance); without it, the
      current estimate. One frame's noise met eps_r early: the disk stopped about 1.5 mm
      short of its goals. The phases at O and the rotation still decide by the current
      estimate: deciding r >= r_c by the fit ended INITIATE_CIRCLE later than a noisy
      frame does, and the ruler's kick then took the contact past its 10 mm inradius
      (4 drops in Table II's 10); r_c chosen per object would be the way to use it there.
    - ``steering_angle_measured`` (1, optional): the shaft's encoder angle [rad], the
      station's. A translation whose direction has swung more than
      ``max_running_slew_rad`` from the shaft (the object passed its target) starts
      again through a pause, so that the shaft never slews far with the motor on.
    - ``theta`` (1): steering angle relative to r-hat [rad], for SteeringFrame: the phase's
      constant (0 out to r_c, the kick's +-theta_dt, pi while rotating), in ALIGN the
      direction from the COM to the goal plus the stroke, less phi_hat, or
      in the translation phases ``position_theta`` passed straight through. Passing it
      through makes SteeringFrame add back the same phi_hat that eq. 14 subtracted, so the
      shaft points at the target; a theta sampled one camera frame earlier would carry
      the frame-to-frame jump of phi_hat (tens of degrees near O) into the shaft.
    - ``motor_command`` (3): frequency_hz, duty_cycle, pulse_period_s (the station's).
    - ``position_target`` (2): (r [m], phi [rad]) the translation phases steer to: O, then
      the goal.
    - ``phase`` (1): the Phase index; ``failure`` (1): the Failure index.
    - ``steering_deadband`` (1): for SteeringFrame's deadband input [rad], how far the
      commanded direction may move before the shaft follows it:
      - 0 for the first period of a pause, so the shaft turns once to the new phase's
        direction, in the rotation phases, where the shaft must follow r-hat round, and
        in ALIGN, which strokes it;
      - infinite (the shaft held) while the motor is off (pauses, DONE, FAILED), and
        where the direction the phase steers by is mostly the estimate's noise: within
        ``steering_hold_radius_m`` of O for the phases steering relative to r-hat, of the
        goal for MOVE_TO_GOAL;
      - in the translation phases otherwise asin(eps_r / d), d the distance to the
        target: the shaft re-aims when its line from the COM would miss the target by
        more than eps_r. A fixed angle would be too loose far away and too tight near the
        target, where the direction to it swings as the COM passes (the lateral error
        over a shrinking distance). Each slew drags the object through the patch by
        about the square of the slew's duration, so small early re-aims drag far less
        than late large ones.
      A shaft that followed every change of phi_hat would turn to and fro with its noise
      and, through the patch, spin the object; and it would keep turning with an object
      that rotates about O, so that nothing resists that rotation (the patch's torsional
      slip is psidot - alphadot). Held, it resists it.

    Discrete state updated every ``params.period_s`` (the camera rate). Every phase change
    passes through a pause with the motor off, Algorithm 1's "omega <- 0" between its
    steps. The object first comes to rest with the shaft held: ``phase_pause_s``, then
    until psidot_hat (the least-squares slope of psi_hat over ``rate_window_s``) is below
    ``settle_rate_rad_s``, at most ``max_settle_s``. Then the shaft turns once to the new
    phase's direction, aimed from the still object's estimate, and the object comes to
    rest again, since the slew drags it through the patch. In a translation that drag
    turns the object about O, and with it the target's direction: if the shaft's line
    then misses the target by more than eps_r, it is aimed again (at most
    ``max_aims_per_pause`` aims). If psi is already within the rotation's tolerance once
    at O, the rotation is skipped. A translation whose direction swings further than
    ``max_running_slew_rad`` from the measured shaft starts again through such a pause.

    Stopping the rotation. With the motor off a spinning object coasts on: only the
    patch's torsional friction brakes it, mu F_0 rho, which for the 100 mm disk is about
    3 rad/s^2, so 75 deg/s coasts some 15 deg. The rotation phases (the way out to r_c,
    the kick and the rotation itself) therefore end once psi_hat is within eps_psi of psi_g
    or would coast there: approaching psi_g at psidot_hat with at most psidot_hat^2 /
    (2 beta) to go. The coast deceleration beta starts at ``coast_deceleration_rad_s2``
    and is learnt from each coast (beta = rate^2 / (2 coast angle), the estimate's
    latency and the rotor's spin-down included). This is Algorithm 1's do-while on
    |psi - psi_g| > eps_psi taken to its settled value: when the object has settled
    outside eps_psi, the rotation starts again (out to r_c, kick the short way, rotate), up
    to ``max_rotations`` times, and then the supervisor goes on to the position. A
    rotation whose circle has collapsed into O (r_hat below ``steering_hold_radius_m``,
    where phi_hat, and so the shaft's theta = pi, is mostly noise) is stopped too. The way
    out to r_c that has not got there after ``max_circle_initiation_s`` (the drive at
    omega_o too weak so far out) ends the rotations.

    Fine alignment (ours; ``fine_alignment``, on by default). The shaft's slews between
    phases turn the object through the patch (a 180 degree slew with the motor off turns
    the 100 mm disk by 9 degrees and the rectangle by 47), and Algorithm 1 slews it at O,
    from theta = pi to the goal's direction, after the rotation. So with fine alignment
    the rotation only needs to bring psi within ``alignment_range_rad`` of psi_g, and the
    phase ALIGN, at O with the motor off and the shaft pointing from the COM to the goal
    (phi_g at O, as Algorithm 1 at r = 0; aimed once from the still object, since within
    eps_r of O the COM is up to eps_r off the ray at phi_g), finishes the orientation
    with strokes: the shaft turns by the error (at most
    ``alignment_stroke_rad``) at ``alignment_rate_rad_s``, slowly enough that the object
    sticks to the patch and turns with it, is held until the object is still, and slews
    straight back, the patch slipping, so the object keeps most of the stroke. It is the
    stick-slip principle of the VFM applied to the patch's torsion. After each stroke the
    settled psi_hat (the mean of the history) is measured; within eps_psi, or after
    ``max_alignment_strokes``, MOVE_TO_GOAL starts with the shaft already aimed.

    After ``timeout_s``, or with the estimate invalid for longer than
    ``max_estimate_loss_s``, the phase becomes FAILED and the motor stays off.
    """

    def __init__(self, params: ControllerParams):
        LeafSystem.__init__(self)
        self._params = params
        self._state_port = self.DeclareVectorInputPort("estimated_state", 3)
        self._valid_port = self.DeclareVectorInputPort("measurement_valid", 1)
        self._goal_port = self.DeclareVectorInputPort("goal", 3)
        self._position_theta_port = self.DeclareVectorInputPort("position_theta", 1)
        self._position_port = self.DeclareVectorInputPort("position_estimate", 2)
        self._shaft_port = self.DeclareVectorInputPort("steering_angle_measured", 1)
        self._history_length = max(2, round(params.rate_window_s / params.period_s) + 1)
        initial = np.zeros(_PSI_HISTORY + self._history_length)
        initial[_PHASE] = Phase.MOVE_TO_COM
        initial[_KICK_SIGN] = 1.0
        initial[_PAUSED] = 1.0  # start with the motor off
        initial[_AIMS] = 1.0  # the pause's aim to come
        initial[_DEADBAND] = math.inf  # the shaft held until the first valid estimate
        initial[_COAST_DECELERATION] = params.coast_deceleration_rad_s2
        self._state_index = self.DeclareDiscreteState(BasicVector(initial))
        self.DeclarePeriodicDiscreteUpdateEvent(params.period_s, 0.0, self._update)
        ticket = {self.discrete_state_ticket(self._state_index)}
        self._theta_port = self.DeclareVectorOutputPort(
            "theta", 1, self._calc_theta,
            prerequisites_of_calc=ticket | {self._position_theta_port.ticket(),
                                            self._state_port.ticket(),
                                            self._goal_port.ticket()})
        self._motor_port = self.DeclareVectorOutputPort(
            "motor_command", 3, lambda c, o: self._copy(c, o, _FREQUENCY, 3),
            prerequisites_of_calc=ticket)
        self._target_port = self.DeclareVectorOutputPort(
            "position_target", 2, lambda c, o: self._copy(c, o, _TARGET_R, 2),
            prerequisites_of_calc=ticket)
        self._phase_port = self.DeclareVectorOutputPort(
            "phase", 1, lambda c, o: self._copy(c, o, _PHASE, 1), prerequisites_of_calc=ticket)
        self._failure_port = self.DeclareVectorOutputPort(
            "failure", 1, lambda c, o: self._copy(c, o, _FAILURE, 1),
            prerequisites_of_calc=ticket)
        self._deadband_port = self.DeclareVectorOutputPort(
            "steering_deadband", 1, lambda c, o: self._copy(c, o, _DEADBAND, 1),
            prerequisites_of_calc=ticket)

    def coast_deceleration(self, context) -> float:
        """The coast deceleration beta [rad/s^2] learnt so far (initially
        ``coast_deceleration_rad_s2``), from this system's context."""
        return float(context.get_discrete_state(self._state_index).GetAtIndex(
            _COAST_DECELERATION))

    def _copy(self, context, output, start, size):
        output.SetFromVector(
            context.get_discrete_state(self._state_index).value()[start:start + size])

    def _calc_theta(self, context, output):
        s = context.get_discrete_state(self._state_index).value()
        phase = Phase(int(s[_PHASE]))
        if phase in _TRANSLATIONS:
            theta = self._position_theta_port.Eval(context)[0]
        elif phase == Phase.INITIATE_CIRCLE:
            theta = 0.0
        elif phase == Phase.KICK:
            theta = s[_KICK_SIGN] * self._params.kick_angle_rad
        elif phase == Phase.ALIGN:  # the shaft at the goal from the COM, + the stroke
            theta = s[_ALIGN_AIM] + s[_OFFSET] - self._state_port.Eval(context)[1]
        else:  # ROTATE
            theta = math.pi
        output.SetAtIndex(0, theta)

    def _translation_drive(self):
        p = self._params
        if p.translation == "duty":
            return p.translation_frequency_hz, p.duty_cycle, p.pulse_period_s
        return p.translation_frequency_hz, 1.0, p.pulse_period_s

    def _update(self, context, discrete_state):
        p = self._params
        s = context.get_discrete_state(self._state_index).value().copy()
        t = context.get_time()
        r, phi, psi = self._state_port.Eval(context).tolist()
        valid = self._valid_port.Eval(context)[0] > 0.5
        if valid:
            s[_LAST_VALID] = t
        psi = self._record_psi(s, psi)
        shaft = math.nan
        if self._shaft_port.HasValue(context):
            shaft = float(self._shaft_port.Eval(context)[0])
        x, y = r * math.cos(phi), r * math.sin(phi)
        if self._position_port.HasValue(context):
            x, y = self._position_port.Eval(context).tolist()
        now = _Readings(t, valid, r, phi, psi, *self._goal_port.Eval(context).tolist(),
                        self._psi_rate(s), float(self._position_theta_port.Eval(context)[0]),
                        shaft, x, y)
        phase = Phase(int(s[_PHASE]))
        if phase not in (Phase.DONE, Phase.FAILED):
            failure = Failure.NONE
            if t >= p.timeout_s:
                failure = Failure.TIMEOUT
            elif t - s[_LAST_VALID] > p.max_estimate_loss_s:
                failure = Failure.ESTIMATE_LOST
            if failure != Failure.NONE:
                s[_FAILURE] = failure
                self._enter(s, Phase.FAILED, now)
                phase = Phase.FAILED
        if phase in (Phase.DONE, Phase.FAILED):
            s[_FREQUENCY], s[_DEADBAND] = 0.0, math.inf
        elif s[_PAUSED] < 0.5:
            self._run_phase(phase, s, now)
        elif self._pause_over(s, now):  # the phase starts now
            s[_PAUSED], s[_PHASE_START] = 0.0, t
            self._run_phase(Phase(int(s[_PHASE])), s, now)
        discrete_state.set_value(self._state_index, s)

    def _record_psi(self, s, psi: float) -> float:
        """Appends psi_hat [rad] to the history, unwrapped; returns it unwrapped."""
        n, count = self._history_length, int(s[_HISTORY_COUNT])
        history = s[_PSI_HISTORY:_PSI_HISTORY + n]
        if count > 0:
            psi = history[-1] + wrap_to_pi(psi - history[-1])
        history[:-1] = history[1:].copy()
        history[-1] = psi
        s[_HISTORY_COUNT] = min(n, count + 1)
        return psi

    def _psi_rate(self, s) -> float:
        """psidot_hat [rad/s]: the least-squares slope of the psi_hat history; nan until
        the history is full."""
        n = self._history_length
        if s[_HISTORY_COUNT] < n:
            return math.nan
        k = np.arange(n) - 0.5 * (n - 1)
        history = s[_PSI_HISTORY:_PSI_HISTORY + n]
        return float(k @ history) / (float(k @ k) * self._params.period_s)

    def _pause_over(self, s, now) -> bool:
        """One period of the pause before the current phase, the motor off; whether it is
        over. The object is let come to rest with the shaft held (``phase_pause_s``, then
        until psidot_hat is below ``settle_rate_rad_s``, at most ``max_settle_s``); then
        the shaft is released for one period to turn to the phase's direction, from a
        still object's estimate, and the object is let come to rest again. After a
        rotation, the first rest also decides whether to rotate again."""
        p = self._params
        s[_FREQUENCY], s[_DEADBAND] = 0.0, math.inf
        elapsed = now.t - s[_PHASE_START]
        settled = abs(now.psi_rate) <= p.settle_rate_rad_s  # False while nan
        still = elapsed >= p.phase_pause_s - 1e-9 and (
            settled or elapsed >= p.max_settle_s - 1e-9)
        if s[_AIMED] > 0.5:
            if still and self._aim_again(s, now):
                s[_DEADBAND], s[_PHASE_START] = 0.0, now.t
                s[_AIMS] += 1.0
                return False
            return still
        if still and now.valid:
            if s[_COASTING] > 0.5 and self._rotate_again(s, now):
                self._enter(s, Phase.INITIATE_CIRCLE, now)
            else:
                s[_DEADBAND], s[_AIMED], s[_PHASE_START] = s[_AIM_DEADBAND], 1.0, now.t
                if s[_PHASE] == Phase.ALIGN:  # eq. 14 towards the goal
                    s[_ALIGN_AIM] = now.phi + now.position_theta
        return False

    def _aim_again(self, s, now) -> bool:
        """After an aim and the rest that follows it, whether a translation's shaft must
        be aimed again: its aim's slew has dragged the object round O through the patch
        (a 90 degree slew turns the 14 g card by 40 degrees), so that the shaft's line from
        the COM now misses the target by more than eps_r. Each aim drags the object by a
        fraction of the last, so the aims converge; at most ``max_aims_per_pause``."""
        phase = Phase(int(s[_PHASE]))
        if (phase not in _TRANSLATIONS or phase in (Phase.DONE, Phase.FAILED)
                or not math.isfinite(now.shaft) or s[_AIMS] >= self._params.max_aims_per_pause):
            return False
        distance = math.hypot(*_from_goal(now)) if phase == Phase.MOVE_TO_GOAL else now.r
        if distance < self._params.steering_hold_radius_m:
            return False
        swing = wrap_to_pi(now.phi + now.position_theta - now.shaft)
        return abs(swing) > self._miss_deadband(distance)

    def _rotate_again(self, s, now) -> bool:
        """At the end of the pause after a rotation: learns the coast deceleration from
        the coast, and says whether to rotate again (settled outside eps_psi, rotations
        left)."""
        p = self._params
        s[_COASTING] = 0.0
        rate = s[_EXIT_RATE]
        if math.isfinite(rate) and abs(rate) > p.settle_rate_rad_s:
            coast = max(math.copysign(1.0, rate) * (now.psi - s[_EXIT_PSI]),
                        p.orientation_tolerance_rad)
            s[_COAST_DECELERATION] = rate * rate / (2.0 * coast)
        return not self._rotated(now) and s[_ROTATIONS] < p.max_rotations

    def _rotation_tolerance(self) -> float:
        """How close to psi_g [rad] the rotation must bring psi: eps_psi, or with fine
        alignment the alignment's range."""
        p = self._params
        if p.fine_alignment:
            return max(p.orientation_tolerance_rad, p.alignment_range_rad)
        return p.orientation_tolerance_rad

    def _rotated(self, now) -> bool:
        """Whether psi_hat is within the rotation's tolerance of psi_g."""
        return abs(wrap_to_pi(now.psi - now.psi_goal)) <= self._rotation_tolerance()

    def _stop_rotating(self, s, now) -> bool:
        """Whether to stop the rotation: psi_hat is within eps_psi of psi_g (Algorithm 1),
        or the object, coasting with the motor off at the learnt deceleration, would end
        within the rotation's tolerance of psi_g, or it approaches psi_g and would coast
        past it."""
        remaining = wrap_to_pi(now.psi_goal - now.psi)
        if abs(remaining) <= self._params.orientation_tolerance_rad:
            return True
        rate = now.psi_rate if math.isfinite(now.psi_rate) else 0.0
        coast = math.copysign(rate * rate / (2.0 * s[_COAST_DECELERATION]), rate)
        if abs(wrap_to_pi(remaining - coast)) <= self._rotation_tolerance():
            return True
        return rate * remaining > 0.0 and abs(remaining) <= abs(coast)

    def _enter(self, s, phase, now):
        """Starts the pause before ``phase`` (see ``_pause_over``): motor off, the shaft
        held, the phase's target set. At DONE and FAILED the shaft stays held."""
        p = self._params
        aligned = s[_PHASE] == Phase.ALIGN  # the shaft already points at the goal
        s[_PHASE], s[_PHASE_START], s[_PAUSED] = phase, now.t, 1.0
        s[_FREQUENCY], s[_DEADBAND], s[_AIM_DEADBAND] = 0.0, math.inf, 0.0
        s[_AIMED] = float(phase in (Phase.DONE, Phase.FAILED))
        s[_AIMS] = 1.0
        if phase in (Phase.MOVE_TO_COM, Phase.RETURN_TO_COM):
            s[_TARGET_R], s[_TARGET_PHI] = 0.0, 0.0
        elif phase == Phase.ALIGN:
            s[_TARGET_R], s[_TARGET_PHI] = now.r_goal, now.phi_goal
            s[_ALIGN_STAGE], s[_OFFSET], s[_STROKES] = _Stroke.MEASURE, 0.0, 0.0
        elif phase == Phase.MOVE_TO_GOAL:
            s[_TARGET_R], s[_TARGET_PHI] = now.r_goal, now.phi_goal
            if aligned:
                s[_AIM_DEADBAND] = self._miss_deadband(math.hypot(*_from_goal(now)))
        elif phase == Phase.KICK:
            towards = wrap_to_pi(now.psi_goal - now.psi)
            sign = 1.0
            if p.kick_short_way and towards != 0.0:
                sign = p.kick_spin_sign * math.copysign(1.0, towards)
            s[_KICK_SIGN] = sign

    def _run_phase(self, phase, s, now):
        """One period of ``phase``: its exit test, else its steering and drive."""
        p = self._params
        at_o = now.r <= p.position_tolerance_m
        dx, dy = _from_goal(now)
        collapsed = phase == Phase.ROTATE and now.r < p.steering_hold_radius_m
        if phase in _ROTATION_PHASES and (collapsed or self._stop_rotating(s, now)):
            s[_EXIT_PSI], s[_EXIT_RATE], s[_COASTING] = now.psi, now.psi_rate, 1.0
            s[_ROTATIONS] += 1.0
            self._enter(s, Phase.RETURN_TO_COM, now)
            return
        if (phase == Phase.INITIATE_CIRCLE
                and now.t - s[_PHASE_START] >= p.max_circle_initiation_s):
            # omega_o cannot take the object out to r_c (the phone: its slip threshold is
            # 168 Hz at 2 mm and 204 Hz at r_c): no rotation can start, so none is tried
            # again, and the orientation is left to the fine alignment, if any.
            s[_ROTATIONS], s[_COASTING] = p.max_rotations, 0.0
            self._enter(s, Phase.RETURN_TO_COM, now)
            return
        if phase == Phase.ALIGN:
            self._align(s, now)
            return
        to_goal = Phase.ALIGN if p.fine_alignment else Phase.MOVE_TO_GOAL
        exits = {
            Phase.MOVE_TO_COM: (at_o, to_goal if self._rotated(now) else Phase.INITIATE_CIRCLE),
            Phase.INITIATE_CIRCLE: (now.r >= p.cyclic_radius_m, Phase.KICK),
            Phase.KICK: (now.t - s[_PHASE_START] >= p.kick_duration_s, Phase.ROTATE),
            Phase.RETURN_TO_COM: (at_o, to_goal),
            Phase.MOVE_TO_GOAL: (self._at_goal(now, dx, dy), Phase.DONE),
        }
        done, next_phase = exits.get(phase, (False, phase))  # ROTATE ends above
        if done:
            self._enter(s, next_phase, now)
            return
        near = math.hypot(dx, dy) if phase == Phase.MOVE_TO_GOAL else now.r
        if near < p.steering_hold_radius_m:
            s[_DEADBAND] = math.inf
        elif phase in _TRANSLATIONS:
            swing = wrap_to_pi(now.phi + now.position_theta - now.shaft)  # nan: no encoder
            if abs(swing) > p.max_running_slew_rad:
                self._enter(s, phase, now)
                return
            s[_DEADBAND] = self._miss_deadband(near)
        else:
            s[_DEADBAND] = 0.0
        if phase in _TRANSLATIONS:
            command = self._translation_drive()
        else:
            command = (p.rotation_frequency_hz, 1.0, p.pulse_period_s)
        s[_FREQUENCY], s[_DUTY], s[_PERIOD] = command

    def _miss_deadband(self, distance: float) -> float:
        """The translations' steering deadband [rad] at ``distance`` [m] from the target:
        the angle by which the shaft may be off the target's direction with its line from
        the COM still passing within eps_r of the target."""
        return math.asin(min(1.0, self._params.position_tolerance_m / distance))

    def _at_goal(self, now, dx, dy) -> bool:
        """Whether MOVE_TO_GOAL is over: the COM within eps_r of the goal, or within
        ``steering_hold_radius_m`` of it (the shaft held) and past it along the shaft.
        Going back would flip the shaft, and a flip far from O drags the object round O
        through the patch (the COM moves by about r times the drag)."""
        p = self._params
        distance = math.hypot(dx, dy)
        if distance <= p.position_tolerance_m:
            return True
        if distance >= p.steering_hold_radius_m or not math.isfinite(now.shaft):
            return False
        # (goal - p_hat) . u_shaft < 0: the goal is behind.
        return -(dx * math.cos(now.shaft) + dy * math.sin(now.shaft)) < 0.0

    def _align(self, s, now):
        """One period of ALIGN (motor off, the shaft following every sample): strokes of
        the shaft about its aim at the goal until the settled psi_hat is within eps_psi of
        psi_g, or ``max_alignment_strokes`` have been made; then MOVE_TO_GOAL."""
        p = self._params
        s[_FREQUENCY], s[_DEADBAND] = 0.0, 0.0
        stage, elapsed = _Stroke(int(s[_ALIGN_STAGE])), now.t - s[_STAGE_START]
        settled = abs(now.psi_rate) <= p.settle_rate_rad_s
        if stage == _Stroke.MEASURE:
            history = s[_PSI_HISTORY:_PSI_HISTORY + self._history_length]
            error = wrap_to_pi(now.psi_goal - float(np.mean(history)))
            if abs(error) <= p.orientation_tolerance_rad or s[_STROKES] >= p.max_alignment_strokes:
                self._enter(s, Phase.MOVE_TO_GOAL, now)
                return
            s[_STROKE] = max(-p.alignment_stroke_rad, min(p.alignment_stroke_rad, error))
            s[_STROKES] += 1.0
            stage, elapsed = _Stroke.FORWARD, 0.0
            s[_STAGE_START] = now.t
        if stage == _Stroke.FORWARD:
            turned = min(abs(s[_STROKE]), p.alignment_rate_rad_s * elapsed)
            s[_OFFSET] = math.copysign(turned, s[_STROKE])
            if turned >= abs(s[_STROKE]):
                stage, s[_STAGE_START] = _Stroke.HOLD, now.t
        elif stage == _Stroke.HOLD and elapsed >= p.phase_pause_s and settled:
            stage, s[_STAGE_START], s[_OFFSET] = _Stroke.BACK, now.t, 0.0
        elif stage == _Stroke.BACK and elapsed >= p.phase_pause_s and settled:
            stage = _Stroke.MEASURE
        s[_ALIGN_STAGE] = stage


def _from_goal(now) -> tuple[float, float]:
    """The COM position (``position_estimate``) less the goal's, (x, y) [m] in O."""
    return (now.x - now.r_goal * math.cos(now.phi_goal),
            now.y - now.r_goal * math.sin(now.phi_goal))


class _Readings(typing.NamedTuple):
    """What the supervisor reads at one update: time [s], whether the estimate is fresh,
    the estimate (r [m], phi, psi [rad], psi unwrapped), the goal (r_g [m], phi_g, psi_g
    [rad]), psidot_hat [rad/s] (nan until the history is full), eq. 14's theta [rad], the
    measured shaft angle [rad] (nan if not connected) and the COM position MOVE_TO_GOAL
    decides by (x, y [m] in O: ``position_estimate``, or the current estimate's)."""

    t: float
    valid: bool
    r: float
    phi: float
    psi: float
    r_goal: float
    phi_goal: float
    psi_goal: float
    psi_rate: float
    position_theta: float
    shaft: float
    x: float
    y: float
