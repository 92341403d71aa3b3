"""Algorithm1Supervisor alone through the rotation and the fine alignment: the test turns
the object by feeding psi_hat and psidot_hat one camera period at a time."""

import math

import pytest
from supervisor_bench import GOAL, Bench, params, towards

from vfm_drake.control.phases import Phase


def _turn(bench, r, psi0, rate, seconds):
    """Feeds psi_hat = psi0 + rate * t [rad] and psidot_hat = rate at r [m], one camera
    period at a time; returns the last psi fed."""
    psi = psi0
    for _ in range(round(seconds / bench.params.period_s)):
        bench.set(r=r, phi=0.0, psi=psi, psidot=rate)
        bench.advance(bench.params.period_s)
        psi += rate * bench.params.period_s
    return psi - rate * bench.params.period_s


def _turn_until_stopped(bench, psi):
    """Goes on turning at 1 rad/s from psi [rad] at r_c until ROTATE ends; returns the
    last psi fed."""
    p = bench.params
    while bench.phase == Phase.ROTATE:
        psi = _turn(bench, p.cyclic_radius_m, psi + p.period_s, 1.0, p.period_s)
    return psi


def _to_rotate(bench):
    """From the start to ROTATE running, with psi_hat = 0 (goal psi_g = 1 rad)."""
    p = bench.params
    bench.set(r=0.0005, phi=0.0, psi=0.0)
    bench.until(lambda: bench.phase == Phase.INITIATE_CIRCLE)
    bench.set(r=p.cyclic_radius_m, phi=0.0, psi=0.0)
    bench.until(lambda: bench.phase == Phase.ROTATE and bench.motor > 0.0)
    assert bench.motor == p.rotation_frequency_hz


def test_the_rotation_stops_where_the_coast_will_reach_psi_g():
    """Turning towards psi_g = 1 rad at 1 rad/s with beta = 3 rad/s^2, the rotation stops
    with 1 / 6 rad (the coast) to go, not at eps_psi."""
    p = params(fine_alignment=False)
    bench = Bench(p)
    _to_rotate(bench)
    psi = _turn(bench, p.cyclic_radius_m, 0.0, 1.0, 0.5)
    assert bench.phase == Phase.ROTATE
    psi = _turn_until_stopped(bench, psi)
    coast = 1.0 / (2.0 * p.coast_deceleration_rad_s2)
    assert 1.0 - psi == pytest.approx(coast, abs=2.0 * p.period_s)
    assert bench.phase == Phase.RETURN_TO_COM and bench.motor == 0.0


def test_the_pause_lasts_until_the_object_has_stopped_turning():
    p = params()
    bench = Bench(p)
    _to_rotate(bench)
    psi = _turn(bench, p.cyclic_radius_m, 0.0, 1.0, 0.9)
    assert bench.phase == Phase.RETURN_TO_COM
    # Still coasting at 0.5 rad/s after phase_pause_s: the motor stays off.
    psi = _turn(bench, p.cyclic_radius_m, psi, 0.5, p.phase_pause_s + 0.1)
    assert bench.motor == 0.0
    # Stopped at psi_g (within eps_psi): the return to O starts with the pulsed drive.
    _turn(bench, p.cyclic_radius_m, 1.0, 0.0, p.phase_pause_s + 0.1)
    assert bench.phase == Phase.RETURN_TO_COM
    assert bench.motor == p.translation_frequency_hz


def test_settled_outside_eps_psi_it_rotates_again_with_the_learnt_coast():
    """Stopped at 1 rad/s, 1/6 rad short of psi_g, and coasting only 0.1 rad, the object
    settles 4 deg short: beta = 1 / (2 0.1) = 5 rad/s^2 is learnt, and Algorithm 1's
    do-while rotates again."""
    p = params(fine_alignment=False)
    bench = Bench(p)
    _to_rotate(bench)
    psi = _turn(bench, p.cyclic_radius_m, 0.0, 1.0, 0.5)
    psi = _turn_until_stopped(bench, psi)
    _turn(bench, p.cyclic_radius_m, psi + 0.1, 0.0, p.phase_pause_s + 0.05)
    assert bench.phase in (Phase.INITIATE_CIRCLE, Phase.KICK, Phase.ROTATE)
    assert bench.system.coast_deceleration(bench.context) == pytest.approx(5.0)


def test_with_fine_alignment_the_rotation_stops_once_its_coast_ends_within_range():
    """Turning towards psi_g = 1 rad at 1 rad/s: the coast (1/6 rad at beta = 3 rad/s^2)
    would end within alignment_range_rad, so the rotation stops there."""
    p = params()
    bench = Bench(p)
    _to_rotate(bench)
    psi = _turn(bench, p.cyclic_radius_m, 0.0, 1.0, 0.3)
    psi = _turn_until_stopped(bench, psi)
    coast = 1.0 / (2.0 * p.coast_deceleration_rad_s2)
    assert 1.0 - psi - coast == pytest.approx(p.alignment_range_rad, abs=2.0 * p.period_s)


