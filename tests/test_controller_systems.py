"""PositionController (eq. 14) and Algorithm1Supervisor alone, with fixed inputs."""

import math

import pytest
from pydrake.systems.analysis import Simulator

from vfm_drake.scenario import ControllerParams
from vfm_drake.systems.algorithm1_supervisor import Algorithm1Supervisor, Failure, Phase
from vfm_drake.systems.position_controller import PositionController, position_law_theta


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

    def out(self, name):
        return self.system.GetOutputPort(name).Eval(self.context)

    @property
    def phase(self):
        return Phase(int(self.out("phase")[0]))


def test_algorithm_1_runs_its_phases_in_order():
    p = ControllerParams()
    goal = (0.02, 0.5, 1.0)
    bench = Bench(p, goal)
    bench.advance(p.phase_pause_s + 0.05)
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
    bench.advance(p.phase_pause_s)
    assert bench.out("motor_command")[0] == p.rotation_frequency_hz
    # At r_c: the kick, the short way to psi_g = 1 rad from psi = 0 (positive).
    bench.set(r=p.cyclic_radius_m, phi=0.0, psi=0.0, theta=math.pi)
    bench.advance(0.05 + p.phase_pause_s)
    assert bench.phase == Phase.KICK
    assert bench.out("theta")[0] == pytest.approx(p.kick_angle_rad)
    assert bench.out("motor_command")[0] == p.rotation_frequency_hz
    bench.advance(p.kick_duration_s + 0.05)
    # Rotation at theta = pi until |psi - psi_g| < eps_psi.
    bench.advance(p.phase_pause_s)
    assert bench.phase == Phase.ROTATE and bench.out("theta")[0] == pytest.approx(math.pi)
    assert bench.out("motor_command")[0] == p.rotation_frequency_hz
    bench.set(r=p.cyclic_radius_m, phi=0.3, psi=goal[2] + 0.5 * p.orientation_tolerance_rad,
              theta=math.pi)
    bench.advance(0.05)
    assert bench.phase == Phase.RETURN_TO_COM and bench.out("motor_command")[0] == 0.0
    bench.advance(p.phase_pause_s)
    assert bench.out("motor_command")[1] == p.duty_cycle
    # Back at O, then to the goal by eq. 14, then stop.
    bench.set(r=0.0005, phi=0.3, psi=goal[2], theta=math.pi)
    bench.advance(0.05)
    assert bench.phase == Phase.MOVE_TO_GOAL
    assert list(bench.out("position_target")) == pytest.approx(goal[:2])
    bench.set(r=0.0005, phi=0.3, psi=goal[2], theta=0.4)
    bench.advance(p.phase_pause_s)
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
    bench.advance(p.phase_pause_s + 0.05)
    bench.set(r=p.cyclic_radius_m, phi=0.0, psi=psi, theta=math.pi)
    bench.advance(p.phase_pause_s + 0.1)
    assert bench.phase == Phase.KICK
    assert bench.out("theta")[0] == pytest.approx(sign * p.kick_angle_rad)


def test_already_oriented_skips_the_rotation():
    p = ControllerParams()
    bench = Bench(p, goal=(0.02, 0.5, 1.0))
    bench.set(r=0.0005, phi=0.0, psi=1.0 + 0.5 * p.orientation_tolerance_rad, theta=math.pi)
    bench.advance(p.phase_pause_s + 0.05)
    assert bench.phase == Phase.MOVE_TO_GOAL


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
    """steering_hold: within 2 mm of O while steering relative to r-hat, within 2 mm of
    the goal while steering to it, and whenever the motor is off."""
    p = ControllerParams()
    bench = Bench(p, goal=(0.02, 0.5, 1.0))
    assert bench.out("steering_hold")[0] == 1.0  # the first pause
    bench.advance(p.phase_pause_s + 0.05)
    assert bench.out("steering_hold")[0] == 0.0  # moving to O from 20 mm
    bench.set(r=0.0015, phi=0.0, psi=0.0, theta=math.pi)
    bench.advance(0.05)
    assert bench.phase == Phase.MOVE_TO_COM and bench.out("steering_hold")[0] == 1.0
