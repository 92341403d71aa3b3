"""The steering shaft turning with the motor off drags the object through the contact
patch's torsional friction (the coupling behind the supervisor's fine alignment):

- turned slowly, the object sticks to the patch and turns with the shaft;
- slewed quickly, the patch slips: the object feels at most the static torsion
  mu_s F_0 rho, so its spin stays below beta_s t (beta = mu F_0 rho / I_O) while the
  shaft moves (for a time T), and it then coasts to rest at beta_k: its turn is at most
  beta_s T^2 / 2 + (beta_s T)^2 / (2 beta_k).

examples/shaft_slew_drag.py prints the turns themselves.
"""

import dataclasses as dc
import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from vfm_drake.config import InitialState, load_scenario
from vfm_drake.config.objects import thin_object_from_params
from vfm_drake.station import make_simulation_station

R_M = 0.0005  # the COM 0.5 mm from O, as after Algorithm 1's return to O
GRAVITY = 9.81


def _turn(object_name, fidelity, times, alphas, seconds):
    """Runs the station with the motor off and the shaft commanded along (times [s],
    alphas [rad]); returns (log times, psi [rad], measured shaft angle [rad], scenario)."""
    scenario = load_scenario()
    scenario.object = dc.replace(scenario.object, name=object_name)
    scenario.simulation = dc.replace(scenario.simulation, fidelity=fidelity)
    scenario.initial_state = InitialState(r_m=R_M)
    builder = DiagramBuilder()
    station = builder.AddSystem(make_simulation_station(scenario))
    command = builder.AddSystem(TrajectorySource(
        PiecewisePolynomial.FirstOrderHold(times, np.array([alphas]))))
    builder.Connect(command.get_output_port(), station.GetInputPort("steering_angle_command"))
    motor = builder.AddSystem(ConstantVectorSource([0.0, 1.0, 0.1]))
    builder.Connect(motor.get_output_port(), station.GetInputPort("motor_command"))
    state_log = LogVectorOutput(station.GetOutputPort("object_state"), builder, 0.001)
    shaft_log = LogVectorOutput(station.GetOutputPort("steering_angle_measured"), builder,
                                0.001)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(seconds)
    context = simulator.get_context()
    states = state_log.FindLog(context)
    return (states.sample_times(), states.data()[2], shaft_log.FindLog(context).data()[0],
            scenario)


@pytest.mark.parametrize("object_name", ["disk", "rectangle"])
def test_a_slow_shaft_turn_turns_the_object_with_it(object_name):
    turn, rate = math.radians(10.0), 0.3
    ramp_end = 0.1 + turn / rate
    _, psi, shaft, _ = _turn(object_name, "averaged", [0.0, 0.1, ramp_end, ramp_end + 1.0],
                             [0.0, 0.0, turn, turn], ramp_end + 1.0)
    assert shaft[-1] == pytest.approx(turn, abs=math.radians(0.3))  # encoder: 0.13 deg
    assert psi[-1] == pytest.approx(shaft[-1], rel=0.05)


@pytest.mark.parametrize("object_name, fidelity", [("disk", "averaged"), ("disk", "cycle"),
                                                   ("rectangle", "averaged")])
def test_a_fast_slew_turns_the_object_at_most_by_the_kinetic_torsion(object_name, fidelity):
    t, psi, shaft, scenario = _turn(object_name, fidelity, [0.0, 0.05, 3.0],
                                    [0.0, math.pi, math.pi], 3.0)
    # The slew: from the shaft's first move until it has settled within half a degree
    # of where it is when the object's coast ends (the position loop then creeps a count
    # at a time, and the stuck object creeps with it).
    coast_end = int(np.argmax(psi))
    start = np.nonzero(shaft > 0.0)[0][0]
    away = np.nonzero(np.abs(shaft[:coast_end] - shaft[coast_end]) > math.radians(0.5))[0]
    slew_time = t[away[-1] + 1] - t[start - 1]
    thin_object = thin_object_from_params(scenario.object)
    contact = scenario.contact
    weight = thin_object.mass_kg * GRAVITY
    load = contact.grip_force_n + weight * (1.0 + R_M / contact.finger_radius_m)  # eq. 6, 7
    rho = 2.0 / 3.0 * contact.contact_patch_radius_m  # a uniform disc patch
    inertia_o = thin_object.rotational_inertia_kg_m2 + thin_object.mass_kg * R_M ** 2
    beta_s, beta_k = (mu * load * rho / inertia_o
                      for mu in (contact.static_friction, contact.kinetic_friction))
    turned = float(psi[coast_end])
    bound = 0.5 * beta_s * slew_time ** 2 * (1.0 + beta_s / beta_k)
    assert 0.0 < turned <= bound
    assert turned < 0.5 * math.pi  # it slips: the object keeps well behind the shaft
