"""The pause between phases (Algorithm 1's "omega <- 0", with our rests and aim;
docs/design.md, "Controller additions").

Every phase starts through a pause with the motor off: the object comes to rest with the
shaft held, the shaft is released for one period to turn to the new phase's direction
(aimed from the still object's estimate), and the object comes to rest again, since the
slew drags it through the patch. Until an aim the shaft stays where it was as the pause
began (the encoder's angle then), not at a command it had not reached: a running
translation's aim that swung just before its pause would otherwise go on slewing the shaft
with the motor off, the stuck patch dragging the object with it (the evidence:
docs/design.md, "Controller additions"). A translation's shaft is aimed again while its
line from the COM misses the target (aiming.misses_target), at most max_aims_per_pause
aims.
``params`` is a ControllerParams.
"""

from __future__ import annotations

import dataclasses as dc
import math

from vfm_drake.physics.jit import jitable


@dc.dataclass
class PauseState:
    """Where the pause before the current phase is."""

    paused: bool = True         # the motor off: the phase has not started
    aimed: bool = False         # the pause's aim made (the second rest under way)
    aim_deadband_rad: float = 0.0  # the shaft's deadband in the aim's period
    aims: int = 1               # aims made, or the first to come
    hold_rad: float = math.nan  # the shaft's angle as the pause began [rad]
    released: bool = False      # an aim has released the shaft in this pause


def start(state: PauseState, *, aimed: bool = False, aim_deadband_rad: float = 0.0,
          shaft_rad: float = math.nan) -> None:
    """Begins a pause; ``aimed`` when the shaft is to stay held at its command throughout
    (DONE, FAILED, the kick), ``aim_deadband_rad`` [rad] for an aim that must not move a
    shaft already aimed, ``shaft_rad`` [rad] the encoder's angle now (nan if unknown)."""
    state.paused, state.aimed, state.aim_deadband_rad, state.aims = (
        True, aimed, aim_deadband_rad, 1)
    state.hold_rad, state.released = shaft_rad, False


def holds_where_it_was(state: PauseState) -> bool:
    """Whether the shaft is steered to ``hold_rad`` (deadband 0): no aim has released it
    in this pause (DONE, FAILED and the kick's pause have none) and the angle is known;
    else it is held at the aim's command (deadband infinite), so that the aim's slew ends."""
    return state.paused and not state.released and math.isfinite(state.hold_rad)


def hold_deadband(state: PauseState) -> float:
    """The shaft's deadband [rad] in the pause's rests: 0 towards hold_rad before any aim,
    infinite (the command held) after one."""
    return 0.0 if holds_where_it_was(state) else math.inf


@jitable
def at_rest(elapsed_s: float, psi_rate: float, params) -> bool:
    """Whether a rest that began ``elapsed_s`` [s] ago is over: at least phase_pause_s, then
    until psidot_hat [rad/s] is within settle_rate_rad_s (not while it is nan), at most
    max_settle_s."""
    settled = abs(psi_rate) <= params.settle_rate_rad_s
    return elapsed_s >= params.phase_pause_s - 1e-9 and (
        settled or elapsed_s >= params.max_settle_s - 1e-9)
