"""A closed-loop run ends where and when a simulator monitor testing the drop and the phase
after every step ends it (the reference written out here), though trial.RunMonitor is
installed only by the update that makes the end: the supervisor entering DONE or FAILED,
or the fused dynamics' block that leaves the outline."""

import dataclasses as dc
import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus
from pydrake.systems.primitives import LogVectorOutput

from vfm_drake.config import InitialState, load_scenario
from vfm_drake.config.cyclic_radius import resolve_cyclic_radius
from vfm_drake.config.objects import thin_object_from_params
from vfm_drake.control.controller import make_controller
from vfm_drake.control.phases import Phase
from vfm_drake.estimation import add_pose_estimator
from vfm_drake.physics.workspace import object_has_contact
from vfm_drake.station import make_simulation_station
from vfm_drake.trial import RunMonitor

# (object, start, goal, timeout [s]): the Quick start to DONE, its timeout to FAILED, and
# the ruler sent across its width, out of its outline, to a drop.
RUNS = {
    "done": ("disk", (0.01, math.radians(-30.0), 0.0),
             (0.015, math.radians(60.0), math.radians(45.0)), 120.0),
    "failed": ("disk", (0.01, math.radians(-30.0), 0.0),
               (0.015, math.radians(60.0), math.radians(45.0)), 3.0),
    "dropped": ("ruler", (0.0, 0.0, 0.0), (0.05, math.pi / 2, 0.0), 30.0),
}


def closed_loop(name: str, kernels: str, armed: bool):
    """The run ``name`` of RUNS (averaged model): with trial.RunMonitor (``armed``) or
    the reference monitor, called after every step; its logs at 10 ms, its end time and
    the end's system and message."""
    obj, start, goal, timeout = RUNS[name]
    scenario = load_scenario()
    scenario.object.name = obj
    scenario.simulation = dc.replace(scenario.simulation, fidelity="averaged", kernels=kernels)
    scenario.controller = dc.replace(scenario.controller, timeout_s=timeout)
    scenario = resolve_cyclic_radius(scenario)
    scenario.initial_state = InitialState(r_m=start[0], phi_rad=start[1], psi_rad=start[2],
                                          shaft_angle_rad=start[1] + math.pi)
    builder = DiagramBuilder()
    station = builder.AddSystem(make_simulation_station(scenario))
    estimator = add_pose_estimator(builder, station, scenario)
    supervisor = make_controller(builder, station=station, estimator=estimator,
                                 params=scenario.controller, goal=goal, camera=scenario.camera,
                                 erm=scenario.erm, kernels=kernels).supervisor
    logs = [LogVectorOutput(port, builder, 0.01) for port in (
        station.GetOutputPort("object_state"), supervisor.GetOutputPort("phase"))]
    simulator = Simulator(builder.Build())
    root = simulator.get_context()
    outline = thin_object_from_params(scenario.object)
    if armed:
        RunMonitor(simulator, station=station, supervisor=supervisor, thin_object=outline)
        assert simulator.get_monitor() is None  # until the end is made
    else:
        station_context = station.GetMyContextFromRoot(root)
        supervisor_context = supervisor.GetMyContextFromRoot(root)

        def monitor(root_context):
            state = station.GetOutputPort("object_state").Eval(station_context)
            if not object_has_contact(outline, state):
                return EventStatus.ReachedTermination(station, "object dropped")
            phase = supervisor.GetOutputPort("phase").Eval(supervisor_context)[0]
            if phase >= Phase.DONE:
                return EventStatus.ReachedTermination(supervisor, Phase(int(phase)).name)
            return EventStatus.Succeeded()

        simulator.set_monitor(monitor)
    simulator.Initialize()
    status = simulator.AdvanceTo(timeout + 1.0)
    return ([log.FindLog(root).data() for log in logs], root.get_time(),
            status.reason(), status.message())


@pytest.mark.parametrize("kernels", ["compiled", "python"])
@pytest.mark.parametrize("name", RUNS)
def test_the_armed_monitor_ends_the_run_where_one_called_every_step_does(name, kernels):
    (logs, end, reason, message), (ref_logs, ref_end, ref_reason, ref_message) = (
        closed_loop(name, kernels, armed) for armed in (True, False))
    assert end == ref_end and end < RUNS[name][3] + 1.0
    assert reason == ref_reason == reason.kReachedTerminationCondition
    assert message == ref_message
    for log, ref in zip(logs, ref_logs):
        np.testing.assert_array_equal(log, ref)
    final_phase = Phase(int(logs[1][0, -1]))
    assert {"done": final_phase == Phase.DONE, "failed": final_phase == Phase.FAILED,
            "dropped": message == "object dropped"}[name]
