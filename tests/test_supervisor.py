"""Algorithm1Supervisor alone, with fixed inputs: Algorithm 1's phases, the pauses, the
translations' aim and deadband, the failures."""

import math

import pytest
from supervisor_bench import GOAL, Bench, params, same_direction, towards

from vfm_drake.control.phases import Failure, Phase


def test_algorithm_1_runs_its_phases_in_order():
    p = params(fine_alignment=False)
    bench = Bench(p)
    bench.through_pause()
    # Lines 2-5: towards O by eq. 14 with the pulsed drive: the shaft along -r-hat.
    assert bench.phase == Phase.MOVE_TO_COM
    assert same_direction(bench.aim, 0.0 + math.pi)
    assert list(bench.out("motor_command")) == pytest.approx(
        [p.translation_frequency_hz, p.duty_cycle, p.pulse_period_s])
    # At O (r <= eps_r): motor off while the shaft turns to theta = 0, then out to r_c
    # with the translation drive (at omega_o the drift under theta = 0 stops at r*).
    bench.set(r=0.0005, phi=0.2, psi=0.0)
    bench.advance(0.05)
    assert bench.phase == Phase.INITIATE_CIRCLE and bench.motor == 0.0
    assert same_direction(bench.aim, 0.2)
    bench.through_pause()
    assert list(bench.out("motor_command")) == pytest.approx(
        [p.translation_frequency_hz, p.duty_cycle, p.pulse_period_s])
    # At r_c: a rest with the shaft held along r-hat, then the kick at omega_o, the short
    # way to psi_g = 1 rad from psi = 0 (positive).
    bench.set(r=p.cyclic_radius_m, phi=0.2, psi=0.0)
    bench.advance(0.05)
    assert bench.phase == Phase.KICK and bench.out("steering_deadband")[0] == math.inf
    bench.until(lambda: bench.motor > 0.0)
    assert same_direction(bench.aim, 0.2 + p.kick_angle_rad)
    assert bench.out("steering_deadband")[0] == 0.0
    assert bench.motor == p.rotation_frequency_hz
    # Rotation at theta = pi until |psi - psi_g| < eps_psi, straight from the kick with
    # the motor on (the slew to pi under vibration starts the spin).
    bench.advance(p.kick_duration_s + 0.01)
    assert bench.phase == Phase.ROTATE and same_direction(bench.aim, 0.2 + math.pi)
    assert bench.motor == p.rotation_frequency_hz
    bench.set(r=p.cyclic_radius_m, phi=0.3, psi=GOAL[2] + 0.5 * p.orientation_tolerance_rad)
    bench.advance(0.05)
    assert bench.phase == Phase.RETURN_TO_COM and bench.motor == 0.0
    bench.through_pause()
    assert bench.out("motor_command")[1] == p.duty_cycle
    # Back at O, then to the goal by eq. 14, then stop.
    bench.set(r=0.0005, phi=0.3, psi=GOAL[2])
    bench.advance(0.05)
    assert bench.phase == Phase.MOVE_TO_GOAL
    bench.through_pause()
    assert same_direction(bench.aim, towards(0.0005, 0.3, *GOAL[:2]))
    assert bench.motor == p.translation_frequency_hz
    bench.set(r=GOAL[0] + 0.0005, phi=GOAL[1], psi=GOAL[2])
    bench.advance(0.05)
    assert bench.phase == Phase.DONE and bench.motor == 0.0
    assert bench.out("failure")[0] == Failure.NONE


@pytest.mark.parametrize("psi, short_way, sign", [(0.0, True, 1.0), (2.0, True, -1.0),
                                                  (2.0, False, 1.0)])
def test_kick_sign(psi, short_way, sign):
    """With short_way the kick turns the object towards psi_g = 1 rad the short way."""
    p = params(kick_short_way=short_way)
    bench = Bench(p)
    bench.set(r=0.0005, phi=0.0, psi=psi)
    bench.until(lambda: bench.phase == Phase.INITIATE_CIRCLE and bench.motor > 0.0)
    bench.set(r=p.cyclic_radius_m, phi=0.0, psi=psi)
    bench.until(lambda: bench.phase == Phase.KICK and bench.motor > 0.0)
    assert same_direction(bench.aim, sign * p.kick_angle_rad)


@pytest.mark.parametrize("fine_alignment, next_phase", [(False, Phase.MOVE_TO_GOAL),
                                                        (True, Phase.ALIGN)])
def test_already_oriented_skips_the_rotation(fine_alignment, next_phase):
    p = params(fine_alignment=fine_alignment)
    bench = Bench(p)
    bench.set(r=0.0005, phi=0.0, psi=1.0 + 0.5 * p.orientation_tolerance_rad)
    bench.until(lambda: bench.phase != Phase.MOVE_TO_COM)
    assert bench.phase == next_phase


@pytest.mark.parametrize("fraction, next_phase", [(0.9, Phase.ALIGN),
                                                  (1.1, Phase.INITIATE_CIRCLE)])
