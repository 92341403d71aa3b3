"""The pause between phases (Algorithm 1's "omega <- 0", with our rests and aim;
docs/design.md, "Controller additions").

Every phase starts through a pause with the motor off: the object comes to rest with the
shaft held, the shaft is released for one period to turn to the new phase's direction
(aimed from the still object's estimate), and the object comes to rest again, since the
slew drags it through the patch. A translation's shaft is aimed again while its line from
the COM misses the target (aiming.misses_target), at most max_aims_per_pause aims.
``params`` is a ControllerParams.
"""

from __future__ import annotations

import dataclasses as dc


@dc.dataclass
class PauseState:
    """Where the pause before the current phase is."""

    paused: bool = True         # the motor off: the phase has not started
    aimed: bool = False         # the pause's aim made (the second rest under way)
    aim_deadband_rad: float = 0.0  # the shaft's deadband in the aim's period
    aims: int = 1               # aims made, or the first to come


def start(state: PauseState, *, aimed: bool = False, aim_deadband_rad: float = 0.0) -> None:
    """Begins a pause; ``aimed`` when the shaft is to stay held throughout (DONE, FAILED),
    ``aim_deadband_rad`` [rad] for an aim that must not move a shaft already aimed."""
    state.paused, state.aimed, state.aim_deadband_rad, state.aims = (
        True, aimed, aim_deadband_rad, 1)


def at_rest(elapsed_s: float, psi_rate: float, params) -> bool:
    """Whether a rest that began ``elapsed_s`` [s] ago is over: at least phase_pause_s, then
    until psidot_hat [rad/s] is within settle_rate_rad_s (not while it is nan), at most
    max_settle_s."""
    settled = abs(psi_rate) <= params.settle_rate_rad_s
    return elapsed_s >= params.phase_pause_s - 1e-9 and (
        settled or elapsed_s >= params.max_settle_s - 1e-9)
