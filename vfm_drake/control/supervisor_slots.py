"""The supervisor's state vector for the compiled kernels (supervisor_kernel.py): the slots
of SupervisorState's fields (StateLayout's, supervisor_state.py) and the state changes of
our additions (pause.py, rotation_stop.py, fine_alignment.py, slew_drag.py) written on
that vector, each the same operations, in the same order, as the function of the same
name there on its record (flags as 0.0 / 1.0, counts and enums as whole floats, as
StateLayout packs them). Angles [rad], times [s], rates [rad/s]; ``p`` a
SupervisorKernelParams.
"""

from __future__ import annotations

import math

from vfm_drake.control import named_state, phases, supervisor_state
from vfm_drake.control.fine_alignment import Stroke, forward_offset
from vfm_drake.control.named_state import StateLayout
from vfm_drake.control.rotation_stop import rotated
from vfm_drake.control.slew_drag import RESOLUTION, DragState
from vfm_drake.control.supervisor_state import SupervisorState
from vfm_drake.physics.angles import wrap_to_pi
from vfm_drake.physics.jit import constants_from, jitable

constants_from(named_state, phases, supervisor_state)  # the slots and the phases' values
LAYOUT = StateLayout(SupervisorState)
SIZE = LAYOUT.size
(COAST_DECELERATION, EXIT_PSI, EXIT_RATE, COASTING, ROTATIONS, PHASE, PHASE_START, FAILURE,
 LAST_VALID, RATE_KNOWN, FREQUENCY, DUTY, PULSE_PERIOD, DEADBAND, KICK_SIGN, BEARING,
 PAUSED, AIMED, AIM_DEADBAND, AIMS, HOLD, RELEASED, STAGE, STAGE_START, STROKE, OFFSET,
 STROKES, ALIGN_AIMS, ALIGN_AIM, STILL_SINCE, GOAL_X, GOAL_Y, GOAL_PSI) = (
    LAYOUT.index(name) for name in (
        "rotation.coast_deceleration_rad_s2", "rotation.exit_psi_rad",
        "rotation.exit_rate_rad_s", "rotation.coasting", "rotation.rotations", "phase",
        "phase_start_s", "failure", "last_valid_s", "rate_known_s", "motor.frequency_hz",
        "motor.duty_cycle", "motor.pulse_period_s", "steering_deadband_rad", "kick_sign",
        "bearing_rad", "pause.paused", "pause.aimed", "pause.aim_deadband_rad",
        "pause.aims", "pause.hold_rad", "pause.released", "alignment.stage",
        "alignment.stage_start_s", "alignment.stroke_rad", "alignment.offset_rad",
        "alignment.strokes", "alignment.aims", "alignment.aim_rad",
        "alignment.still_since_s", "goal.x_m", "goal.y_m", "goal.psi_rad"))
# A DragState's slots from its first: the pauses' (DRAG) and the strokes' (TURNS).
DRAG, TURNS = LAYOUT.index("drag.slew_squares_rad2"), LAYOUT.index(
    "alignment.turns.slew_squares_rad2")
_DRAG_LAYOUT = StateLayout(DragState)
_SQUARES, _TURNS, _PENDING, _PSI_AT_AIM, _SHAFT_AT_AIM = (_DRAG_LAYOUT.index(name) for name in (
    "slew_squares_rad2", "slew_turns_rad2", "pending", "psi_at_aim_rad", "shaft_at_aim_rad"))
_MEASURE, _FORWARD, _HOLD, _BACK = (float(stage) for stage in Stroke)


@jitable
def aim_released(s, base: int, psi_rad: float, shaft_rad: float) -> None:
    """slew_drag.aim_released on the DragState from slot ``base``."""
    s[base + _PENDING] = 1.0 if math.isfinite(psi_rad) and math.isfinite(shaft_rad) else 0.0
    s[base + _PSI_AT_AIM], s[base + _SHAFT_AT_AIM] = psi_rad, shaft_rad


@jitable
def aim_settled(s, base: int, psi_rad: float, shaft_rad: float) -> None:
    """slew_drag.aim_settled (and add_turn) on the DragState from slot ``base``."""
    if not (s[base + _PENDING] > 0.5 and math.isfinite(psi_rad) and math.isfinite(shaft_rad)):
        return
    slew, turn = shaft_rad - s[base + _SHAFT_AT_AIM], psi_rad - s[base + _PSI_AT_AIM]
    s[base + _SQUARES] += slew * slew
    s[base + _TURNS] += slew * turn
    s[base + _PENDING] = 0.0