def test_with_fine_alignment_the_rotation_is_skipped_within_its_range(fraction, next_phase):
    p = params()
    bench = Bench(p)
    bench.set(r=0.0005, phi=0.0, psi=1.0 - fraction * p.alignment_range_rad)
    bench.until(lambda: bench.phase != Phase.MOVE_TO_COM)
    assert bench.phase == next_phase


def test_timeout_and_lost_marker_fail_with_the_motor_off():
    bench = Bench(params(timeout_s=1.0))
    bench.advance(1.1)
    assert bench.phase == Phase.FAILED and bench.out("failure")[0] == Failure.TIMEOUT
    assert bench.motor == 0.0
    bench = Bench(params(max_estimate_loss_s=0.3))
    bench.advance(0.5)
    bench.set(r=0.02, phi=0.0, psi=0.0, valid=0.0)
    bench.advance(0.2)
    assert bench.phase == Phase.MOVE_TO_COM
    bench.advance(0.2)
    assert bench.phase == Phase.FAILED and bench.out("failure")[0] == Failure.ESTIMATE_LOST
    assert bench.motor == 0.0 and bench.out("steering_deadband")[0] == math.inf


def test_the_shaft_is_held_where_the_steering_direction_is_noise():
    """steering_deadband: the shaft held within 2 mm of O while steering relative to
    r-hat, and whenever the motor is off except for one period once the object is still
    in a pause (the aim); otherwise, in the translations, the angle at which the shaft's
    line from the COM misses the target by eps_r, and none while rotating."""
    p = params()
    bench = Bench(p)
    deadbands = []
    bench.until(lambda: deadbands.append(bench.out("steering_deadband")[0])
                or bench.motor > 0.0)
    pause, running = deadbands[:-1], deadbands[-1]
    assert pause.count(0.0) == 1 and pause[0] == math.inf  # one aim in the pause
    assert set(pause) == {0.0, math.inf}
    # 20 mm from O: a line 'running' off the direction to O passes eps_r from O.
    assert 0.02 * math.sin(running) == pytest.approx(p.position_tolerance_m)
    bench.set(r=0.004, phi=0.0, psi=0.0)
    bench.advance(p.period_s)
    assert 0.004 * math.sin(bench.out("steering_deadband")[0]) == pytest.approx(
        p.position_tolerance_m)
    bench.set(r=0.0015, phi=0.0, psi=0.0)
    bench.advance(0.05)
    assert bench.phase == Phase.MOVE_TO_COM and bench.out("steering_deadband")[0] == math.inf
    bench.set(r=0.0005, phi=0.0, psi=0.0)
    bench.advance(p.period_s)
    assert bench.phase == Phase.INITIATE_CIRCLE and bench.out("steering_deadband")[0] == math.inf
    bench.set(r=0.004, phi=0.0, psi=0.0)
    bench.through_pause()
    assert bench.motor == p.translation_frequency_hz
    assert bench.out("steering_deadband")[0] == 0.0


def test_a_translation_is_aimed_again_if_its_aim_dragged_the_object_round_o():
    """The pause's aim slews the shaft; if that slew has turned the object about O so
    that the shaft's line from the COM misses O by more than eps_r, the shaft is aimed
    again before the motor starts; once it points within the deadband, it is not."""
    p = params()
    bench = Bench(p)
    bench.shaft(0.0)  # not yet aimed at O (pi from phi = 0)
    deadbands = []

    def record():
        deadbands.append(bench.out("steering_deadband")[0])
        return deadbands[-1] == 0.0

    bench.until(record)  # the first aim
    bench.shaft(math.pi)  # the shaft turned to it ...
    bench.set(r=0.02, phi=0.3, psi=0.0)  # ... and dragged the COM round O
    bench.advance(p.period_s)  # past the aim's period
    deadbands.clear()
    bench.until(lambda: record() or bench.motor > 0.0)
    assert deadbands[-1] == 0.0 and bench.motor == 0.0  # aimed again
    assert same_direction(bench.aim, 0.3 + math.pi)
    bench.shaft(0.3 + math.pi)
    bench.advance(p.period_s)  # past the aim's period
    deadbands.clear()
    bench.until(lambda: record() or bench.motor > 0.0)
    assert bench.motor > 0.0 and 0.0 not in deadbands


def test_a_translation_whose_direction_swings_from_the_shaft_starts_again():
    """Running towards O with the shaft along it; the object passes O's direction by more
    than max_running_slew_rad (the shaft would have to slew with the motor on): the
    motor stops and the translation starts again through a pause."""
    p = params()
    bench = Bench(p)
    bench.shaft(math.pi)
    bench.through_pause()
    phi = -1.1 * p.max_running_slew_rad
    bench.set(r=0.02, phi=phi, psi=0.0)
    bench.advance(p.period_s)
    assert bench.phase == Phase.MOVE_TO_COM and bench.motor == 0.0
    # With the motor off the shaft stays where it is (a slew would drag the object round
    # the contact) until the pause's aim, made from the still object.
    assert bench.aim == math.pi and bench.out("steering_deadband")[0] == 0.0
    bench.until(lambda: same_direction(bench.aim, towards(0.02, phi, 0.0, 0.0)))
    assert bench.motor == 0.0
    bench.shaft(bench.aim)
    bench.through_pause()
    assert bench.phase == Phase.MOVE_TO_COM


