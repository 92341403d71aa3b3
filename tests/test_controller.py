"""make_controller against the simulation station: the contract the trial runner uses."""

import dataclasses as dc
import math

import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from vfm_drake.config import InitialState
from vfm_drake.config.cyclic_radius import resolve_cyclic_radius
from vfm_drake.control.controller import make_controller
from vfm_drake.control.phases import Failure, Phase
from vfm_drake.estimation import add_pose_estimator
from vfm_drake.physics.angles import wrap_to_pi
from vfm_drake.station import make_simulation_station


def test_the_controller_aims_the_shaft_from_the_com_at_o_first(scenario):
    """The COM 10 mm out, the shaft 140 degrees off: out of the first pause (the slew
    drags the object round O, and the shaft is aimed again) MOVE_TO_COM drives with the
    shaft's line from the COM passing within eps_r of O, give or take the window's noise
    (0.5 mm per axis per frame)."""
    scenario.simulation = dc.replace(scenario.simulation, fidelity="averaged")
    phi0 = math.radians(40.0)
    scenario.initial_state = InitialState(r_m=0.01, phi_rad=phi0, shaft_angle_rad=0.0)
    builder = DiagramBuilder()
    station = builder.AddSystem(make_simulation_station(scenario))
    estimator = add_pose_estimator(builder, station, scenario)
    controller = make_controller(builder, station=station, estimator=estimator,
                                 params=resolve_cyclic_radius(scenario).controller,
                                 goal=(0.015, 1.0, 0.5), camera=scenario.camera)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    supervisor_context = controller.supervisor.GetMyContextFromRoot(context)
    station_context = station.GetMyContextFromRoot(context)

    def motor_on():
        return station.GetInputPort("motor_command").Eval(station_context)[0] > 0.0

    while not motor_on():
        assert context.get_time() < 2.0
        simulator.AdvanceTo(context.get_time() + scenario.controller.period_s)
    assert controller.supervisor.GetOutputPort("phase").Eval(supervisor_context)[0] == (
        Phase.MOVE_TO_COM)
    assert controller.supervisor.GetOutputPort("failure").Eval(supervisor_context)[0] == (
        Failure.NONE)
    r, phi = station.GetOutputPort("object_state").Eval(station_context)[:2]
    shaft = station.GetOutputPort("steering_angle_measured").Eval(station_context)[0]
    miss = r * abs(math.sin(shaft - (phi + math.pi)))
    assert miss < scenario.controller.position_tolerance_m + 0.0005
    assert abs(wrap_to_pi(shaft - (phi + math.pi))) < 0.5 * math.pi  # towards O, not away
    assert shaft == pytest.approx(phi0 + math.pi - 2.0 * math.pi, abs=math.pi)  # short way


@pytest.mark.parametrize("kernels", ["compiled", "python"])
def test_the_supervisor_predicts_the_filter_s_estimate_bit_for_bit(scenario, kernels):
    """The supervisor reads the pose filter's estimate by predicting it from the filter's
    state under its own motor command (PoseFilter.predict_estimate, SupervisorInputs): at
    every step of the Quick start's first 12 s (the pauses, the translation to O and the
    rotation phases), what it predicts is exactly what the filter's ``estimate`` output
    gives, and the motor command it predicts under is the filter's ``motor_command``."""
    scenario = resolve_cyclic_radius(scenario)
    scenario.simulation = dc.replace(scenario.simulation, fidelity="averaged", kernels=kernels)
    scenario.initial_state = InitialState(r_m=0.01, phi_rad=math.radians(-30.0),
                                          shaft_angle_rad=math.radians(150.0))
    builder = DiagramBuilder()
    station = builder.AddSystem(make_simulation_station(scenario))
    estimator = add_pose_estimator(builder, station, scenario)
    controller = make_controller(builder, station=station, estimator=estimator,
                                 params=scenario.controller, camera=scenario.camera,
                                 goal=(0.015, math.radians(60.0), math.radians(45.0)),
                                 erm=scenario.erm, kernels=kernels)
    simulator = Simulator(builder.Build())
    root = simulator.get_mutable_context()
    pose_filter, supervisor = controller.pose_filter, controller.supervisor
    filter_context = pose_filter.GetMyContextFromRoot(root)
    supervisor_context = supervisor.GetMyContextFromRoot(root)
    motor = supervisor.GetOutputPort("motor_command")
    filter_state = supervisor.GetInputPort("filter_state")
    phases = set()
    simulator.Initialize()
    while root.get_time() < 12.0:
        simulator.AdvanceTo(root.get_time() + 0.004)  # between and at the ticks
        command = pose_filter.GetInputPort("motor_command").Eval(filter_context)
        assert list(command) == list(motor.Eval(supervisor_context))
        predicted = pose_filter.predict_estimate(filter_state.Eval(supervisor_context),
                                                 root.get_time(), command)
        wanted = pose_filter.GetOutputPort("estimate").Eval(filter_context).tolist()
        assert predicted == pytest.approx(wanted, abs=0.0, rel=0.0, nan_ok=True)
        phases.add(Phase(int(supervisor.GetOutputPort("phase").Eval(supervisor_context)[0])))
    assert {Phase.MOVE_TO_COM, Phase.INITIATE_CIRCLE} <= phases
