"""Aiming the shaft in a translation: the miss-distance deadband, the re-aim after a pause's
aim, the runaway-slew restart and the end past the goal (docs/design.md, "Controller
additions").

All angles are absolute shaft directions in O [rad]; distances [m] are from the COM
estimate to the translation's target (O, or the goal). ``params`` is a ControllerParams
(its position_tolerance_m eps_r, steering_hold_radius_m and max_running_slew_rad).
"""

from __future__ import annotations

import math

from vfm_drake.physics.angles import wrap_to_pi
from vfm_drake.physics.jit import hypot, jitable


@jitable
def miss_deadband(distance_m: float, tolerance_m: float) -> float:
    """The angle [rad] by which the shaft may be off the target's direction while its line
    from the COM, ``distance_m`` from the target, still passes within ``tolerance_m`` of
    it: asin(tolerance / distance); pi / 2 within the tolerance."""
    if distance_m <= tolerance_m:
        return 0.5 * math.pi
    return math.asin(tolerance_m / distance_m)


@jitable
def drag_hold_distance_m(fraction: float, params) -> float:
    """Within this distance [m] of the goal a correction of the shaft costs more of the
    orientation, in units of eps_psi, than it gains of the position, in units of eps_r:
    turning the shaft by s moves the line's miss at the goal by d s and drags the object
    by k s (``fraction`` k, slew_drag.py), so below d = k eps_r / eps_psi the shaft is
    better held. 0 while k is not known (nan)."""
    if not math.isfinite(fraction):
        return 0.0
    return fraction * params.position_tolerance_m / params.orientation_tolerance_rad


@jitable
def slew(aim_rad: float, shaft_rad: float) -> float:
    """How far [rad] the shaft at ``shaft_rad`` must turn to point along ``aim_rad``, in
    [-pi, pi); nan if the shaft angle is not known (nan)."""
    return wrap_to_pi(aim_rad - shaft_rad)


@jitable
def misses_target(aim_rad: float, shaft_rad: float, distance_m: float, params) -> bool:
    """Whether a still object's shaft, aimed once in the pause, must be aimed again: its
    line from the COM misses the target (along ``aim_rad``) by more than eps_r, because the
    aim's slew dragged the object round O through the patch. Never within the hold
    radius (the direction is noise there) or with the shaft angle unknown."""
    if not math.isfinite(shaft_rad) or distance_m < params.steering_hold_radius_m:
        return False
    deadband = miss_deadband(distance_m, params.position_tolerance_m)
    return abs(slew(aim_rad, shaft_rad)) > deadband


@jitable
def runaway_slew(aim_rad: float, shaft_rad: float, params) -> bool:
    """Whether a running translation must start again through a pause: the target's
    direction has swung further than max_running_slew_rad from the measured shaft (the
    object passed its target, or turns about O), and slewing that far with the motor on
    can start a runaway. False with the shaft angle unknown."""
    return abs(slew(aim_rad, shaft_rad)) > params.max_running_slew_rad


@jitable
def runaway_spin(psi_rate: float, params) -> bool:
    """Whether a running translation must start again through a pause because the object
    spins: |psidot_hat| [rad/s] above max_running_spin_rad_s. Spinning about the contact,
    the COM orbits O; the translation's aim follows the orbit, the shaft turns with it and
    drags the object on through the patch, faster each turn (the rectangle's runaway
    climbed 82, 165, 240 deg/s at 0.08 s steps and flew off at 740). False while psidot
    is unknown (nan)."""
    return abs(psi_rate) > params.max_running_spin_rad_s


@jitable
def past_target(offset_x_m: float, offset_y_m: float, shaft_rad: float, params) -> bool:
    """Whether the COM, at (offset_x_m, offset_y_m) [m] from its target in O and within the
    hold radius of it (where the shaft is held), has passed the target along the shaft:
    (target - COM) . u_shaft < 0. Going back would flip the shaft, and a flip far from O
    drags the object round O through the patch. False with the shaft angle unknown."""
    if (hypot(offset_x_m, offset_y_m) >= params.steering_hold_radius_m
            or not math.isfinite(shaft_rad)):
        return False
    return -(offset_x_m * math.cos(shaft_rad) + offset_y_m * math.sin(shaft_rad)) < 0.0