@jitable
def drag_fraction(s, base: int, min_slew_rad: float) -> float:
    """slew_drag.drag_fraction of the DragState from slot ``base``."""
    if s[base + _SQUARES] < min_slew_rad ** 2:
        return math.nan
    return min(max(s[base + _TURNS] / s[base + _SQUARES], 0.0), 1.0)


@jitable
def pause_start(s, aimed: bool, aim_deadband_rad: float, shaft_rad: float) -> None:
    """pause.start."""
    s[PAUSED], s[AIMED], s[AIMS] = 1.0, 1.0 if aimed else 0.0, 1.0
    s[AIM_DEADBAND], s[HOLD], s[RELEASED] = aim_deadband_rad, shaft_rad, 0.0


@jitable
def holds_where_it_was(s) -> bool:
    """pause.holds_where_it_was."""
    return s[PAUSED] > 0.5 and not s[RELEASED] > 0.5 and math.isfinite(s[HOLD])


@jitable
def hold_deadband(s) -> float:
    """pause.hold_deadband."""
    return 0.0 if holds_where_it_was(s) else math.inf


@jitable
def record_stop(s, psi: float, psi_rate: float) -> None:
    """rotation_stop.record_stop."""
    s[EXIT_PSI], s[EXIT_RATE], s[COASTING] = psi, psi_rate, 1.0
    s[ROTATIONS] += 1.0


@jitable
def give_up(s, p) -> None:
    """rotation_stop.give_up."""
    s[ROTATIONS], s[COASTING] = float(p.max_rotations), 0.0


@jitable
def rotate_again(s, psi: float, psi_goal: float, p) -> bool:
    """rotation_stop.rotate_again."""
    s[COASTING] = 0.0
    rate = s[EXIT_RATE]
    if math.isfinite(rate) and abs(rate) > p.settle_rate_rad_s:
        coast = max(math.copysign(1.0, rate) * (psi - s[EXIT_PSI]), p.orientation_tolerance_rad)
        s[COAST_DECELERATION] = rate * rate / (2.0 * coast)
    return not rotated(psi, psi_goal, p) and s[ROTATIONS] < p.max_rotations


@jitable
def alignment_start(s) -> None:
    """fine_alignment.start."""
    s[STAGE], s[OFFSET], s[STROKES], s[ALIGN_AIMS] = _MEASURE, 0.0, 0.0, 0.0


@jitable
def stroke_fraction(s, p) -> float:
    """fine_alignment.stroke_fraction."""
    fraction = drag_fraction(s, TURNS, p.orientation_tolerance_rad / RESOLUTION)
    return fraction if fraction > 0.0 else 1.0


@jitable
def alignment_step(s, t: float, psi_settled: float, psi_rate: float, psi_goal: float, p,
                   aim_rad: float, aim_tolerance_rad: float) -> bool:
    """fine_alignment.step."""
    stage, elapsed = s[STAGE], t - s[STAGE_START]
    if stage == _MEASURE:
        aim_settled(s, TURNS, psi_settled, s[STROKE])
    if not abs(psi_rate) <= p.settle_rate_rad_s:
        s[STILL_SINCE] = t
    settled = t - max(s[STILL_SINCE], s[STAGE_START]) >= p.phase_pause_s - 1e-9
    if (stage == _MEASURE and s[ALIGN_AIMS] < p.max_aims_per_pause
            and abs(wrap_to_pi(aim_rad - s[ALIGN_AIM])) > aim_tolerance_rad):
        s[ALIGN_AIMS] += 1.0
        s[ALIGN_AIM], s[OFFSET] = aim_rad, 0.0
        s[STAGE], s[STAGE_START] = _BACK, t
        return False
    if stage == _MEASURE:
        error = wrap_to_pi(psi_goal - psi_settled)
        if abs(error) <= p.orientation_tolerance_rad or s[STROKES] >= p.max_alignment_strokes:
            return True
        limit = p.alignment_stroke_rad
        s[STROKE] = max(-limit, min(limit, error / stroke_fraction(s, p)))
        s[STROKES] += 1.0
        aim_released(s, TURNS, psi_settled, 0.0)
        stage, elapsed, s[STAGE_START] = _FORWARD, 0.0, t
    if stage == _FORWARD:
        s[OFFSET] = forward_offset(s[STROKE], elapsed, p)
        if s[OFFSET] == s[STROKE]:
            stage, s[STAGE_START] = _HOLD, t
    elif stage == _HOLD and settled:
        stage, s[STAGE_START], s[OFFSET] = _BACK, t, 0.0
    elif stage == _BACK and settled:
        stage = _MEASURE
    s[STAGE] = stage
    return False
