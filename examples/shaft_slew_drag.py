"""How far a shaft slew with the motor off turns the object through the contact patch.

    python examples/shaft_slew_drag.py [--objects disk rectangle] [--slews-deg 45 90 180]

The object rests with its COM 1 mm from O, the motor off; the station's shaft is commanded
from 0 to each slew angle and the object's turn is read 2 s later, for both fidelities.
Algorithm 1 slews the shaft between its phases (from theta = pi to the goal's direction at
O, by up to 180 degrees), so this turn is an orientation error the supervisor cannot
avoid in this model (docs/design.md, "Controller additions").
"""

import argparse
import dataclasses as dc
import math

from pydrake.systems.analysis import Simulator

from vfm_drake.config import InitialState, load_scenario
from vfm_drake.station import make_simulation_station


def slew_turn_rad(*, object_name: str, fidelity: str, slew_rad: float,
                  settle_s: float = 2.0) -> float:
    """The object's turn psi [rad] settle_s [s] after the shaft is commanded from 0 to
    slew_rad [rad] with the motor off."""
    scenario = load_scenario()
    scenario.object = dc.replace(scenario.object, name=object_name)
    scenario.simulation = dc.replace(scenario.simulation, fidelity=fidelity)
    return turn_after_slew_rad(scenario, slew_rad, settle_s)


def turn_after_slew_rad(scenario, slew_rad: float, settle_s: float) -> float:
    """slew_turn_rad for a whole scenario, its COM 1 mm from O at rest."""
    scenario.initial_state = InitialState(r_m=0.001)
    station = make_simulation_station(scenario)
    simulator = Simulator(station)
    context = simulator.get_mutable_context()
    station.GetInputPort("steering_angle_command").FixValue(context, [slew_rad])
    station.GetInputPort("motor_command").FixValue(context, [0.0, 1.0, 0.1])
    simulator.AdvanceTo(settle_s)
    return float(station.GetOutputPort("object_state").Eval(context)[2])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--objects", nargs="+", default=["disk", "rectangle"])
    parser.add_argument("--slews-deg", nargs="+", type=float, default=[45.0, 90.0, 180.0])
    args = parser.parse_args()
    print(" object      slew [deg]   turn, cycle [deg]   turn, averaged [deg]")
    for name in args.objects:
        for slew in args.slews_deg:
            turns = [math.degrees(slew_turn_rad(object_name=name, fidelity=f,
                                                slew_rad=math.radians(slew)))
                     for f in ("cycle", "averaged")]
            print(f" {name:10s} {slew:10.0f}   {turns[0]:17.2f}   {turns[1]:20.2f}")


if __name__ == "__main__":
    main()
