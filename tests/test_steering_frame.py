"""SteeringFrame alone: the shaft command follows the absolute aim, continuous across its
wraps, held when asked, and leads the measured shaft by at most max_lead."""

import math
import random

import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from vfm_drake.config import SteeringParams
from vfm_drake.control.steering_frame import SteeringFrame
from vfm_drake.systems.steering_actuator import SteeringActuator

PERIOD = 0.01


class Bench:
    def __init__(self, shaft=0.0):
        self.system = SteeringFrame(PERIOD)
        self.simulator = Simulator(self.system)
        self.context = self.simulator.get_mutable_context()
        self.system.GetInputPort("steering_angle_measured").FixValue(self.context, [shaft])

    def step(self, aim, deadband=None):
        """One period with these inputs (the first call initialises from the shaft)."""
        self.system.GetInputPort("steering_aim").FixValue(self.context, [aim])
        if deadband is not None:
            self.system.GetInputPort("deadband").FixValue(self.context, [deadband])
        self.simulator.AdvanceTo(self.context.get_time() + PERIOD)
        return self.system.GetOutputPort("steering_angle_command").Eval(self.context)[0]


def test_the_command_is_the_aim_on_the_shaft_s_branch():
    """A shaft two turns round gets the aim two turns round, not a two-turn slew back."""
    bench = Bench(shaft=4 * math.pi + 0.1)
    assert bench.step(0.2 - math.pi) == pytest.approx(4 * math.pi + 0.2 - math.pi)


def test_the_command_stays_continuous_when_the_aim_wraps():
    bench = Bench()
    commands = [bench.step(aim) for aim in (3.0, 3.1, -3.1, -3.0)]
    assert commands[2] == pytest.approx(2 * math.pi - 3.1)
    assert max(abs(b - a) for a, b in zip(commands, commands[1:])) < 0.3


def test_an_infinite_deadband_holds_the_shaft():
    bench = Bench()
    first = bench.step(0.5, deadband=0.0)
    assert bench.step(0.9, deadband=math.inf) == pytest.approx(first)
    assert bench.step(1.9, deadband=math.inf) == pytest.approx(first)
    assert bench.step(1.9, deadband=0.0) == pytest.approx(1.9)


def test_the_shaft_moves_only_when_the_aim_leaves_the_deadband():
    bench = Bench()
    first = bench.step(0.5, deadband=0.2)
    assert first == pytest.approx(0.5)
    assert bench.step(0.65, deadband=0.2) == pytest.approx(0.5)
    assert bench.step(0.35, deadband=0.2) == pytest.approx(0.5)
    assert bench.step(0.75, deadband=0.2) == pytest.approx(0.75)
    # Across the aim's wrap the deadband is measured on the command's branch.
    bench = Bench(shaft=math.pi - 0.05)
    assert bench.step(math.pi - 0.05, deadband=0.2) == pytest.approx(math.pi - 0.05)
    assert bench.step(-math.pi + 0.05, deadband=0.2) == pytest.approx(math.pi - 0.05)


def test_the_command_leads_the_measured_shaft_by_at_most_max_lead():
    frame = SteeringFrame(PERIOD, max_lead_rad=0.3)
    simulator = Simulator(frame)
    context = simulator.get_mutable_context()
    frame.GetInputPort("steering_angle_measured").FixValue(context, [0.0])
    frame.GetInputPort("steering_aim").FixValue(context, [2.0])
    simulator.AdvanceTo(PERIOD)
    command = frame.GetOutputPort("steering_angle_command")
    assert command.Eval(context)[0] == pytest.approx(0.3)
    frame.GetInputPort("steering_angle_measured").FixValue(context, [1.9])
    assert command.Eval(context)[0] == pytest.approx(2.0)  # within the lead: alpha itself
    frame.GetInputPort("steering_angle_measured").FixValue(context, [2.5])
    assert command.Eval(context)[0] == pytest.approx(2.2)  # and the other way


def _slew(max_lead_rad, seconds=2.0):
    """The shaft under the firmware's loop (SteeringActuator) told by a SteeringFrame to
    turn by pi from rest; returns (time [s] to come within 1 degree, error [rad] at the
    end)."""
    builder = DiagramBuilder()
    frame = builder.AddSystem(SteeringFrame(PERIOD, max_lead_rad))
    shaft = builder.AddSystem(SteeringActuator(SteeringParams(), 0.0))
    builder.Connect(frame.GetOutputPort("steering_angle_command"),
                    shaft.GetInputPort("steering_angle_command"))
    builder.Connect(shaft.GetOutputPort("steering_angle_measured"),
                    frame.GetInputPort("steering_angle_measured"))
    builder.ExportInput(frame.GetInputPort("steering_aim"), "steering_aim")
    builder.ExportOutput(shaft.GetOutputPort("steering_angle_measured"), "measured")
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    diagram.GetInputPort("steering_aim").FixValue(context, [math.pi])
    arrived = None
    while context.get_time() < seconds:
        simulator.AdvanceTo(context.get_time() + 0.005)
        error = math.pi - diagram.GetOutputPort("measured").Eval(context)[0]
        if arrived is None and abs(error) < math.radians(1.0):
            arrived = context.get_time()
    return arrived, error


def test_a_lead_limited_slew_is_as_fast_and_winds_the_firmware_loop_up_less():
    """A command pi ahead winds the firmware's integral term up by the integral of the
    error, about (pi / 2) T over a slew of T, while the shaft slews at full speed anyway;
    the shaft then sits off the command and creeps back. Led by at most 20 degrees, it
    arrives about as soon, and the error integral, 20 degrees times T, is some 4.5 times
    smaller: so is the offset after the slew."""
    unlimited_s, unlimited_error = _slew(math.inf)
    limited_s, limited_error = _slew(math.radians(20.0))
    assert limited_s <= 1.1 * unlimited_s
    assert abs(unlimited_error) > math.radians(1.0)  # wound up: still off after 2 s
    assert abs(limited_error) < abs(unlimited_error) / 3.0


def test_the_lead_limit_is_measured_plus_the_clamped_lead_exactly():
    """The command is measured + clamp(alpha - measured, -max_lead, max_lead) to the last
    bit (Drake's primitives compute it in the same operations), on any branch and either
    side of the limit."""
    lead = math.radians(20.0)
    frame = SteeringFrame(PERIOD, max_lead_rad=lead)
    context = frame.CreateDefaultContext()
    rng = random.Random(5)
    for _ in range(200):
        measured, alpha = rng.uniform(-20.0, 20.0), rng.uniform(-20.0, 20.0)
        if rng.random() < 0.5:
            alpha = measured + rng.uniform(-1.5 * lead, 1.5 * lead)
        frame.GetInputPort("steering_angle_measured").FixValue(context, [measured])
        frame.GetSubsystemByName("aim_branch").GetMyMutableContextFromRoot(
            context).SetDiscreteState([alpha])
        command = frame.GetOutputPort("steering_angle_command").Eval(context)[0]
        assert command == measured + min(lead, max(-lead, alpha - measured))
