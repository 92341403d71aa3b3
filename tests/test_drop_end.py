"""A fused station's drop ends an open-loop run in the dynamics' own update
(FusedVfmDynamics.end_on_drop, armed by trial.RunMonitor) where and when a simulator
monitor testing the drop after every step ends it: the reference written out here. The
ruler driven across its width drops after about 0.3 s."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from vfm_drake.config import load_scenario
from vfm_drake.config.objects import thin_object_from_params
from vfm_drake.experiments.open_loop import simulate_open_loop
from vfm_drake.physics.workspace import object_has_contact
from vfm_drake.station import make_simulation_station
from vfm_drake.trial import RunMonitor, advance

SECONDS = 2.0
COMMAND = (240.0, 1.0, 0.1)


def ruler_across(fidelity, kernels="compiled"):
    scenario = load_scenario()
    scenario.object.name = "ruler"
    scenario.simulation.fidelity = fidelity
    scenario.simulation.kernels = kernels
    scenario.initial_state.shaft_angle_rad = math.pi / 2
    return scenario


def monitored_run(scenario):
    """(times, states, end time) of the run with the drop tested after every step."""
    builder = DiagramBuilder()
    station = builder.AddSystem(make_simulation_station(scenario))
    for name, value in (("motor_command", COMMAND), ("steering_angle_command", [math.pi / 2])):
        source = builder.AddSystem(ConstantVectorSource(list(value)))
        builder.Connect(source.get_output_port(), station.GetInputPort(name))
    logger = LogVectorOutput(station.GetOutputPort("object_state"), builder, 0.01)
    simulator = Simulator(builder.Build())
    context = station.GetMyContextFromRoot(simulator.get_context())
    outline = thin_object_from_params(scenario.object)

    def monitor(root_context):
        if not object_has_contact(outline, station.GetOutputPort("object_state").Eval(context)):
            return EventStatus.ReachedTermination(station, "object dropped")
        return EventStatus.Succeeded()

    simulator.set_monitor(monitor)
    advance(simulator, SECONDS, chunk_s=SECONDS / 50)
    log = logger.FindLog(simulator.get_context())
    return log.sample_times(), log.data().T, simulator.get_context().get_time()


@pytest.mark.parametrize("fidelity", ["cycle", "averaged"])
@pytest.mark.parametrize("kernels", ["compiled", "python"])
def test_the_dynamics_end_a_drop_where_a_monitor_would(fidelity, kernels):
    scenario = ruler_across(fidelity, kernels)
    times, states, end = monitored_run(scenario)
    result = simulate_open_loop(scenario=scenario, frequency_hz=COMMAND[0], seconds=SECONDS,
                                alpha_rad=math.pi / 2, log_period_s=0.01)
    assert result.dropped and end < SECONDS
    assert result.sim_seconds == end
    np.testing.assert_array_equal(result.times, times)
    np.testing.assert_array_equal(result.states, states)


def test_without_a_supervisor_the_run_monitor_arms_the_dynamics_and_installs_no_monitor():
    scenario = ruler_across("averaged")
    station = make_simulation_station(scenario)
    simulator = Simulator(station)
    RunMonitor(simulator, station=station, thin_object=thin_object_from_params(scenario.object))
    dynamics = station.GetSubsystemByName("vfm_dynamics")
    # FusedVfmDynamics' one numeric parameter: 1 where the run ends at a drop.
    assert dynamics.GetMyContextFromRoot(simulator.get_context()).get_numeric_parameter(
        0).GetAtIndex(0) == 1.0
    assert simulator.get_monitor() is None
