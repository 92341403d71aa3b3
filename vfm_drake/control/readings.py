"""One supervisor update's readings, and the decisions that need nothing else: the COM's
distance from the phase's target, the translation's aim by eq. 14 and the end at the
goal. Plain functions of floats that numba compiles too (the compiled supervisor,
supervisor_kernel.py, calls the same). Frame O; angles [rad], distances [m];
``params`` is a ControllerParams (or its SupervisorKernelParams)."""

from __future__ import annotations

import typing

from vfm_drake.control.aiming import past_target
from vfm_drake.control.phases import Phase
from vfm_drake.control.position_law import position_law_aim
from vfm_drake.physics.jit import hypot, jitable

# Phases as floats: a Phase compares equal to its value, and the state vector holds values.
_ALIGN, _MOVE_TO_GOAL, _DONE = float(Phase.ALIGN), float(Phase.MOVE_TO_GOAL), float(Phase.DONE)


class Readings(typing.NamedTuple):
    """One update's readings: time [s]; estimate valid; r_hat [m], phi_hat [rad]; psi_hat
    unwrapped [rad], psidot_hat [rad/s] (nan until known); the goal (x, y) [m] in O and
    psi_g [rad]; the COM's (x, y) [m] and (vx, vy) [m/s] in O; the translation's aim [rad]
    by eq. 14 to the phase's target; the measured shaft angle [rad] (nan if unconnected)."""

    t: float
    valid: bool
    r: float
    phi: float
    psi: float
    psi_rate: float
    goal_x: float
    goal_y: float
    psi_goal: float
    x: float
    y: float
    vx: float
    vy: float
    aim: float
    shaft: float


@jitable
def translation_aim(x: float, y: float, phase: float, goal_x: float, goal_y: float) -> float:
    """Eq. 14's shaft direction [rad] from the COM at (x, y) [m] to ``phase``'s target (a
    Phase or its value): the goal, at (goal_x, goal_y) [m], from ALIGN on, else O."""
    if phase == _ALIGN or phase == _MOVE_TO_GOAL or phase == _DONE:
        return position_law_aim(x, y, goal_x, goal_y)
    return position_law_aim(x, y, 0.0, 0.0)


@jitable
def goal_distance(now: Readings) -> float:
    """The COM's distance [m] from the goal."""
    return hypot(now.x - now.goal_x, now.y - now.goal_y)


@jitable
def target_distance(phase: float, now: Readings) -> float:
    """The COM's distance [m] from ``phase``'s target: from the goal (by the COM now) in
    MOVE_TO_GOAL, else from O (by r_hat)."""
    return goal_distance(now) if phase == _MOVE_TO_GOAL else now.r


@jitable
def at_goal(now: Readings, params) -> bool:
    """Whether MOVE_TO_GOAL is over: the COM within eps_r of the goal and no longer
    approaching it (the filter's velocity), or within the hold radius and past it along
    the held shaft (aiming.past_target). Stopping at the first estimate within eps_r
    would stop on the noise that first carries the estimate inside, the true COM
    outside it on average (1.08 mm over the disk's Table I); the line on, which misses
    the goal by at most eps_r, comes closest where the approach ends."""
    dx, dy = now.x - now.goal_x, now.y - now.goal_y
    if hypot(dx, dy) <= params.position_tolerance_m and now.vx * dx + now.vy * dy >= 0.0:
        return True
    return past_target(dx, dy, now.shaft, params)
