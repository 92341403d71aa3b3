"""Algorithm1Supervisor: the paper's Algorithm 1 as a Drake state machine."""

from __future__ import annotations

import enum
import math
import typing

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from vfm_drake.scenario import ControllerParams


class Phase(enum.IntEnum):
    """The supervisor's phases, in the order of Algorithm 1 (line numbers of the paper)."""

    MOVE_TO_COM = 0       # lines 2-5: theta = pi by eq. 14, pulsed drive
    INITIATE_CIRCLE = 1   # line 7: theta = 0 at omega_o until r = r_c
    KICK = 2              # line 8: theta = +-theta_dt for Delta_t
    ROTATE = 3            # lines 9-11: theta = pi at omega_o until |psi - psi_g| < eps_psi
    RETURN_TO_COM = 4     # lines 13-16: theta = pi by eq. 14, pulsed drive
    MOVE_TO_GOAL = 5      # lines 18-24: eq. 14 towards (r_g, phi_g), pulsed drive
    DONE = 6              # line 25: stopped at the goal
    FAILED = 7            # timeout or marker lost: stopped


class Failure(enum.IntEnum):
    NONE = 0
    TIMEOUT = 1
    ESTIMATE_LOST = 2


# Layout of the discrete state vector.
_PHASE, _PHASE_START, _THETA, _FREQUENCY, _DUTY, _PERIOD = 0, 1, 2, 3, 4, 5
_KICK_SIGN, _LAST_VALID, _FAILURE, _TARGET_R, _TARGET_PHI, _PAUSED = 6, 7, 8, 9, 10, 11
_HOLD = 12
_SIZE = 13


