"""ALIGN's strokes on the simulated station: the fraction of a stroke the object keeps, as
ALIGN learns it, is what an independent single stroke of the physics gives, and strokes
sized by it take the object to psi_g rather than to the tolerance's edge.

The object rests with its COM 0.5 mm from O (as after the way back to O), the motor off.
The single stroke: the shaft ramped by 20 degrees at alignment_rate_rad_s, held 1 s,
stepped back, read 2 s later (docs/controller.md, "Fine alignment"). ALIGN's loop here
reads the true psi and its rate (no camera), so that only the strokes' physics is tested.
"""

import dataclasses as dc
import math

import pytest
from pydrake.systems.analysis import Simulator

from vfm_drake.config import ControllerParams, InitialState, load_scenario
from vfm_drake.control import fine_alignment
from vfm_drake.control.fine_alignment import AlignmentState
from vfm_drake.station import make_simulation_station

P = ControllerParams()
STROKE = math.radians(20.0)


def _station(object_name):
    scenario = load_scenario()
    scenario.object = dc.replace(scenario.object, name=object_name)
    scenario.simulation = dc.replace(scenario.simulation, fidelity="averaged")
    scenario.initial_state = InitialState(r_m=0.0005)
    station = make_simulation_station(scenario)
    simulator = Simulator(station)
    context = simulator.get_mutable_context()
    station.GetInputPort("motor_command").FixValue(context, [0.0, 1.0, 0.1])
    return station, simulator, context


def _single_stroke_fraction(object_name):
    """The net turn of one stroke over the stroke, the shaft commanded open loop."""
    station, simulator, context = _station(object_name)
    command = station.GetInputPort("steering_angle_command")
    ramp_s = STROKE / P.alignment_rate_rad_s
    t = 0.0
    while t < ramp_s + 1.0:
        command.FixValue(context, [min(STROKE, P.alignment_rate_rad_s * t)])
        t += P.period_s
        simulator.AdvanceTo(t)
    command.FixValue(context, [0.0])
    simulator.AdvanceTo(t + 2.0)
    return float(station.GetOutputPort("object_state").Eval(context)[2]) / STROKE


def _align(object_name, psi_goal):
    """Runs ALIGN's state machine on the station from the true psi; returns (the learnt
    fraction, the final psi [rad], strokes made)."""
    station, simulator, context = _station(object_name)
    command = station.GetInputPort("steering_angle_command")
    state = AlignmentState(aim_rad=0.0)
    fine_alignment.start(state)
    t = 0.0
    command.FixValue(context, [0.0])
    while True:
        pose = station.GetOutputPort("object_state").Eval(context)
        psi, rate = float(pose[2]), float(pose[5])
        if fine_alignment.step(state, t, psi, rate, psi_goal, P, aim_rad=0.0,
                               aim_tolerance_rad=1.0):
            return fine_alignment.stroke_fraction(state, P), psi, state.strokes
        command.FixValue(context, [state.aim_rad + state.offset_rad])
        t += P.period_s
        simulator.AdvanceTo(t)
        assert t < 60.0


@pytest.mark.parametrize("object_name", ["disk", "rectangle"])
def test_the_learnt_fraction_is_the_single_strokes_and_the_strokes_aim_at_psi_g(
        object_name):
    """Strokes of the error itself keep only the fraction and approach psi_g from one side,
    stopping at the tolerance's edge (0.53-0.99 degree short here); strokes of error /
    fraction aim at psi_g, the residuals on both sides of it."""
    expected = _single_stroke_fraction(object_name)
    assert 0.5 < expected < 1.0  # the patch sticks forward and slips back
    residuals = []
    for goal_deg in (15.0, 30.0, 37.0, 45.0):  # one to two and a quarter full strokes
        goal = math.radians(goal_deg)
        fraction, psi, strokes = _align(object_name, goal)
        assert fraction == pytest.approx(expected, abs=0.05)
        assert abs(psi - goal) <= P.orientation_tolerance_rad and strokes <= 3
        residuals.append(abs(psi - goal))
    assert sum(residuals) / len(residuals) < 0.5 * P.orientation_tolerance_rad
