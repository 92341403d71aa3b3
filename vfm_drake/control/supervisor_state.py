"""SupervisorState: the Algorithm1Supervisor's discrete state, one dataclass laid out in
a vector by StateLayout (named_state.py), each addition's own state a field of it."""

from __future__ import annotations

import dataclasses as dc
import math

from vfm_drake.control.fine_alignment import AlignmentState
from vfm_drake.control.pause import PauseState
from vfm_drake.control.phases import Failure, Phase
from vfm_drake.control.rotation_stop import RotationState
from vfm_drake.control.slew_drag import DragState


@dc.dataclass
class MotorCommand:
    """The station's motor_command; off is frequency 0 (duty and period kept)."""

    frequency_hz: float = 0.0
    duty_cycle: float = 0.0
    pulse_period_s: float = 0.0


@dc.dataclass
class GoalState:
    """The goal as read at initialisation (SupervisorInputs): the COM's (x, y) [m] in O
    and psi_g [rad]."""

    x_m: float = 0.0
    y_m: float = 0.0
    psi_rad: float = 0.0


@dc.dataclass
class SupervisorState:
    """The supervisor's discrete state (laid out by StateLayout)."""

    rotation: RotationState
    phase: Phase = Phase.MOVE_TO_COM
    phase_start_s: float = 0.0   # when the phase, or its pause's current rest, began
    failure: Failure = Failure.NONE
    last_valid_s: float = 0.0    # when the estimate was last fresh
    rate_known_s: float = 0.0    # when psidot_hat was last known
    motor: MotorCommand = dc.field(default_factory=MotorCommand)
    steering_deadband_rad: float = math.inf  # held until the first valid estimate
    kick_sign: float = 1.0
    bearing_rad: float = 0.0     # c_bar: the COM's bearing in the body (circle.py)
    pause: PauseState = dc.field(default_factory=PauseState)
    alignment: AlignmentState = dc.field(default_factory=AlignmentState)
    drag: DragState = dc.field(default_factory=DragState)
    goal: GoalState = dc.field(default_factory=GoalState)
