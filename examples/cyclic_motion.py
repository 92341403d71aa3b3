"""Does theta = pi sustain a circle of radius r_c? The evidence behind the README's
"Rotation" section.

    python examples/cyclic_motion.py [--object disk] [--r-c-mm 7.75] [--frequency-hz 168]

Runs the station (firmware steering loop, theta relative to the true r-hat) from a rigid
rotation about O at r_c, psidot0 = phidot0 = w0, for several w0 and both fidelities, and
prints how far r strays from r_c before three orbit turns (or the run's end). The eq. 17
rate for the averaged drive force is printed first: the circle is an equilibrium only there.
"""

import argparse
import math

import numpy as np

from vfm_drake.config import InitialState, load_scenario
from vfm_drake.config.objects import get_object
from vfm_drake.experiments.open_loop import simulate_open_loop
from vfm_drake.physics.averaged import AveragedContactLaw, load_calibration


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--object", default="disk")
    parser.add_argument("--r-c-mm", type=float, default=7.75)
    parser.add_argument("--frequency-hz", type=float, default=168.0)
    parser.add_argument("--seconds", type=float, default=4.0)
    args = parser.parse_args()
    r_c = args.r_c_mm * 1e-3
    scenario = load_scenario()
    scenario.object.name = args.object
    thin_object = get_object(args.object)
    law = AveragedContactLaw(thin_object, scenario.contact, scenario.erm, 1e-3,
                             load_calibration())
    drive, _ = law.drive_and_resistance(law.mean_load(r_c), 2 * math.pi * args.frequency_hz)
    w17 = math.sqrt(max(drive, 0.0) / (thin_object.mass_kg * r_c))
    print(f"{args.object}, r_c = {args.r_c_mm} mm, {args.frequency_hz:g} Hz: averaged drive "
          f"{drive * 1e3:.1f} mN, eq. 17 rate {w17:.2f} rad/s, shaft limit "
          f"{scenario.steering.no_load_speed_rad_s} rad/s")
    print(" fidelity  w0 [rad/s]  turns  r range over them [mm]  worst |r/r_c - 1|  dropped")
    for fidelity in ("cycle", "averaged"):
        for w0 in (0.5 * w17, w17, 1.5 * w17):
            scenario.simulation.fidelity = fidelity
            scenario.initial_state = InitialState(r_m=r_c, phidot_rad_s=w0, psidot_rad_s=w0,
                                                  shaft_angle_rad=math.pi)
            result = simulate_open_loop(scenario=scenario, frequency_hz=args.frequency_hz,
                                        seconds=args.seconds, theta_rad=math.pi)
            turns = (np.unwrap(result.states[:, 1]) - result.states[0, 1]) / (2 * math.pi)
            upto = np.argmax(np.abs(turns) >= 3) if np.any(np.abs(turns) >= 3) else len(turns)
            r = result.states[: max(upto, 1), 0]
            print(f" {fidelity:9s} {w0:10.2f} {abs(turns[upto - 1]):6.2f}  "
                  f"{1e3 * r.min():7.2f} .. {1e3 * r.max():7.2f}  "
                  f"{np.max(np.abs(r / r_c - 1)):16.2f}  {result.dropped}")


if __name__ == "__main__":
    main()
