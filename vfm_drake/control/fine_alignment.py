"""Fine alignment (ours, the phase ALIGN): the orientation finished at O by strokes of the
shaft with the motor off (docs/design.md, "Controller additions").

The stick-slip principle of the VFM applied to the patch's torsion: the shaft turns by the
orientation error (at most alignment_stroke_rad) at alignment_rate_rad_s, slowly enough
that the object sticks to the patch and turns with it; it is held until the object is
still, then slews straight back, the patch slipping, so that the object keeps most of the
stroke. Between strokes the settled orientation is measured. The strokes are made about the
shaft's aim from the COM to the goal, so that MOVE_TO_GOAL starts with the shaft aimed.
Angles [rad], times [s], rates [rad/s]; ``params`` is a ControllerParams.
"""

from __future__ import annotations

import dataclasses as dc
import enum
import math

from vfm_drake.physics.angles import wrap_to_pi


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


def start(state: AlignmentState) -> None:
    """Begins ALIGN: no stroke yet, the shaft on its aim."""
    state.stage, state.offset_rad, state.strokes, state.aims = Stroke.MEASURE, 0.0, 0, 0


def forward_offset(stroke: float, elapsed_s: float, params) -> float:
    """The shaft's turn [rad] from its aim ``elapsed_s`` into a FORWARD stage of ``stroke``
    [rad]: at alignment_rate_rad_s, up to the stroke. The steering samples it between the
    supervisor's periods too, so the shaft turns smoothly (the object sticks to the patch
    only while the shaft turns slowly and evenly)."""
    turned = min(abs(stroke), params.alignment_rate_rad_s * max(elapsed_s, 0.0))
    return math.copysign(turned, stroke)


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
    settled = abs(psi_rate) <= params.settle_rate_rad_s  # False while nan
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
        state.stroke_rad = max(-limit, min(limit, error))
        state.strokes += 1
        stage, elapsed, state.stage_start_s = Stroke.FORWARD, 0.0, t
    if stage == Stroke.FORWARD:
        state.offset_rad = forward_offset(state.stroke_rad, elapsed, params)
        if state.offset_rad == state.stroke_rad:
            stage, state.stage_start_s = Stroke.HOLD, t
    elif stage == Stroke.HOLD and elapsed >= params.phase_pause_s and settled:
        stage, state.stage_start_s, state.offset_rad = Stroke.BACK, t, 0.0
    elif stage == Stroke.BACK and elapsed >= params.phase_pause_s and settled:
        stage = Stroke.MEASURE
    state.stage = stage
    return False