def test_a_translation_whose_object_spins_starts_again():
    """Running towards O, the object starts to spin about the contact faster than
    max_running_spin_rad_s (the aim would follow the COM's orbit and the shaft drag it
    on): the motor stops and the translation starts again through a pause; slower, it
    runs on."""
    p = params()
    bench = Bench(p)
    bench.shaft(math.pi)
    bench.through_pause()
    bench.set(r=0.02, phi=0.0, psi=0.0, psidot=0.9 * p.max_running_spin_rad_s)
    bench.advance(p.period_s)
    assert bench.phase == Phase.MOVE_TO_COM and bench.motor > 0.0
    bench.set(r=0.02, phi=0.0, psi=0.0, psidot=-1.1 * p.max_running_spin_rad_s)
    bench.advance(p.period_s)
    assert bench.phase == Phase.MOVE_TO_COM and bench.motor == 0.0
    bench.set(r=0.02, phi=0.0, psi=0.0)
    bench.through_pause()
    assert bench.phase == Phase.MOVE_TO_COM


def test_the_way_out_ends_once_the_object_has_passed_the_goal_within_the_hold_radius():
    """With the shaft held (within 2 mm of the goal) along +x, the object 1.5 mm beyond
    the goal along x ends MOVE_TO_GOAL; 1.5 mm short of it does not."""
    p = params(fine_alignment=False)
    goal = (0.02, 0.0, 0.0)
    for x, done in ((goal[0] + 0.0015, True), (goal[0] - 0.0015, False)):
        bench = Bench(p, goal=goal)
        bench.shaft(0.0)
        bench.set(r=0.0005, phi=0.0, psi=0.0)
        bench.until(lambda: bench.phase == Phase.MOVE_TO_GOAL and bench.motor > 0.0)
        bench.set(r=x, phi=0.0, psi=0.0)
        bench.advance(2 * p.period_s)
        assert (bench.phase == Phase.DONE) == done


def test_a_way_out_to_r_c_that_stalls_ends_the_rotations():
    """INITIATE_CIRCLE still short of r_c after max_circle_initiation_s: back to O, and on
    to the fine alignment rather than another rotation."""
    p = params()
    bench = Bench(p)
    bench.set(r=0.0005, phi=0.0, psi=0.0)
    bench.until(lambda: bench.phase == Phase.INITIATE_CIRCLE and bench.motor > 0.0)
    bench.set(r=0.003, phi=0.0, psi=0.0)  # stalled at 3 mm, r_c 7.75 mm
    bench.advance(p.max_circle_initiation_s - 0.5)
    assert bench.phase == Phase.INITIATE_CIRCLE
    bench.until(lambda: bench.phase == Phase.RETURN_TO_COM)
    bench.set(r=0.0005, phi=0.0, psi=0.0)
    bench.until(lambda: bench.phase != Phase.RETURN_TO_COM)
    assert bench.phase == Phase.ALIGN


@pytest.mark.parametrize("turn_per_slew, next_phase", [(0.5, Phase.RETURN_TO_COM),
                                                        (0.05, Phase.MOVE_TO_GOAL)])
def test_a_re_aim_at_the_goal_whose_drag_would_diverge_goes_back_through_o(
        turn_per_slew, next_phase):
    """MOVE_TO_GOAL restarts 3 mm past its goal 20 mm out; the pause's aim (a half turn)
    drags the object round O by turn_per_slew of it. A light object (k 0.5) would be
    dragged 16 mm by the next aim, 9 mm from the goal: it goes back to O, where an aim has
    no lever arm; a heavy one (k 0.05) is aimed again."""
    p = params(fine_alignment=False)
    bench = Bench(p, goal=(0.02, 0.0, 0.0))
    bench.shaft(0.0)
    bench.set(r=0.0005, phi=0.0, psi=0.0)
    bench.until(lambda: bench.phase == Phase.MOVE_TO_GOAL and bench.motor > 0.0)
    bench.set(r=0.023, phi=0.0, psi=0.0)  # past the goal: the aim flips
    bench.until(lambda: bench.motor == 0.0 and same_direction(bench.aim, math.pi))
    bench.shaft(math.pi)  # the aim's slew, and its drag
    bench.set(r=0.023, phi=0.4, psi=turn_per_slew * math.pi)
    bench.advance(p.period_s)  # past the aim's period: its command held while at rest
    bench.until(lambda: bench.phase != Phase.MOVE_TO_GOAL
                or bench.out("steering_deadband")[0] == 0.0)  # gone, or aimed again
    assert bench.phase == next_phase and bench.motor == 0.0
