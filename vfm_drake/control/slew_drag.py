"""The drag of a motor-off slew, learnt online, and where a re-aim at the goal would diverge
(docs/cyclic.md, "Table II").

With the motor off the contact patch sticks: slewing the shaft by s turns a gripped object
about the contact (at O) by k s, the patch's torsional friction against the object's
inertia deciding the fraction k (the disk about 0.05, the rectangle and the card 0.3-0.6).
The COM, r from O, then moves by the chord 2 r sin(k s / 2), across the direction to the
goal. Where that is at least the COM's distance d from the goal, the re-aim cannot bring
the COM nearer, and the aims diverge (docs/design.md, "Controller additions"). From O the
same slew moves the COM by nothing (r = 0), and the way to O converges (d = r, so the chord
over d is below 1 for k < 1).

k is measured from each pause's aim: psi_hat and the encoder's shaft angle when the shaft
is released, and again when the object is at rest after it; the least-squares fraction
sum(s dpsi) / sum(s^2) weighs the large slews most, whose drag stands above psi_hat's
noise. Angles [rad] (psi_hat and the shaft both unwrapped), distances [m].
"""

from __future__ import annotations

import dataclasses as dc
import math

from vfm_drake.physics.jit import jitable

# k is used once known to this [1]: psi_hat's error, about eps_psi, over the root sum of
# the slews measured (drag_fraction's min_slew_rad is then eps_psi / RESOLUTION).
RESOLUTION = 0.1


@dc.dataclass
class DragState:
    """What the aims so far have shown of the drag."""

    slew_squares_rad2: float = 0.0   # sum of s^2 over the measured aims
    slew_turns_rad2: float = 0.0     # sum of s dpsi
    pending: bool = False            # an aim released, its rest not yet measured
    psi_at_aim_rad: float = 0.0
    shaft_at_aim_rad: float = 0.0


def aim_released(state: DragState, psi_rad: float, shaft_rad: float) -> None:
    """Records the pose and shaft as the shaft is released for an aim (the object at
    rest); nothing is recorded while either is not known (nan)."""
    state.pending = math.isfinite(psi_rad) and math.isfinite(shaft_rad)
    state.psi_at_aim_rad, state.shaft_at_aim_rad = psi_rad, shaft_rad


def aim_settled(state: DragState, psi_rad: float, shaft_rad: float) -> None:
    """Adds the aim released last to the fit, the object being at rest again after it."""
    if not (state.pending and math.isfinite(psi_rad) and math.isfinite(shaft_rad)):
        return
    add_turn(state, shaft_rad - state.shaft_at_aim_rad, psi_rad - state.psi_at_aim_rad)


def add_turn(state: DragState, slew_rad: float, turn_rad: float) -> None:
    """Adds one measured slew [rad] and the object's turn [rad] with it to the fit."""
    state.slew_squares_rad2 += slew_rad * slew_rad
    state.slew_turns_rad2 += slew_rad * turn_rad
    state.pending = False


def drag_fraction(state: DragState, min_slew_rad: float) -> float:
    """k in [0, 1], the fraction of a motor-off slew the object turns with; nan until the
    aims measured have slewed at least ``min_slew_rad`` [rad] (root of the sum of s^2)."""
    if state.slew_squares_rad2 < min_slew_rad ** 2:
        return math.nan
    return min(max(state.slew_turns_rad2 / state.slew_squares_rad2, 0.0), 1.0)


@jitable
def re_aim_diverges(fraction: float, slew_rad: float, com_radius_m: float,
                    distance_m: float) -> bool:
    """Whether a motor-off slew of ``slew_rad`` would drag the COM, ``com_radius_m`` from
    the contact, at least as far as it is from its target (``distance_m``): the chord
    2 r sin(k |s| / 2), the turn capped at half a turn. False while k or s is nan."""
    if not math.isfinite(fraction) or not math.isfinite(slew_rad):
        return False
    turn = min(fraction * abs(slew_rad), math.pi)
    return 2.0 * com_radius_m * math.sin(0.5 * turn) >= distance_m
