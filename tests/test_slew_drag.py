"""The motor-off slew's drag fraction learnt from the pauses' aims, and where a re-aim at
the goal diverges (control/slew_drag.py)."""

import math

import pytest

from vfm_drake.control import slew_drag
from vfm_drake.control.slew_drag import DragState

MIN_SLEW = math.radians(10.0)


def _aim(state, psi0, shaft0, slew, turn):
    slew_drag.aim_released(state, psi0, shaft0)
    slew_drag.aim_settled(state, psi0 + turn, shaft0 + slew)


def test_the_fraction_is_the_least_squares_turn_per_slew_weighted_by_the_large_slews():
    state = DragState()
    _aim(state, 0.3, 5.0, 1.0, 0.6)    # the object turns with 60 % of the slew
    _aim(state, 0.9, 6.0, -0.5, -0.3)  # both ways, the angles unwrapped
    assert slew_drag.drag_fraction(state, MIN_SLEW) == pytest.approx(0.6)
    _aim(state, 0.6, 5.5, 0.05, 0.05)  # a small slew, psi's noise as large: little weight
    assert slew_drag.drag_fraction(state, MIN_SLEW) == pytest.approx(0.6, abs=0.01)


def test_the_fraction_is_unknown_until_the_slews_stand_above_psis_noise_and_kept_in_0_1():
    state = DragState()
    assert math.isnan(slew_drag.drag_fraction(state, MIN_SLEW))
    _aim(state, 0.0, 0.0, 0.5 * MIN_SLEW, 0.5 * MIN_SLEW)
    assert math.isnan(slew_drag.drag_fraction(state, MIN_SLEW))
    _aim(state, 0.0, 0.0, 2.0 * MIN_SLEW, 3.0 * MIN_SLEW)  # noise: more than the slew
    assert slew_drag.drag_fraction(state, MIN_SLEW) == 1.0


def test_an_aim_not_known_to_have_been_released_is_not_measured():
    state = DragState()
    slew_drag.aim_released(state, math.nan, 1.0)  # no psi estimate when released
    slew_drag.aim_settled(state, 0.5, 2.0)
    assert state.slew_squares_rad2 == 0.0
    slew_drag.aim_settled(state, 0.5, 2.0)  # a rest with no aim before it
    assert state.slew_squares_rad2 == 0.0


def test_a_re_aim_diverges_where_its_drag_moves_the_com_further_than_the_goal_is():
    # The rectangle 33 mm from O and 5 mm from its goal, k 0.3, a 150 degree slew: the
    # chord is 25 mm; from O (r = 0) or 30 mm from the goal it is not.
    slew, k = math.radians(150.0), 0.3
    assert slew_drag.re_aim_diverges(k, slew, 0.033, 0.005)
    assert slew_drag.re_aim_diverges(k, -slew, 0.033, 0.005)
    assert not slew_drag.re_aim_diverges(k, slew, 0.0, 0.005)
    assert not slew_drag.re_aim_diverges(k, slew, 0.033, 0.030)
    # The disk's k 0.05: a reversal 10 mm from O moves it 1.6 mm.
    assert not slew_drag.re_aim_diverges(0.05, math.pi, 0.010, 0.002)
    assert not slew_drag.re_aim_diverges(math.nan, slew, 0.033, 0.005)
