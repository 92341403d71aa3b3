"""The supervisor's own steering sampler (control/supervisor_steering.py) with a LeadLimit
commands the shaft exactly as a separate SteeringFrame fed by the supervisor's aim and
deadband would, through a closed-loop trial's phases."""

import dataclasses as dc
import math

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from vfm_drake.config import load_scenario
from vfm_drake.config.cyclic_radius import resolve_cyclic_radius, shaft_drift_speed
from vfm_drake.control.controller import make_controller
from vfm_drake.control.phases import Phase
from vfm_drake.control.steering_frame import SteeringFrame
from vfm_drake.estimation import add_pose_estimator
from vfm_drake.station import make_station
from vfm_drake.trial import shaft_towards_contact

GOAL = (0.015, math.radians(60.0), math.radians(45.0))  # the Quick start's


def _closed_loop_with_a_separate_steering_frame():
    scenario = resolve_cyclic_radius(load_scenario())
    scenario.simulation.fidelity = "averaged"
    scenario = dc.replace(scenario, initial_state=shaft_towards_contact(scenario.initial_state))
    builder = DiagramBuilder()
    station = builder.AddNamedSystem("station", make_station(scenario))
    estimator = add_pose_estimator(builder, station, scenario)
    controller = make_controller(builder, station=station, estimator=estimator,
                                 params=scenario.controller, goal=GOAL, camera=scenario.camera,
                                 erm=scenario.erm, drift_speed=shaft_drift_speed(scenario))
    params, supervisor = scenario.controller, controller.supervisor
    frame = builder.AddSystem(SteeringFrame(params.steering_period_s,
                                            params.steering_max_lead_rad))
    builder.Connect(supervisor.GetOutputPort("steering_aim"), frame.GetInputPort("steering_aim"))
    builder.Connect(supervisor.GetOutputPort("steering_deadband"),
                    frame.GetInputPort("deadband"))
    builder.Connect(station.GetOutputPort("steering_angle_measured"),
                    frame.GetInputPort("steering_angle_measured"))
    return builder.Build(), controller, frame, params


def test_the_supervisor_s_sampler_commands_what_a_separate_steering_frame_does():
    diagram, controller, frame, params = _closed_loop_with_a_separate_steering_frame()
    simulator = Simulator(diagram)
    root = simulator.get_mutable_context()
    merged = controller.steering_angle_command
    separate = frame.GetOutputPort("steering_angle_command")
    phase = controller.supervisor.GetOutputPort("phase")
    merged_context = merged.get_system().GetMyContextFromRoot(root)
    separate_context = frame.GetMyContextFromRoot(root)
    supervisor_context = controller.supervisor.GetMyContextFromRoot(root)
    phases, commands = set(), []
    simulator.Initialize()
    step = 0.5 * params.steering_period_s  # at and between the samples
    while root.get_time() < 40.0:
        simulator.AdvanceTo(root.get_time() + step)
        command = merged.Eval(merged_context)[0]
        assert command == separate.Eval(separate_context)[0]  # bit for bit
        commands.append(command)
        phases.add(Phase(int(phase.Eval(supervisor_context)[0])))
        if Phase.DONE in phases:
            break
    # The trial went through every phase of Algorithm 1, the shaft moving and held.
    assert {Phase.MOVE_TO_COM, Phase.INITIATE_CIRCLE, Phase.KICK, Phase.ROTATE,
            Phase.RETURN_TO_COM, Phase.ALIGN, Phase.MOVE_TO_GOAL, Phase.DONE} <= phases
    assert np.ptp(commands) > math.pi
