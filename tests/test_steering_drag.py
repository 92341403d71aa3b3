"""What a running correction of the shaft costs in orientation (control/aiming.py's drag
hold distance charges it the motor-off drag fraction k): with the duty-cycled translation
drive the rotor is off for half of each pulse period, and a correction made then drags the
card as a motor-off slew does, while one made with the rotor driven hardly turns it (the
patch slips). The card starts 0.5 mm from O, the shaft along +x (outward), the translation
drive on; the shaft is stepped by 9 degrees (card Table II trial 3's correction) in the
pulse's on or off half, and the turn read 0.2 s later.
"""

import dataclasses as dc
import math

from pydrake.systems.analysis import Simulator

from vfm_drake.config import InitialState, load_scenario
from vfm_drake.station import make_simulation_station

SLEW = math.radians(9.0)


def _turn_after_step(step_at_s, *, motor_on=True):
    """The card's turn [rad] 0.2 s after the shaft is stepped by SLEW at ``step_at_s``."""
    scenario = load_scenario()
    scenario.object = dc.replace(scenario.object, name="card")
    scenario.simulation = dc.replace(scenario.simulation, fidelity="averaged")
    scenario.initial_state = InitialState(r_m=0.0005)
    ctrl = scenario.controller
    station = make_simulation_station(scenario)
    simulator = Simulator(station)
    context = simulator.get_mutable_context()
    drive = [ctrl.translation_frequency_hz if motor_on else 0.0, ctrl.duty_cycle,
             ctrl.pulse_period_s]
    station.GetInputPort("motor_command").FixValue(context, drive)
    command = station.GetInputPort("steering_angle_command")
    command.FixValue(context, [0.0])
    simulator.AdvanceTo(step_at_s)
    psi0 = station.GetOutputPort("object_state").Eval(context)[2]
    command.FixValue(context, [SLEW])
    simulator.AdvanceTo(step_at_s + 0.2)
    return float(station.GetOutputPort("object_state").Eval(context)[2] - psi0)


def test_a_correction_between_the_pulses_drags_the_card_as_with_the_motor_off():
    ctrl = load_scenario().controller
    on_s = ctrl.duty_cycle * ctrl.pulse_period_s
    motor_off_k = _turn_after_step(0.1, motor_on=False) / SLEW
    assert 0.3 < motor_off_k < 1.0  # the patch sticks: the card turns with the shaft
    between_pulses = _turn_after_step(ctrl.pulse_period_s + on_s + 0.01) / SLEW
    driven = _turn_after_step(ctrl.pulse_period_s + 0.4 * on_s) / SLEW
    assert between_pulses > 0.6 * motor_off_k
    assert abs(driven) < 0.3 * motor_off_k
