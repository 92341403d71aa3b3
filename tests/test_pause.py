"""The pause's rest rule alone: at least phase_pause_s, then until still, at most
max_settle_s."""

import math

from vfm_drake.config import ControllerParams
from vfm_drake.control import pause
from vfm_drake.control.pause import PauseState

P = ControllerParams()
STILL, TURNING = 0.5 * P.settle_rate_rad_s, 2.0 * P.settle_rate_rad_s  # [rad/s]


def test_a_rest_lasts_phase_pause_s_even_for_a_still_object():
    assert not pause.at_rest(0.9 * P.phase_pause_s, STILL, P)
    assert pause.at_rest(P.phase_pause_s, STILL, P)


def test_a_rest_lasts_until_the_object_has_stopped_turning_at_most_max_settle_s():
    assert not pause.at_rest(0.5 * P.max_settle_s, TURNING, P)
    assert not pause.at_rest(0.5 * P.max_settle_s, -TURNING, P)
    assert not pause.at_rest(0.5 * P.max_settle_s, math.nan, P)  # rate not known yet
    assert pause.at_rest(P.max_settle_s, TURNING, P)
    assert pause.at_rest(P.max_settle_s, math.nan, P)


def test_a_pause_starts_with_its_aim_to_come():
    state = PauseState(paused=False, aimed=True, aim_deadband_rad=0.3, aims=3)
    pause.start(state)
    assert state == PauseState()
    pause.start(state, aimed=True, aim_deadband_rad=0.2)
    assert state.paused and state.aimed and state.aim_deadband_rad == 0.2 and state.aims == 1


def test_until_an_aim_the_shaft_is_held_where_it_was_as_the_pause_began():
    """The motor off, a slew drags the object round the contact through the stuck patch:
    the pause steers the shaft to the encoder's angle at its start (deadband 0), not to a
    command the shaft had not reached, until its aim releases the shaft."""
    state = PauseState()
    pause.start(state, shaft_rad=1.2)
    assert pause.holds_where_it_was(state) and pause.hold_deadband(state) == 0.0
    state.aimed, state.released = True, True  # the aim made: its command is held
    assert not pause.holds_where_it_was(state) and pause.hold_deadband(state) == math.inf
    pause.start(state, aimed=True, shaft_rad=1.2)  # DONE, FAILED, the kick: no aim to come
    assert pause.holds_where_it_was(state) and state.hold_rad == 1.2
    pause.start(state)  # the shaft's angle not known: its command held
    assert pause.hold_deadband(state) == math.inf