def wrap_to_pi(angle: float) -> float:
    """angle [rad] wrapped to [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


class Algorithm1Supervisor(LeafSystem):
    """Algorithm 1: position first through O, orientation by the cyclic motion, then the
    position along r-hat, with eq. 14 (a PositionController) steering the translations.

    .. pydrake_system::

        name: Algorithm1Supervisor
        input_ports:
        - estimated_state
        - measurement_valid
        - goal
        - position_theta
        output_ports:
        - theta
        - motor_command
        - position_target
        - phase
        - failure
        - steering_hold

    - ``estimated_state`` (3): (r [m], phi [rad], psi [rad]) from the pose estimator.
    - ``measurement_valid`` (1): 1 while the estimate is fresh.
    - ``goal`` (3): (r_g [m], phi_g [rad], psi_g [rad]).
    - ``position_theta`` (1): eq. 14's theta [rad] for ``position_target``, from a
      PositionController.
    - ``theta`` (1): steering angle relative to r-hat [rad], for SteeringFrame.
    - ``motor_command`` (3): frequency_hz, duty_cycle, pulse_period_s (the station's).
    - ``position_target`` (2): (r [m], phi [rad]) the translation phases steer to: O, then
      the goal.
    - ``phase`` (1): the Phase index; ``failure`` (1): the Failure index.
    - ``steering_hold`` (1): for SteeringFrame's hold input. 1 while the motor is off
      (pauses, DONE, FAILED), and while the direction the phase steers by is mostly the
      estimate's noise: within ``steering_hold_radius_m`` of O for the phases steering
      relative to r-hat, of the goal for MOVE_TO_GOAL. A shaft that followed that noise
      would turn to and fro and, through the patch, spin the object.

    Discrete state updated every ``params.period_s`` (the camera rate). Every phase change
    passes through a pause of ``phase_pause_s`` with the motor off, Algorithm 1's
    "omega <- 0" between its steps, during which the shaft already turns to the new phase's
    theta. If psi is already within eps_psi of psi_g once at O, the rotation is skipped.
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
        initial = np.zeros(_SIZE)
        initial[_PHASE] = Phase.MOVE_TO_COM
        initial[_THETA] = math.pi  # eq. 14 towards O
        initial[_KICK_SIGN] = 1.0
        initial[_PAUSED] = 1.0  # start with the motor off for one period
        initial[_HOLD] = 1.0
        self._state_index = self.DeclareDiscreteState(BasicVector(initial))
        self.DeclarePeriodicDiscreteUpdateEvent(params.period_s, 0.0, self._update)
        ticket = {self.discrete_state_ticket(self._state_index)}
        self._theta_port = self.DeclareVectorOutputPort(
            "theta", 1, lambda c, o: self._copy(c, o, _THETA, 1), prerequisites_of_calc=ticket)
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
        self._hold_port = self.DeclareVectorOutputPort(
            "steering_hold", 1, lambda c, o: self._copy(c, o, _HOLD, 1),
            prerequisites_of_calc=ticket)

    def _copy(self, context, output, start, size):
        output.SetFromVector(
            context.get_discrete_state(self._state_index).value()[start:start + size])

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
        if self._valid_port.Eval(context)[0] > 0.5:
            s[_LAST_VALID] = t
        now = _Readings(t, r, phi, psi, *self._goal_port.Eval(context).tolist(),
                        float(self._position_theta_port.Eval(context)[0]))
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
            s[_FREQUENCY], s[_HOLD] = 0.0, 1.0
        elif s[_PAUSED] > 0.5 and t - s[_PHASE_START] < p.phase_pause_s - 1e-9:
            s[_FREQUENCY], s[_HOLD] = 0.0, 1.0  # the shaft turns to the new theta, motor off
        else:
            if s[_PAUSED] > 0.5:  # the pause is over: the phase starts now
                s[_PAUSED], s[_PHASE_START] = 0.0, t
            self._run_phase(phase, s, now)
        discrete_state.set_value(self._state_index, s)

    def _enter(self, s, phase, now):
        """Starts the pause before ``phase``: motor off, the phase's target and theta set."""
        p = self._params
        s[_PHASE], s[_PHASE_START], s[_PAUSED] = phase, now.t, 1.0
        s[_FREQUENCY], s[_HOLD] = 0.0, 1.0
        if phase in (Phase.MOVE_TO_COM, Phase.RETURN_TO_COM):
            s[_TARGET_R], s[_TARGET_PHI] = 0.0, 0.0
        elif phase == Phase.MOVE_TO_GOAL:
            s[_TARGET_R], s[_TARGET_PHI] = now.r_goal, now.phi_goal
        elif phase == Phase.INITIATE_CIRCLE:
            s[_THETA] = 0.0
        elif phase == Phase.KICK:
            towards = wrap_to_pi(now.psi_goal - now.psi)
            sign = 1.0
            if p.kick_short_way and towards != 0.0:
                sign = p.kick_spin_sign * math.copysign(1.0, towards)
            s[_KICK_SIGN] = sign
            s[_THETA] = sign * p.kick_angle_rad
        elif phase == Phase.ROTATE:
            s[_THETA] = math.pi

    def _run_phase(self, phase, s, now):
        """One period of ``phase``: its exit test, else its steering and drive."""
        p = self._params
        rotation = (p.rotation_frequency_hz, 1.0, p.pulse_period_s)
        at_o = now.r <= p.position_tolerance_m
        oriented = abs(wrap_to_pi(now.psi - now.psi_goal)) <= p.orientation_tolerance_rad
        dx = now.r * math.cos(now.phi) - now.r_goal * math.cos(now.phi_goal)
        dy = now.r * math.sin(now.phi) - now.r_goal * math.sin(now.phi_goal)
        exits = {
            Phase.MOVE_TO_COM: (at_o, Phase.MOVE_TO_GOAL if oriented else Phase.INITIATE_CIRCLE),
            Phase.INITIATE_CIRCLE: (now.r >= p.cyclic_radius_m, Phase.KICK),
            Phase.KICK: (now.t - s[_PHASE_START] >= p.kick_duration_s, Phase.ROTATE),
            Phase.ROTATE: (oriented, Phase.RETURN_TO_COM),
            Phase.RETURN_TO_COM: (at_o, Phase.MOVE_TO_GOAL),
            Phase.MOVE_TO_GOAL: (math.hypot(dx, dy) <= p.position_tolerance_m, Phase.DONE),
        }
        done, next_phase = exits[phase]
        if done:
            self._enter(s, next_phase, now)
            return
        near = math.hypot(dx, dy) if phase == Phase.MOVE_TO_GOAL else now.r
        s[_HOLD] = float(near < p.steering_hold_radius_m)
        if phase in (Phase.MOVE_TO_COM, Phase.RETURN_TO_COM, Phase.MOVE_TO_GOAL):
            theta, command = now.position_theta, self._translation_drive()
        elif phase == Phase.INITIATE_CIRCLE:
            theta, command = 0.0, rotation
        elif phase == Phase.KICK:
            theta, command = s[_KICK_SIGN] * p.kick_angle_rad, rotation
        else:  # ROTATE
            theta, command = math.pi, rotation
        s[_THETA] = theta
        s[_FREQUENCY], s[_DUTY], s[_PERIOD] = command


class _Readings(typing.NamedTuple):
    """What the supervisor reads at one update: time [s], the estimate (r [m], phi, psi
    [rad]), the goal (r_g [m], phi_g, psi_g [rad]) and eq. 14's theta [rad]."""

    t: float
    r: float
    phi: float
    psi: float
    r_goal: float
    phi_goal: float
    psi_goal: float
    position_theta: float
