"""PositionController (eq. 14) and Algorithm1Supervisor alone, with fixed inputs."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from vfm_drake.config import ControllerParams
from vfm_drake.control.phases import Failure, Phase
from vfm_drake.control.position_controller import PositionController, position_law_theta
from vfm_drake.control.supervisor import Algorithm1Supervisor


@pytest.mark.parametrize("r, phi, r_g, phi_g, expected", [
    (0.02, 0.7, 0.0, 0.0, math.pi),          # towards O: theta = pi
    (0.02, 0.7, 0.05, 0.7, 0.0),             # outward on the same ray: theta = 0
    (0.0, 0.0, 0.03, 1.2, 1.2),              # from O: theta = phi_g (Algorithm 1, r = 0)
    (0.01, 0.0, 0.01, math.pi / 2, 3 * math.pi / 4),  # to a point 90 deg round
])
def test_eq_14(r, phi, r_g, phi_g, expected):
    assert position_law_theta(r, phi, r_g, phi_g) == pytest.approx(
        (expected + math.pi) % (2 * math.pi) - math.pi)


def test_position_controller_system():
    system = PositionController()
    context = system.CreateDefaultContext()
    system.GetInputPort("estimated_state").FixValue(context, [0.02, 0.7, 1.0])
    system.GetInputPort("position_target").FixValue(context, [0.0, 0.0])
    assert system.GetOutputPort("theta").Eval(context)[0] == pytest.approx(-math.pi)


class Bench:
    """The supervisor alone; the test plays the estimator and the position controller."""

    def __init__(self, params=ControllerParams(), goal=(0.02, 0.5, 1.0)):
        self.params = params
        self.system = Algorithm1Supervisor(params)
        self.simulator = Simulator(self.system)
        self.context = self.simulator.get_mutable_context()
        self.system.GetInputPort("goal").FixValue(self.context, list(goal))
        self.set(r=0.02, phi=0.0, psi=0.0, theta=math.pi)
        self.simulator.Initialize()

    def set(self, r, phi, psi, theta, valid=1.0):
        self.system.GetInputPort("estimated_state").FixValue(self.context, [r, phi, psi])
        self.system.GetInputPort("measurement_valid").FixValue(self.context, [valid])
        self.system.GetInputPort("position_theta").FixValue(self.context, [theta])

    def advance(self, seconds):
        self.simulator.AdvanceTo(self.context.get_time() + seconds)

    def until(self, condition, seconds=5.0):
        """Advances one period at a time until ``condition()``; fails after seconds."""
        end = self.context.get_time() + seconds
        while not condition():
            assert self.context.get_time() < end, "condition not reached"
            self.advance(self.params.period_s)

    def through_pause(self):
        """Advances through a pause (object still: 2 phase_pause_s and the aim) until the
        motor is on."""
        start = self.context.get_time()
        self.until(lambda: self.out("motor_command")[0] > 0.0)
        assert self.context.get_time() - start >= self.params.phase_pause_s - 1e-9

    def out(self, name):
        return self.system.GetOutputPort(name).Eval(self.context)

    @property
    def phase(self):
        return Phase(int(self.out("phase")[0]))


def test_algorithm_1_runs_its_phases_in_order():
    p = ControllerParams(fine_alignment=False)
    goal = (0.02, 0.5, 1.0)
    bench = Bench(p, goal)
    bench.through_pause()
    # Lines 2-5: towards O by eq. 14 with the pulsed drive.
    assert bench.phase == Phase.MOVE_TO_COM
    assert bench.out("theta")[0] == pytest.approx(math.pi)
    assert list(bench.out("motor_command")) == pytest.approx(
        [p.translation_frequency_hz, p.duty_cycle, p.pulse_period_s])
    assert list(bench.out("position_target")) == [0.0, 0.0]
    # At O (r <= eps_r): motor off while the shaft turns to theta = 0, then out at omega_o.
    bench.set(r=0.0005, phi=0.0, psi=0.0, theta=math.pi)
    bench.advance(0.05)
    assert bench.phase == Phase.INITIATE_CIRCLE and bench.out("motor_command")[0] == 0.0
    assert bench.out("theta")[0] == 0.0
    bench.through_pause()
    assert bench.out("motor_command")[0] == p.rotation_frequency_hz
    # At r_c: the kick, the short way to psi_g = 1 rad from psi = 0 (positive).
    bench.set(r=p.cyclic_radius_m, phi=0.0, psi=0.0, theta=math.pi)
    bench.advance(0.05)
    bench.through_pause()
    assert bench.phase == Phase.KICK
    assert bench.out("theta")[0] == pytest.approx(p.kick_angle_rad)
    assert bench.out("motor_command")[0] == p.rotation_frequency_hz
    bench.advance(p.kick_duration_s + 0.05)
    # Rotation at theta = pi until |psi - psi_g| < eps_psi.
    bench.through_pause()
    assert bench.phase == Phase.ROTATE and bench.out("theta")[0] == pytest.approx(math.pi)
    assert bench.out("motor_command")[0] == p.rotation_frequency_hz
    bench.set(r=p.cyclic_radius_m, phi=0.3, psi=goal[2] + 0.5 * p.orientation_tolerance_rad,
              theta=math.pi)
    bench.advance(0.05)
    assert bench.phase == Phase.RETURN_TO_COM and bench.out("motor_command")[0] == 0.0
    bench.through_pause()
    assert bench.out("motor_command")[1] == p.duty_cycle
    # Back at O, then to the goal by eq. 14, then stop.
    bench.set(r=0.0005, phi=0.3, psi=goal[2], theta=math.pi)
    bench.advance(0.05)
    assert bench.phase == Phase.MOVE_TO_GOAL
    assert list(bench.out("position_target")) == pytest.approx(goal[:2])
    bench.set(r=0.0005, phi=0.3, psi=goal[2], theta=0.4)
    bench.through_pause()
    assert bench.out("theta")[0] == pytest.approx(0.4)
    assert bench.out("motor_command")[0] == p.translation_frequency_hz
    bench.set(r=goal[0] + 0.0005, phi=goal[1], psi=goal[2], theta=0.0)
    bench.advance(0.05)
    assert bench.phase == Phase.DONE and bench.out("motor_command")[0] == 0.0
    assert bench.out("failure")[0] == Failure.NONE


@pytest.mark.parametrize("psi, short_way, sign", [(0.0, True, 1.0), (2.0, True, -1.0),
                                                  (2.0, False, 1.0)])
def test_kick_sign(psi, short_way, sign):
    """With short_way the kick turns the object towards psi_g = 1 rad the short way."""
    p = ControllerParams(kick_short_way=short_way)
    bench = Bench(p, goal=(0.02, 0.5, 1.0))
    bench.set(r=0.0005, phi=0.0, psi=psi, theta=math.pi)
    bench.until(lambda: bench.phase == Phase.INITIATE_CIRCLE
                and bench.out("motor_command")[0] > 0.0)
    bench.set(r=p.cyclic_radius_m, phi=0.0, psi=psi, theta=math.pi)
    bench.advance(0.05)
    bench.through_pause()
    assert bench.phase == Phase.KICK
    assert bench.out("theta")[0] == pytest.approx(sign * p.kick_angle_rad)


@pytest.mark.parametrize("fine_alignment, next_phase", [(False, Phase.MOVE_TO_GOAL),
                                                        (True, Phase.ALIGN)])
def test_already_oriented_skips_the_rotation(fine_alignment, next_phase):
    p = ControllerParams(fine_alignment=fine_alignment)
    bench = Bench(p, goal=(0.02, 0.5, 1.0))
    bench.set(r=0.0005, phi=0.0, psi=1.0 + 0.5 * p.orientation_tolerance_rad, theta=math.pi)
    bench.until(lambda: bench.phase != Phase.MOVE_TO_COM)
    assert bench.phase == next_phase


def test_with_fine_alignment_the_rotation_is_skipped_within_its_range():
    p = ControllerParams()
    bench = Bench(p, goal=(0.02, 0.5, 1.0))
    bench.set(r=0.0005, phi=0.0, psi=1.0 - 0.9 * p.alignment_range_rad, theta=math.pi)
    bench.until(lambda: bench.phase != Phase.MOVE_TO_COM)
    assert bench.phase == Phase.ALIGN
    bench = Bench(p, goal=(0.02, 0.5, 1.0))
    bench.set(r=0.0005, phi=0.0, psi=1.0 - 1.1 * p.alignment_range_rad, theta=math.pi)
    bench.until(lambda: bench.phase != Phase.MOVE_TO_COM)
    assert bench.phase == Phase.INITIATE_CIRCLE


def test_timeout_and_lost_marker_fail_with_the_motor_off():
    p = ControllerParams(timeout_s=1.0)
    bench = Bench(p)
    bench.advance(1.1)
    assert bench.phase == Phase.FAILED and bench.out("failure")[0] == Failure.TIMEOUT
    assert bench.out("motor_command")[0] == 0.0
    bench = Bench(ControllerParams(max_estimate_loss_s=0.3))
    bench.advance(0.5)
    bench.set(r=0.02, phi=0.0, psi=0.0, theta=math.pi, valid=0.0)
    bench.advance(0.2)
    assert bench.phase == Phase.MOVE_TO_COM
    bench.advance(0.2)
    assert bench.phase == Phase.FAILED and bench.out("failure")[0] == Failure.ESTIMATE_LOST
    assert bench.out("motor_command")[0] == 0.0


def test_the_shaft_is_held_where_the_steering_direction_is_noise():
    """steering_deadband: the shaft held within 2 mm of O while steering relative to
    r-hat, within 2 mm of the goal while steering to it, and whenever the motor is off
    except for one period once the object is still in a pause (the aim); otherwise, in the
    translations, the angle at which the shaft's line from the COM misses the target by
    eps_r, and none while rotating."""
    p = ControllerParams()
    bench = Bench(p, goal=(0.02, 0.5, 1.0))
    deadbands = []
    bench.until(lambda: deadbands.append(bench.out("steering_deadband")[0])
                or bench.out("motor_command")[0] > 0.0)
    pause, running = deadbands[:-1], deadbands[-1]
    assert pause.count(0.0) == 1 and pause[0] == math.inf  # one aim in the pause
    assert set(pause) == {0.0, math.inf}
    # 20 mm from O: a line 'running' off the direction to O passes eps_r from O.
    assert 0.02 * math.sin(running) == pytest.approx(p.position_tolerance_m)
    bench.set(r=0.004, phi=0.0, psi=0.0, theta=math.pi)
    bench.advance(p.period_s)
    assert 0.004 * math.sin(bench.out("steering_deadband")[0]) == pytest.approx(
        p.position_tolerance_m)
    bench.set(r=0.0015, phi=0.0, psi=0.0, theta=math.pi)
    bench.advance(0.05)
    assert bench.phase == Phase.MOVE_TO_COM and bench.out("steering_deadband")[0] == math.inf
    bench.set(r=0.0005, phi=0.0, psi=0.0, theta=math.pi)
    bench.advance(p.period_s)
    assert bench.phase == Phase.INITIATE_CIRCLE and bench.out("steering_deadband")[0] == math.inf
    bench.set(r=0.004, phi=0.0, psi=0.0, theta=math.pi)
    bench.through_pause()
    assert bench.out("motor_command")[0] == p.rotation_frequency_hz
    assert bench.out("steering_deadband")[0] == 0.0


def test_a_translation_is_aimed_again_if_its_aim_dragged_the_object_round_o():
    """The pause's aim slews the shaft; if that slew has turned the object about O so
    that the shaft's line from the COM misses O by more than eps_r, the shaft is aimed
    again before the motor starts; once it points within the deadband, it is not."""
    p = ControllerParams()
    bench = Bench(p)
    shaft = bench.system.GetInputPort("steering_angle_measured")
    shaft.FixValue(bench.context, [0.0])  # not yet aimed at O (pi from phi = 0)
    deadbands = []

    def record():
        deadbands.append(bench.out("steering_deadband")[0])
        return deadbands[-1] == 0.0

    bench.until(record)  # the first aim
    shaft.FixValue(bench.context, [math.pi])  # the shaft turned to it ...
    bench.set(r=0.02, phi=0.3, psi=0.0, theta=math.pi)  # ... and dragged the COM round O
    bench.advance(p.period_s)  # past the aim's period
    deadbands.clear()
    bench.until(lambda: record() or bench.out("motor_command")[0] > 0.0)
    assert deadbands[-1] == 0.0 and bench.out("motor_command")[0] == 0.0  # aimed again
    shaft.FixValue(bench.context, [0.3 + math.pi])
    bench.advance(p.period_s)  # past the aim's period
    deadbands.clear()
    bench.until(lambda: record() or bench.out("motor_command")[0] > 0.0)
    assert bench.out("motor_command")[0] > 0.0 and 0.0 not in deadbands


def test_move_to_goal_decides_by_the_position_estimate():
    """One frame's estimate within eps_r of the goal does not end MOVE_TO_GOAL while the
    position_estimate (the window's line fit) is still 3 mm short; the fit's does."""
    p = ControllerParams()
    goal = (0.02, 0.5, 1.0)
    bench = Bench(p, goal=goal)
    fitted = bench.system.GetInputPort("position_estimate")

    def at(r, fit_r):
        bench.set(r=r, phi=goal[1], psi=goal[2], theta=0.0)
        fitted.FixValue(bench.context, [fit_r * math.cos(goal[1]), fit_r * math.sin(goal[1])])

    at(0.0005, 0.0005)  # at O and at psi_g: on to ALIGN, which has nothing to do
    bench.until(lambda: bench.phase == Phase.MOVE_TO_GOAL
                and bench.out("motor_command")[0] > 0.0)
    at(goal[0], goal[0] - 0.003)  # a frame at the goal, the fit 3 mm short of it
    bench.advance(0.1)
    assert bench.phase == Phase.MOVE_TO_GOAL and bench.out("motor_command")[0] > 0.0
    at(goal[0], goal[0] - 0.0005)
    bench.advance(p.period_s)
    assert bench.phase == Phase.DONE and bench.out("motor_command")[0] == 0.0


def test_a_way_out_to_r_c_that_stalls_ends_the_rotations():
    """INITIATE_CIRCLE still short of r_c after max_circle_initiation_s: back to O, and on
    to the fine alignment rather than another rotation."""
    p = ControllerParams()
    bench = Bench(p, goal=(0.02, 0.5, 1.0))
    bench.set(r=0.0005, phi=0.0, psi=0.0, theta=math.pi)
    bench.until(lambda: bench.phase == Phase.INITIATE_CIRCLE
                and bench.out("motor_command")[0] > 0.0)
    bench.set(r=0.003, phi=0.0, psi=0.0, theta=0.0)  # stalled at 3 mm, r_c 7.75 mm
    bench.advance(p.max_circle_initiation_s - 0.5)
    assert bench.phase == Phase.INITIATE_CIRCLE
    bench.until(lambda: bench.phase == Phase.RETURN_TO_COM)
    bench.set(r=0.0005, phi=0.0, psi=0.0, theta=math.pi)
    bench.until(lambda: bench.phase != Phase.RETURN_TO_COM)
    assert bench.phase == Phase.ALIGN


def _turn(bench, r, psi0, rate, seconds):
    """Feeds psi_hat = psi0 + rate * t [rad] at r [m], one camera period at a time;
    returns the last psi fed."""
    psi = psi0
    for _ in range(round(seconds / bench.params.period_s)):
        bench.set(r=r, phi=0.0, psi=psi, theta=math.pi)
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
    bench.set(r=0.0005, phi=0.0, psi=0.0, theta=math.pi)
    bench.until(lambda: bench.phase == Phase.INITIATE_CIRCLE)
    bench.set(r=p.cyclic_radius_m, phi=0.0, psi=0.0, theta=math.pi)
    bench.until(lambda: bench.phase == Phase.ROTATE and bench.out("motor_command")[0] > 0.0)
    assert bench.phase == Phase.ROTATE
    assert bench.out("motor_command")[0] == p.rotation_frequency_hz


def test_the_rotation_stops_where_the_coast_will_reach_psi_g():
    """Turning towards psi_g = 1 rad at 1 rad/s with beta = 3 rad/s^2, the rotation stops
    with 1 / 6 rad (the coast) to go, not at eps_psi."""
    p = ControllerParams(fine_alignment=False)
    bench = Bench(p, goal=(0.02, 0.5, 1.0))
    _to_rotate(bench)
    psi = _turn(bench, p.cyclic_radius_m, 0.0, 1.0, 0.5)
    assert bench.phase == Phase.ROTATE
    psi = _turn_until_stopped(bench, psi)
    coast = 1.0 / (2.0 * p.coast_deceleration_rad_s2)
    assert 1.0 - psi == pytest.approx(coast, abs=2.0 * p.period_s)
    assert bench.phase == Phase.RETURN_TO_COM and bench.out("motor_command")[0] == 0.0


def test_the_pause_lasts_until_the_object_has_stopped_turning():
    p = ControllerParams()
    bench = Bench(p, goal=(0.02, 0.5, 1.0))
    _to_rotate(bench)
    psi = _turn(bench, p.cyclic_radius_m, 0.0, 1.0, 0.9)
    assert bench.phase == Phase.RETURN_TO_COM
    # Still coasting at 0.5 rad/s after phase_pause_s: the motor stays off.
    psi = _turn(bench, p.cyclic_radius_m, psi, 0.5, p.phase_pause_s + 0.1)
    assert bench.out("motor_command")[0] == 0.0
    # Stopped at psi_g (within eps_psi): the return to O starts with the pulsed drive.
    _turn(bench, p.cyclic_radius_m, 1.0, 0.0, p.rate_window_s + 0.1)
    assert bench.phase == Phase.RETURN_TO_COM
    assert bench.out("motor_command")[0] == p.translation_frequency_hz


def test_settled_outside_eps_psi_it_rotates_again_with_the_learnt_coast():
    """Stopped (at 1 rad/s, 1/6 rad short of psi_g) and coasting only 0.1 rad, the object
    settles 4 deg short: beta = 1 / (2 0.1) = 5 rad/s^2 is learnt, and Algorithm 1's
    do-while rotates again."""
    p = ControllerParams(fine_alignment=False)
    bench = Bench(p, goal=(0.02, 0.5, 1.0))
    _to_rotate(bench)
    psi = _turn(bench, p.cyclic_radius_m, 0.0, 1.0, 0.5)
    psi = _turn_until_stopped(bench, psi)
    _turn(bench, p.cyclic_radius_m, psi + 0.1, 0.0, p.phase_pause_s + p.rate_window_s + 0.05)
    assert bench.phase in (Phase.INITIATE_CIRCLE, Phase.KICK, Phase.ROTATE)
    assert bench.system.coast_deceleration(bench.context) == pytest.approx(
        1.0 / (2.0 * 0.1), rel=0.05)


def test_with_fine_alignment_the_rotation_stops_once_its_coast_ends_within_range():
    """Turning towards psi_g = 1 rad at 1 rad/s: the coast (1/6 rad at beta = 3 rad/s^2)
    would end within alignment_range_rad, so the rotation stops there."""
    p = ControllerParams()
    bench = Bench(p, goal=(0.02, 0.5, 1.0))
    _to_rotate(bench)
    psi = _turn(bench, p.cyclic_radius_m, 0.0, 1.0, 0.3)
    psi = _turn_until_stopped(bench, psi)
    coast = 1.0 / (2.0 * p.coast_deceleration_rad_s2)
    assert 1.0 - psi - coast == pytest.approx(p.alignment_range_rad, abs=2.0 * p.period_s)


def test_a_rotation_whose_circle_collapses_into_o_is_stopped():
    p = ControllerParams()
    bench = Bench(p, goal=(0.02, 0.5, 3.0))
    _to_rotate(bench)
    bench.set(r=0.5 * p.steering_hold_radius_m, phi=0.0, psi=0.0, theta=math.pi)
    bench.advance(p.period_s)
    assert bench.phase == Phase.RETURN_TO_COM and bench.out("motor_command")[0] == 0.0


def test_no_rotation_is_started_once_max_rotations_are_used():
    p = ControllerParams(max_rotations=1, fine_alignment=False)
    bench = Bench(p, goal=(0.02, 0.5, 1.0))
    _to_rotate(bench)
    psi = _turn(bench, p.cyclic_radius_m, 0.0, 1.0, 0.5)
    psi = _turn_until_stopped(bench, psi)
    _turn(bench, p.cyclic_radius_m, psi + 0.2, 0.0, p.phase_pause_s + p.rate_window_s + 0.05)
    assert bench.phase == Phase.RETURN_TO_COM
    assert bench.out("motor_command")[0] == p.translation_frequency_hz


def test_alignment_strokes_the_shaft_slowly_out_and_quickly_back():
    """ALIGN at O, motor off: the shaft (theta + phi_hat) pointing from the COM to the
    goal (eq. 14, which the test plays), then turned towards the error at
    alignment_rate_rad_s, held, and put back at once; MOVE_TO_GOAL once the settled
    psi_hat is within eps_psi."""
    p = ControllerParams()
    goal = (0.02, 0.5, 1.0)
    bench = Bench(p, goal=goal)
    r_hat, phi_hat = 0.0005, 0.3
    towards_goal = position_law_theta(r_hat, phi_hat, goal[0], goal[1])
    aim = phi_hat + towards_goal  # the goal's direction from the COM, not quite phi_g
    assert abs(aim - goal[1]) > 0.005

    def shaft():
        return bench.out("theta")[0] + phi_hat

    def feed(psi, seconds):
        for _ in range(round(seconds / p.period_s)):
            bench.set(r=r_hat, phi=phi_hat, psi=psi, theta=towards_goal)
            bench.advance(p.period_s)

    def feed_until(psi, condition):
        end = bench.context.get_time() + 5.0
        while not condition():
            assert bench.context.get_time() < end
            feed(psi, p.period_s)

    psi = goal[2] - 0.1  # within the alignment's range: no rotation
    feed_until(psi, lambda: bench.phase == Phase.ALIGN)
    feed_until(psi, lambda: shaft() - aim > 1e-9)  # aimed, then turning
    assert bench.out("motor_command")[0] == 0.0
    assert bench.out("steering_deadband")[0] == 0.0
    turned = shaft() - aim
    feed(psi, 0.1)
    assert shaft() - aim == pytest.approx(  # to one sample of the ramp
        turned + p.alignment_rate_rad_s * 0.1, abs=p.alignment_rate_rad_s * p.period_s)
    feed_until(psi, lambda: shaft() - aim == pytest.approx(0.1))  # the whole error
    feed(psi, 0.1)
    assert shaft() - aim == pytest.approx(0.1)  # and no further while held
    psi = goal[2] - 0.005  # the object turned with the shaft
    feed_until(psi, lambda: shaft() == pytest.approx(aim))  # straight back
    assert bench.phase == Phase.ALIGN and bench.out("motor_command")[0] == 0.0
    feed_until(psi, lambda: bench.phase == Phase.MOVE_TO_GOAL)  # within eps_psi now
    feed_until(psi, lambda: bench.out("motor_command")[0] > 0.0)
    assert bench.out("motor_command")[0] == p.translation_frequency_hz


def test_the_position_controller_steers_from_the_mean_of_its_window():
    """With a window of 4 samples the direction to the target is taken from the mean of
    the last four COM estimates, relative to the current phi_hat."""
    period = 0.01
    system = PositionController(period, 4)
    simulator = Simulator(system)
    context = simulator.get_mutable_context()
    system.GetInputPort("position_target").FixValue(context, [0.01, 0.0])
    for y in (0.001, -0.001, 0.001):  # x = 0, y alternating: a noisy estimate
        system.GetInputPort("estimated_state").FixValue(context, [abs(y), math.copysign(
            math.pi / 2, y), 0.0])
        simulator.AdvanceTo(context.get_time() + period)
    system.GetInputPort("estimated_state").FixValue(context, [0.001, -math.pi / 2, 0.0])
    # Mean of (0, 1), (0, -1), (0, 1), (0, -1) mm is O: straight along +x, so theta is
    # +pi/2 relative to the current r-hat at -pi/2.
    assert system.GetOutputPort("theta").Eval(context)[0] == pytest.approx(math.pi / 2)
    # A single estimate steers from itself (eq. 14).
    assert position_law_theta(0.001, -math.pi / 2, 0.01, 0.0) != pytest.approx(math.pi / 2)


def test_the_way_out_ends_once_the_object_has_passed_the_goal_within_the_hold_radius():
    """With the shaft held (within 2 mm of the goal) along +x, the object 1.5 mm beyond
    the goal along x ends MOVE_TO_GOAL; 1.5 mm short of it does not."""
    p = ControllerParams(fine_alignment=False)
    goal = (0.02, 0.0, 0.0)
    for x, done in ((goal[0] + 0.0015, True), (goal[0] - 0.0015, False)):
        bench = Bench(p, goal=goal)
        bench.system.GetInputPort("steering_angle_measured").FixValue(bench.context, [0.0])
        bench.set(r=0.0005, phi=0.0, psi=0.0, theta=0.0)
        bench.until(lambda: bench.phase == Phase.MOVE_TO_GOAL
                    and bench.out("motor_command")[0] > 0.0)
        bench.set(r=x, phi=0.0, psi=0.0, theta=0.0)
        bench.advance(2 * p.period_s)
        assert (bench.phase == Phase.DONE) == done


def test_the_position_estimate_is_the_window_s_line_fit_at_the_current_sample():
    """A COM moving at constant velocity: position_estimate is where it is now, not the
    window mean's half a window behind; a noisy still one: the least-squares line's value
    at the current sample (numpy.polyfit as the reference)."""
    period, window = 0.01, 6
    system = PositionController(period, window)
    simulator = Simulator(system)
    context = simulator.get_mutable_context()
    system.GetInputPort("position_target").FixValue(context, [0.0, 0.0])
    estimate = system.GetOutputPort("position_estimate")

    samples = [0]

    def feed(x, y):
        """The estimate (x, y) [m], sampled at the next period's tick."""
        system.GetInputPort("estimated_state").FixValue(
            context, [math.hypot(x, y), math.atan2(y, x), 0.0])

    def tick():
        samples[0] += 1
        simulator.AdvanceTo(samples[0] * period)  # whole periods: no float drift

    for k in range(10):  # 5 mm/s along x from 2 mm, 0.05 mm per sample
        feed(0.002 + 0.00005 * k, 0.001)
        if k < 9:
            tick()
    assert list(estimate.Eval(context)) == pytest.approx([0.002 + 0.00045, 0.001], abs=1e-12)
    rng = np.random.default_rng(3)
    xs, ys = 0.003 + 5e-4 * rng.standard_normal((2, window))
    for x, y in zip(xs[:-1], ys[:-1]):
        feed(x, y)
        tick()
    feed(xs[-1], ys[-1])
    k = np.arange(window)
    expected = [np.polyval(np.polyfit(k, v, 1), k[-1]) for v in (xs, ys)]
    assert list(estimate.Eval(context)) == pytest.approx(expected, abs=1e-12)
