"""SteeringFrame alone: alpha = phi_hat + theta, continuous, and held when asked."""

import math

import pytest
from pydrake.systems.analysis import Simulator

from vfm_drake.systems.steering_frame import SteeringFrame

PERIOD = 0.01


class Bench:
    def __init__(self, shaft=0.0):
        self.system = SteeringFrame(PERIOD)
        self.simulator = Simulator(self.system)
        self.context = self.simulator.get_mutable_context()
        self.system.GetInputPort("steering_angle_measured").FixValue(self.context, [shaft])

    def step(self, r, phi, theta, deadband=None):
        """One period with these inputs (the first call initialises from the shaft)."""
        self.system.GetInputPort("estimated_state").FixValue(self.context, [r, phi, 0.0])
        self.system.GetInputPort("theta").FixValue(self.context, [theta])
        if deadband is not None:
            self.system.GetInputPort("deadband").FixValue(self.context, [deadband])
        self.simulator.AdvanceTo(self.context.get_time() + PERIOD)
        return self.system.GetOutputPort("steering_angle_command").Eval(self.context)[0]


def test_alpha_is_phi_plus_theta_on_the_shaft_s_branch():
    bench = Bench(shaft=4 * math.pi + 0.1)
    assert bench.step(0.01, 0.2, math.pi) == pytest.approx(4 * math.pi + 0.2 - math.pi)


def test_alpha_stays_continuous_when_phi_wraps():
    bench = Bench()
    alphas = [bench.step(0.01, phi, 0.0) for phi in (3.0, 3.1, -3.1, -3.0)]
    assert alphas[2] == pytest.approx(2 * math.pi - 3.1)
    assert max(abs(b - a) for a, b in zip(alphas, alphas[1:])) < 0.3


def test_an_infinite_deadband_holds_the_shaft():
    bench = Bench()
    first = bench.step(0.01, 0.5, 0.0, deadband=0.0)
    assert bench.step(0.01, 0.9, 0.0, deadband=math.inf) == pytest.approx(first)
    assert bench.step(0.01, 0.9, 1.0, deadband=math.inf) == pytest.approx(first)
    assert bench.step(0.01, 0.9, 1.0, deadband=0.0) == pytest.approx(1.9)


def test_the_shaft_moves_only_when_the_direction_leaves_the_deadband():
    bench = Bench()
    first = bench.step(0.01, 0.5, 0.0, deadband=0.2)
    assert first == pytest.approx(0.5)
    assert bench.step(0.01, 0.65, 0.0, deadband=0.2) == pytest.approx(0.5)
    assert bench.step(0.01, 0.35, 0.0, deadband=0.2) == pytest.approx(0.5)
    assert bench.step(0.01, 0.75, 0.0, deadband=0.2) == pytest.approx(0.75)
    # Across phi's wrap the deadband is measured on the command's branch.
    bench = Bench(shaft=math.pi - 0.05)
    assert bench.step(0.01, math.pi - 0.05, 0.0, deadband=0.2) == pytest.approx(math.pi - 0.05)
    assert bench.step(0.01, -math.pi + 0.05, 0.0, deadband=0.2) == pytest.approx(math.pi - 0.05)
