"""When Algorithm 1's rotation ends: the coast prediction and its learning, the circle
that collapses into O or loses its spin, and the way out to r_c that stalls
(docs/design.md, "Controller additions").

With the motor off a spinning object coasts on, braked only by the patch's torsional
friction at some deceleration beta [rad/s^2]. So the rotation phases stop early, where the
coast psidot^2 / (2 beta) will carry psi to psi_g, and beta is learnt from each coast.
Once the object has settled, Algorithm 1's do-while on |psi - psi_g| > eps_psi decides
whether to rotate again. Angles [rad] are the unwrapped orientation estimate psi_hat and
the goal's psi_g; rates [rad/s]. ``params`` is a ControllerParams.
"""

from __future__ import annotations

import dataclasses as dc
import math

from vfm_drake.physics.angles import wrap_to_pi
from vfm_drake.physics.jit import jitable


@dc.dataclass
class RotationState:
    """What the rotations have learnt and counted."""

    coast_deceleration_rad_s2: float  # beta, learnt from each coast
    exit_psi_rad: float = 0.0         # psi_hat (unwrapped) when the last rotation stopped
    exit_rate_rad_s: float = 0.0      # psidot_hat then (nan if not yet known)
    coasting: bool = False            # a rotation stopped; its coast not yet measured
    rotations: int = 0                # rotations made


@jitable
def rotation_tolerance(params) -> float:
    """How close to psi_g [rad] the rotation must bring psi: eps_psi, or with fine
    alignment the alignment's range (the strokes at O finish the rest)."""
    if params.fine_alignment:
        return max(params.orientation_tolerance_rad, params.alignment_range_rad)
    return params.orientation_tolerance_rad


@jitable
def rotated(psi: float, psi_goal: float, params) -> bool:
    """Whether psi is within the rotation's tolerance of psi_g."""
    return abs(wrap_to_pi(psi - psi_goal)) <= rotation_tolerance(params)


@jitable
def coast_rad(psi_rate: float, deceleration_rad_s2: float) -> float:
    """The signed turn [rad] of an object spinning at ``psi_rate`` that coasts to rest at a
    constant ``deceleration_rad_s2``: psidot |psidot| / (2 beta); 0 if the rate is not
    known (nan)."""
    rate = psi_rate if math.isfinite(psi_rate) else 0.0
    return math.copysign(rate * rate / (2.0 * deceleration_rad_s2), rate)


@jitable
def should_stop(psi: float, psi_rate: float, psi_goal: float, deceleration_rad_s2: float,
                params) -> bool:
    """Whether to stop rotating now: psi within eps_psi of psi_g (Algorithm 1), or the
    coast at the learnt beta would end within the rotation's tolerance of psi_g, or psi
    approaches psi_g and the coast would carry it past; ``deceleration_rad_s2``: the
    learnt beta (RotationState.coast_deceleration_rad_s2)."""
    remaining = wrap_to_pi(psi_goal - psi)
    if abs(remaining) <= params.orientation_tolerance_rad:
        return True
    coast = coast_rad(psi_rate, deceleration_rad_s2)
    if abs(wrap_to_pi(remaining - coast)) <= rotation_tolerance(params):
        return True
    rate = psi_rate if math.isfinite(psi_rate) else 0.0
    return rate * remaining > 0.0 and abs(remaining) <= abs(coast)


@jitable
def collapsed(r: float, params) -> bool:
    """Whether the rotation's circle has collapsed into O: r_hat [m] within the hold
    radius, where phi_hat, and so the rotation's aim phi_hat + pi, is mostly noise."""
    return r < params.steering_hold_radius_m


@jitable
def on_circle(r: float, params) -> bool:
    """Whether a rotation may start again from where the object settled, r_hat [m] from
    O: within eps_r beyond r_c. The kick starts the spin from r_c, and r_c leaves the
    outline only the kick's outward excursion (physics/cyclic_radius.outline_limit_m);
    an object the rotation's drift carried further out (no circle holds: the card ran
    out to 15-24 mm and off) would be kicked past its outline, so it goes back to O first,
    where Algorithm 1's do-while decides."""
    return r <= params.cyclic_radius_m + params.position_tolerance_m


@jitable
def spin_stalled(elapsed_s: float, psi_rate: float, unknown_s: float, params) -> bool:
    """Whether ROTATE, ``elapsed_s`` [s] in, has lost its spin, or sight of it, after
    rotation_stall_s (the kick's slew to theta = pi is over by then): psidot_hat [rad/s]
    within settle_rate_rad_s, or unknown (nan) for ``unknown_s`` >= rotation_stall_s. The
    circle may hold at rest (the averaged model's spin decays in about a second at the
    disk's r_c), and psi_g is then never reached. The pose filter restarts once at the kick
    (the spin-up) and knows psidot again within 0.2 s; unknown for longer, it keeps
    restarting: the object accelerates faster than its model follows (the rectangle's spin
    ran away to 370 deg/s and flew off), and no coast can be predicted. Either way the
    rotation stops, to be repeated from a new kick."""
    lost = not math.isfinite(psi_rate) and unknown_s >= params.rotation_stall_s
    return elapsed_s >= params.rotation_stall_s and (
        lost or abs(psi_rate) <= params.settle_rate_rad_s)


@jitable
def circle_initiation_stalled(elapsed_s: float, params) -> bool:
    """Whether the way out to r_c has taken max_circle_initiation_s without arriving: the
    drive at omega_o is too weak so far out, so no rotation can start."""
    return elapsed_s >= params.max_circle_initiation_s


def record_stop(state: RotationState, psi: float, psi_rate: float) -> None:
    """Notes a rotation's stop at psi [rad] and psidot [rad/s]: its coast is measured once
    the object has settled (``rotate_again``)."""
    state.exit_psi_rad, state.exit_rate_rad_s, state.coasting = psi, psi_rate, True
    state.rotations += 1


def give_up(state: RotationState, params) -> None:
    """No further rotation: the way out to r_c stalled."""
    state.rotations, state.coasting = params.max_rotations, False


def rotate_again(state: RotationState, psi: float, psi_goal: float, params) -> bool:
    """Once the object has settled at psi [rad] after a rotation's stop: learns beta from the
    coast (beta = rate^2 / (2 coast), the coast at least eps_psi; kept if the stop's rate
    was below settle_rate_rad_s or unknown) and says whether to rotate again (settled
    outside the rotation's tolerance, and fewer than max_rotations made)."""
    state.coasting = False
    rate = state.exit_rate_rad_s
    if math.isfinite(rate) and abs(rate) > params.settle_rate_rad_s:
        coast = max(math.copysign(1.0, rate) * (psi - state.exit_psi_rad),
                    params.orientation_tolerance_rad)
        state.coast_deceleration_rad_s2 = rate * rate / (2.0 * coast)
    return not rotated(psi, psi_goal, params) and state.rotations < params.max_rotations
