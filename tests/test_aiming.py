"""The translations' aiming rules alone: the miss deadband, the re-aim, the runaway-slew
restart and the end past the goal (plain geometry)."""

import math

import pytest

from vfm_drake.config import ControllerParams
from vfm_drake.control import aiming

P = ControllerParams()


@pytest.mark.parametrize("distance", [0.0015, 0.004, 0.02, 0.05])
def test_a_line_off_by_the_miss_deadband_passes_eps_r_from_the_target(distance):
    """A line from the COM ``distance`` from the target, turned by the deadband off the
    target's direction, passes the target at distance sin(deadband): eps_r."""
    deadband = aiming.miss_deadband(distance, P.position_tolerance_m)
    assert distance * math.sin(deadband) == pytest.approx(P.position_tolerance_m)


def test_within_eps_r_any_direction_passes_within_eps_r():
    assert aiming.miss_deadband(0.0005, 0.001) == pytest.approx(math.pi / 2)
    assert aiming.miss_deadband(0.0, 0.001) == pytest.approx(math.pi / 2)


def test_the_shaft_is_aimed_again_only_if_its_line_misses_the_target():
    distance = 0.02
    deadband = aiming.miss_deadband(distance, P.position_tolerance_m)
    aim = 2.0
    assert not aiming.misses_target(aim, aim + 0.9 * deadband, distance, P)
    assert aiming.misses_target(aim, aim - 1.1 * deadband, distance, P)
    # On another 2 pi branch the shaft points the same way.
    assert not aiming.misses_target(aim, aim + 0.9 * deadband - 4 * math.pi, distance, P)


def test_no_re_aim_within_the_hold_radius_or_without_an_encoder():
    near = 0.5 * P.steering_hold_radius_m
    assert not aiming.misses_target(0.0, math.pi, near, P)
    assert not aiming.misses_target(0.0, math.nan, 0.02, P)


def test_a_runaway_slew_is_one_beyond_max_running_slew_the_short_way():
    limit = P.max_running_slew_rad
    assert aiming.runaway_slew(1.1 * limit, 0.0, P)
    assert not aiming.runaway_slew(0.9 * limit, 0.0, P)
    # 350 deg against 10 deg is a 20 deg slew.
    assert not aiming.runaway_slew(math.radians(350.0), math.radians(10.0), P)
    assert not aiming.runaway_slew(1.0, math.nan, P)


@pytest.mark.parametrize("shaft", [0.0, 0.4, -2.0])
def test_past_the_target_along_the_held_shaft(shaft):
    """Within the hold radius, a COM 1.5 mm beyond the target along the shaft has passed
    it; 1.5 mm short of it has not; outside the hold radius neither counts."""
    u = (math.cos(shaft), math.sin(shaft))
    beyond, short = 0.0015, -0.0015
    assert aiming.past_target(beyond * u[0], beyond * u[1], shaft, P)
    assert not aiming.past_target(short * u[0], short * u[1], shaft, P)
    far = 2.0 * P.steering_hold_radius_m
    assert not aiming.past_target(far * u[0], far * u[1], shaft, P)
    assert not aiming.past_target(beyond * u[0], beyond * u[1], math.nan, P)


def test_within_the_drag_hold_distance_a_correction_costs_more_than_it_gains():
    """A correction s moves the line's miss at the goal by d s and drags the object by
    k s: at the hold distance the two are equal in units of eps_r and eps_psi, nearer the
    orientation lost is the larger."""
    k, s = 0.5, math.radians(3.0)
    hold = aiming.drag_hold_distance_m(k, P)
    for d, nearer in ((0.5 * hold, True), (hold, None), (2.0 * hold, False)):
        gained, lost = d * s / P.position_tolerance_m, k * s / P.orientation_tolerance_rad
        if nearer is None:
            assert gained == pytest.approx(lost)
        else:
            assert (lost > gained) == nearer
    assert aiming.drag_hold_distance_m(math.nan, P) == 0.0  # k unknown: the miss deadband
