"""Reading values at every step without evaluating ports (systems.state_view): the views of
a context's state follow the ports through a simulation, and the supervisor's update, which
reuses the record it packed at its previous tick and writes only the outputs that changed,
gives what unpacking its state afresh and writing every output gives."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource
from supervisor_bench import Bench

from vfm_drake.config import load_scenario
from vfm_drake.control.phases import Phase
from vfm_drake.station import make_simulation_station

OUTPUTS = ("steering_aim", "steering_deadband", "motor_command", "phase", "failure")


def test_the_object_state_view_follows_the_port_through_a_simulation():
    scenario = load_scenario()
    scenario.simulation.fidelity = "averaged"
    builder = DiagramBuilder()
    station = builder.AddSystem(make_simulation_station(scenario))
    for name, value in (("motor_command", [240.0, 1.0, 0.1]), ("steering_angle_command", [0.0])):
        source = builder.AddSystem(ConstantVectorSource(value))
        builder.Connect(source.get_output_port(), station.GetInputPort(name))
    simulator = Simulator(builder.Build())
    root = simulator.get_context()
    dynamics = station.GetSubsystemByName("vfm_dynamics")
    view = dynamics.object_state_view(dynamics.GetMyContextFromRoot(root))
    port, context = station.GetOutputPort("object_state"), station.GetMyContextFromRoot(root)
    start = view.copy()
    for k in range(1, 60):
        simulator.AdvanceTo(0.005 * k)
        np.testing.assert_array_equal(view, port.Eval(context))
    assert view[0] > start[0] + 1e-4  # it drifted: the view saw the updates
    with pytest.raises(ValueError):
        view[0] = 0.0  # read-only


def _estimates(seconds, period_s):
    """A noisy estimate's path (r [m], phi, psi [rad]) in from 20 mm to O, out to the cyclic
    radius and round, the orientation turning: one a period."""
    rng = np.random.default_rng(3)
    for k in range(int(seconds / period_s)):
        t = k * period_s
        r = max(0.0, 0.02 - 0.004 * t) if t < 6.0 else min(0.012, 0.003 * (t - 6.0))
        yield (r + 2e-4 * rng.standard_normal(), 0.3 * t + 0.01 * rng.standard_normal(),
               4.0 + 0.15 * t + 0.005 * rng.standard_normal())


def test_the_supervisor_s_reused_record_gives_the_same_updates_as_unpacking_afresh():
    reused, afresh = Bench(), Bench()
    phases = set()
    for r, phi, psi in _estimates(14.0, reused.params.period_s):
        for bench in (reused, afresh):
            bench.set(r=r, phi=phi, psi=psi, psidot=0.15)
            bench.shaft(phi + math.pi)
        afresh.system._record.forget()  # each update unpacks its state and writes all
        for bench in (reused, afresh):
            bench.advance(bench.params.period_s)
        for name in OUTPUTS:
            np.testing.assert_array_equal(reused.out(name), afresh.out(name))
        phases.add(reused.phase)
        view = reused.system.phase_view(reused.context)
        assert view[0] == reused.out("phase")[0]
    assert {Phase.MOVE_TO_COM, Phase.INITIATE_CIRCLE, Phase.KICK} <= phases


def test_a_supervisor_state_set_in_its_context_is_where_its_next_update_starts():
    """A context's state restored from an earlier one (a checkpoint) is what the next
    update starts from, not the record the supervisor kept from its latest tick."""
    bench = Bench()
    period = bench.params.period_s
    bench.set(r=0.0005, phi=0.0, psi=4.0)  # at O, far from psi_g: the rotation comes next
    bench.advance(period)
    checkpoint = bench.context.Clone()
    expected = []
    for _ in range(3):
        bench.advance(period)
        expected.append({name: bench.out(name).copy() for name in OUTPUTS})
    bench.until(lambda: bench.phase == Phase.INITIATE_CIRCLE and bench.motor > 0.0)
    bench.context.SetTimeStateAndParametersFrom(checkpoint)
    bench.simulator.Initialize()
    for outputs in expected:
        bench.advance(period)
        for name in OUTPUTS:
            np.testing.assert_array_equal(bench.out(name), outputs[name])