def test_a_rotation_whose_circle_collapses_into_o_is_stopped():
    p = params()
    bench = Bench(p, goal=(0.02, 0.5, 3.0))
    _to_rotate(bench)
    bench.set(r=0.5 * p.steering_hold_radius_m, phi=0.0, psi=0.0)
    bench.advance(p.period_s)
    assert bench.phase == Phase.RETURN_TO_COM and bench.motor == 0.0


def test_no_rotation_is_started_once_max_rotations_are_used():
    p = params(max_rotations=1, fine_alignment=False)
    bench = Bench(p)
    _to_rotate(bench)
    psi = _turn(bench, p.cyclic_radius_m, 0.0, 1.0, 0.5)
    psi = _turn_until_stopped(bench, psi)
    _turn(bench, p.cyclic_radius_m, psi + 0.2, 0.0, p.phase_pause_s + 0.05)
    bench.until(lambda: bench.motor > 0.0)
    assert bench.phase == Phase.RETURN_TO_COM
    assert bench.motor == p.translation_frequency_hz


def test_alignment_strokes_the_shaft_slowly_out_and_quickly_back():
    """ALIGN at O, motor off: the shaft pointing from the COM to the goal (eq. 14), then
    turned towards the error at alignment_rate_rad_s, held, and put back at once;
    MOVE_TO_GOAL, with the shaft still aimed, once the settled psi_hat is within eps_psi."""
    p = params()
    bench = Bench(p)
    r_hat, phi_hat = 0.0005, 0.3
    aim = towards(r_hat, phi_hat, *GOAL[:2])  # the goal's direction from the COM
    assert abs(aim - GOAL[1]) > 0.005  # not quite phi_g

    def feed(psi, seconds):
        for _ in range(round(seconds / p.period_s)):
            bench.set(r=r_hat, phi=phi_hat, psi=psi)
            bench.advance(p.period_s)

    def feed_until(psi, condition):
        end = bench.context.get_time() + 5.0
        while not condition():
            assert bench.context.get_time() < end
            feed(psi, p.period_s)

    psi = GOAL[2] - 0.1  # within the alignment's range: no rotation
    feed_until(psi, lambda: bench.phase == Phase.ALIGN)
    feed_until(psi, lambda: bench.aim - aim > 1e-9)  # aimed, then turning
    assert bench.motor == 0.0 and bench.out("steering_deadband")[0] == 0.0
    turned = bench.aim - aim
    feed(psi, 0.1)
    assert bench.aim - aim == pytest.approx(  # to one sample of the ramp
        turned + p.alignment_rate_rad_s * 0.1, abs=p.alignment_rate_rad_s * p.period_s)
    feed_until(psi, lambda: bench.aim - aim == pytest.approx(0.1))  # the whole error
    feed(psi, 0.1)
    assert bench.aim - aim == pytest.approx(0.1)  # and no further while held
    psi = GOAL[2] - 0.005  # the object turned with the shaft
    feed_until(psi, lambda: bench.aim == pytest.approx(aim))  # straight back
    assert bench.phase == Phase.ALIGN and bench.motor == 0.0
    feed_until(psi, lambda: bench.phase == Phase.MOVE_TO_GOAL)  # within eps_psi now
    feed_until(psi, lambda: bench.motor > 0.0)
    assert bench.motor == p.translation_frequency_hz


def test_rotate_steers_by_psi_and_the_body_fixed_bearing():
    """In ROTATE the shaft is aimed at psi_hat + c_bar + pi, c_bar the COM's bearing in
    the body averaged over body_bearing_window_s: a 0.3 rad jump of phi_hat alone (the
    position estimate's noise at r_c) moves the aim by only a period's share of it, a
    turn of psi_hat moves it one for one, and held, the bearing's jump is learnt over
    the window."""
    p = params(fine_alignment=False)
    bench = Bench(p)
    _to_rotate(bench)
    before = bench.aim
    assert before == pytest.approx(0.0 + math.pi)  # phi = psi = 0: c_bar = 0
    gain = p.period_s / p.body_bearing_window_s
    bench.set(r=p.cyclic_radius_m, phi=0.3, psi=0.0, psidot=1.0)
    bench.advance(p.period_s)
    assert abs(bench.aim - before) == pytest.approx(gain * 0.3, rel=0.05)
    bench.set(r=p.cyclic_radius_m, phi=0.3 + 0.2, psi=0.2, psidot=1.0)
    bench.advance(p.period_s)
    assert bench.aim - before == pytest.approx(0.2 + 2 * gain * 0.3, rel=0.05)
    bench.advance(2.0 * p.body_bearing_window_s)
    assert bench.aim - before == pytest.approx(0.2 + 0.3, abs=0.3 * math.exp(-2.0) + 1e-3)
