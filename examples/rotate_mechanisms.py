"""Two measurements behind ROTATE's steering, on the disk at 168 Hz (cycle model):

    python examples/rotate_mechanisms.py [--r-mm 11] [--seconds 3]

1. Shaft jitter against the reverse drift: the object at rest at r, the shaft commanded
   along -r-hat plus a sinusoidal dither of amplitude A and frequency f; the radial drift
   (positive outward) over the run after 0.5 s.
2. The shaft's offset delta from -r-hat in a rotation: the object in rigid rotation about
   the contact at 40 deg/s, the shaft steered at theta = pi + delta from the true state
   (negative delta = the shaft trails phi); the mean psidot between 2 and 3 s.
"""

import argparse
import math

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Adder, ConstantVectorSource, LogVectorOutput, Sine

from vfm_drake.config import InitialState, load_scenario
from vfm_drake.experiments.open_loop import simulate_open_loop
from vfm_drake.station import make_simulation_station

FREQUENCY_HZ = 168.0
DITHERS = ((0.0, 5.0), (0.5, 5.0), (1.0, 5.0), (2.0, 5.0), (1.0, 30.0))  # (deg, Hz)
OFFSETS_DEG = (-20, -10, 0, 10, 20)


def dithered_drift_m_s(scenario, amplitude_rad, dither_hz, seconds):
    """Mean rdot [m/s] after 0.5 s, at rest, the shaft at pi + A sin(2 pi f t)."""
    builder = DiagramBuilder()
    station = builder.AddSystem(make_simulation_station(scenario))
    motor = builder.AddSystem(ConstantVectorSource([FREQUENCY_HZ, 1.0, 0.1]))
    builder.Connect(motor.get_output_port(), station.GetInputPort("motor_command"))
    dither = builder.AddSystem(Sine(amplitude_rad, 2 * math.pi * dither_hz, 0.0, 1))
    base = builder.AddSystem(ConstantVectorSource([math.pi]))
    command = builder.AddSystem(Adder(2, 1))
    builder.Connect(dither.get_output_port(0), command.get_input_port(0))
    builder.Connect(base.get_output_port(), command.get_input_port(1))
    builder.Connect(command.get_output_port(), station.GetInputPort("steering_angle_command"))
    logger = LogVectorOutput(station.GetOutputPort("object_state"), builder, 0.01)
    simulator = Simulator(builder.Build())
    simulator.AdvanceTo(seconds)
    log = logger.FindLog(simulator.get_context())
    t, r = log.sample_times(), log.data()[0]
    start = np.searchsorted(t, 0.5)
    return (r[-1] - r[start]) / (t[-1] - t[start])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--r-mm", type=float, default=11.0)
    parser.add_argument("--seconds", type=float, default=3.0)
    args = parser.parse_args()
    r = args.r_mm * 1e-3
    scenario = load_scenario()
    scenario.initial_state = InitialState(r_m=r, shaft_angle_rad=math.pi)
    print(f"disk at rest at r = {args.r_mm:g} mm, shaft at pi + A sin(2 pi f t), 168 Hz:")
    for amplitude_deg, dither_hz in DITHERS:
        drift = dithered_drift_m_s(scenario, math.radians(amplitude_deg), dither_hz,
                                   args.seconds)
        print(f"  A = {amplitude_deg:3.1f} deg, f = {dither_hz:4.1f} Hz: radial drift "
              f"{1e3 * drift:+.3f} mm/s")
    spin = math.radians(40.0)
    print(f"disk in rigid rotation at 40 deg/s, r = {args.r_mm:g} mm, theta = pi + delta "
          "(true state):")
    for delta_deg in OFFSETS_DEG:
        scenario.initial_state = InitialState(r_m=r, phidot_rad_s=spin, psidot_rad_s=spin,
                                              shaft_angle_rad=math.pi)
        result = simulate_open_loop(scenario=scenario, frequency_hz=FREQUENCY_HZ,
                                    seconds=3.0, theta_rad=math.pi + math.radians(delta_deg))
        late = (result.times >= 2.0) & (result.times <= 3.0)
        print(f"  delta = {delta_deg:+3d} deg: psidot over 2-3 s "
              f"{math.degrees(result.states[late, 5].mean()):5.1f} deg/s, r at 3 s "
              f"{1e3 * result.states[-1, 0]:.2f} mm")


if __name__ == "__main__":
    main()
