"""Fine alignment (ours, the phase ALIGN): the orientation finished at O by strokes of the
shaft with the motor off (docs/design.md, "Controller additions").

The stick-slip principle of the VFM applied to the patch's torsion: the shaft turns by the
orientation error over the fraction of a stroke the object keeps (learnt from the strokes
made, stroke_fraction; at most alignment_stroke_rad) at alignment_rate_rad_s, slowly enough
that the object sticks to the patch and turns with it; it is held until the object is
still, then slews straight back, the patch slipping, so that the object keeps most of the
stroke. Between strokes the settled orientation is measured, once psidot_hat has stayed
within the settle rate for phase_pause_s (a slew back's drag leaves the filter lagging).
The strokes are made about the shaft's aim from the COM to the goal, so that MOVE_TO_GOAL
starts with the shaft aimed.
Angles [rad], times [s], rates [rad/s]; ``params`` is a ControllerParams.
"""

from __future__ import annotations

import dataclasses as dc
import enum
import math

from vfm_drake.control import slew_drag
from vfm_drake.control.slew_drag import DragState
from vfm_drake.physics.angles import wrap_to_pi
from vfm_drake.physics.jit import jitable


class Stroke(enum.IntEnum):
    """A stroke's stages: measure the settled psi, turn the shaft slowly, hold until the
    object is still, slew back quickly."""

    MEASURE = 0
    FORWARD = 1
    HOLD = 2
    BACK = 3


@dc.dataclass
class AlignmentState:
    """Where ALIGN is in its strokes."""

    stage: Stroke = Stroke.MEASURE
    stage_start_s: float = 0.0
    stroke_rad: float = 0.0   # the current stroke, signed
    offset_rad: float = 0.0   # the shaft's turn from its aim now: it points at aim + offset
    strokes: int = 0          # strokes made
    aims: int = 0             # re-aims made (step)
    aim_rad: float = 0.0      # the shaft's direction from the COM to the goal, absolute:
    #                           set by the pause's aim, from the still object's estimate
    still_since_s: float = 0.0  # since when psidot_hat has been within the settle rate
    turns: DragState = dc.field(default_factory=DragState)  # the strokes' net turns so far


def start(state: AlignmentState) -> None:
    """Begins ALIGN: no stroke yet, the shaft on its aim."""
    state.stage, state.offset_rad, state.strokes, state.aims = Stroke.MEASURE, 0.0, 0, 0


@jitable
def forward_offset(stroke: float, elapsed_s: float, params) -> float:
    """The shaft's turn [rad] from its aim ``elapsed_s`` into a FORWARD stage of ``stroke``
    [rad]: at alignment_rate_rad_s, up to the stroke. The steering samples it between the
    supervisor's periods too, so the shaft turns smoothly (the object sticks to the patch
    only while the shaft turns slowly and evenly)."""
    turned = min(abs(stroke), params.alignment_rate_rad_s * max(elapsed_s, 0.0))
    return math.copysign(turned, stroke)


def stroke_fraction(state: AlignmentState, params) -> float:
    """The fraction of a stroke the object keeps (its net turn over the stroke), learnt
    from the strokes made so far as slew_drag learns a slew's drag (least squares, used
    once the strokes' root sum of squares is eps_psi / slew_drag.RESOLUTION); 1 until then,
    so that an unknown object's first strokes fall short of psi_g rather than past it."""
    fraction = slew_drag.drag_fraction(
        state.turns, params.orientation_tolerance_rad / slew_drag.RESOLUTION)
    return fraction if fraction > 0.0 else 1.0  # nan, or no turn measured: by the error


def step(state: AlignmentState, t: float, psi_settled: float, psi_rate: float,
         psi_goal: float, params, *, aim_rad: float, aim_tolerance_rad: float) -> bool:
    """One period of ALIGN at time ``t``, given the settled orientation estimate and
    psidot_hat; returns True once done: the settled psi within eps_psi of psi_g, or
    max_alignment_strokes made.

    ``aim_rad`` is the direction from the COM to the goal now, ``aim_tolerance_rad`` how
    far the shaft may be off it and still take the COM within eps_r of the goal
    (aiming.miss_deadband). Each measure first checks the strokes' aim against it (up to
    max_aims_per_pause times): with the motor off a slew drags the object through the
    patch (the light card turns with it almost fully), so an aim MOVE_TO_GOAL's pause
    corrected after ALIGN would undo ALIGN's work (the card: 3-10 degrees). Off by more
    than the tolerance (an aim taken from an estimate still settling, a COM moved by the
    strokes), the shaft slews to the new aim, and the object is measured again once
    still, the slew's drag then corrected by strokes."""
    stage, elapsed = state.stage, t - state.stage_start_s
    if stage == Stroke.MEASURE:  # the last stroke's net turn, the object still again
        slew_drag.aim_settled(state.turns, psi_settled, state.stroke_rad)
    if not abs(psi_rate) <= params.settle_rate_rad_s:  # moving, or nan: not known
        state.still_since_s = t
    settled = t - max(state.still_since_s, state.stage_start_s) >= params.phase_pause_s - 1e-9
    if (stage == Stroke.MEASURE and state.aims < params.max_aims_per_pause
            and abs(wrap_to_pi(aim_rad - state.aim_rad)) > aim_tolerance_rad):
        state.aims += 1
        state.aim_rad, state.offset_rad = aim_rad, 0.0
        state.stage, state.stage_start_s = Stroke.BACK, t
        return False
    if stage == Stroke.MEASURE:
        error = wrap_to_pi(psi_goal - psi_settled)
        if (abs(error) <= params.orientation_tolerance_rad
                or state.strokes >= params.max_alignment_strokes):
            return True
        limit = params.alignment_stroke_rad
        state.stroke_rad = max(-limit, min(limit, error / stroke_fraction(state, params)))
        state.strokes += 1
        slew_drag.aim_released(state.turns, psi_settled, 0.0)
        stage, elapsed, state.stage_start_s = Stroke.FORWARD, 0.0, t
    if stage == Stroke.FORWARD:
        state.offset_rad = forward_offset(state.stroke_rad, elapsed, params)
        if state.offset_rad == state.stroke_rad:
            stage, state.stage_start_s = Stroke.HOLD, t
    elif stage == Stroke.HOLD and settled:
        stage, state.stage_start_s, state.offset_rad = Stroke.BACK, t, 0.0
    elif stage == Stroke.BACK and settled:
        stage = Stroke.MEASURE
    state.stage = stage
    return False
