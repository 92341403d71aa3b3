"""Checks the cyclic-radius kernel (vfm_drake/physics/cyclic_radius.py) against the cycle
model: the radial drift at rest under theta = pi, predicted from the averaged table and
measured by simulation, at radii on both sides of r*, for each object.

    python examples/cyclic_radius_check.py [--objects disk card ruler phone]
        [--frequency-hz 168] [--seconds 2]

Each simulation starts at rest with the COM at r on O's +x axis and the shaft at
theta = pi (relative to the true r-hat, vfm_drake.experiments.open_loop), the motor at
frequency_hz; the drift is the mean rdot from 0.05 s on (see measured_drift_m_s). Then the kernel's
r*, r_s, outline limit and r_c are printed, with the predicted drift at r_c.
"""

import argparse
import math

import numpy as np

from vfm_drake.config import InitialState, load_scenario
from vfm_drake.config.objects import get_object
from vfm_drake.experiments.open_loop import simulate_open_loop
from vfm_drake.physics import cyclic_radius
from vfm_drake.physics.averaged import load_calibration

RADII_MM = {"disk": (4, 6, 7.75, 8.5, 9.5, 11, 13, 15), "rectangle": (10, 30),
            "card": (5, 15, 25), "ruler": (3, 6, 9), "phone": (0.5, 1.0, 1.5, 2.5)}


def measured_drift_m_s(scenario, r_m, frequency_hz, seconds):
    """The cycle model's mean rdot [m/s] at rest from 0.05 s (the rotor at 92 % speed) until the
    run ends or r has moved by a third of r_m (a fast inward drift would otherwise carry
    the COM through O, and the shaft slewing after the flipped r-hat, into the mean)."""
    scenario.initial_state = InitialState(r_m=r_m, shaft_angle_rad=math.pi)
    result = simulate_open_loop(scenario=scenario, frequency_hz=frequency_hz,
                                seconds=seconds, theta_rad=math.pi)
    r, t = result.states[:, 0], result.times
    start = np.searchsorted(t, 0.05)
    moved = np.flatnonzero(np.abs(r[start:] - r_m) > r_m / 3)
    end = start + (moved[0] if len(moved) else len(r) - 1 - start)
    return (r[end] - r[start]) / (t[end] - t[start])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--objects", nargs="+", default=["disk", "card", "ruler", "phone"])
    parser.add_argument("--frequency-hz", type=float, default=168.0)
    parser.add_argument("--seconds", type=float, default=2.0)
    args = parser.parse_args()
    scenario = load_scenario()
    calibration = load_calibration()
    print(f"{args.frequency_hz:g} Hz, {scenario.simulation.fidelity} model, "
          f"{args.seconds:g} s per radius; drift positive outward")
    for name in args.objects:
        scenario.object.name = name
        kw = dict(thin_object=get_object(name), contact=scenario.contact, erm=scenario.erm,
                  frequency_hz=args.frequency_hz)
        print(f"{name}:  r [mm]  kernel [mm/s]  cycle model [mm/s]")
        for r_mm in RADII_MM[name]:
            predicted = cyclic_radius.radial_drift_m_s(calibration=calibration,
                                                       r_m=r_mm * 1e-3, **kw)
            measured = measured_drift_m_s(scenario, r_mm * 1e-3, args.frequency_hz,
                                          args.seconds)
            print(f"       {r_mm:6.2f}  {1e3 * predicted:+13.3f}  {1e3 * measured:+18.3f}")
        rc = cyclic_radius.cyclic_radius_m(calibration=calibration,
                                           kick_duration_s=scenario.controller.kick_duration_s,
                                           **kw)
        limit = cyclic_radius.outline_limit_m(
            calibration=calibration, kick_duration_s=scenario.controller.kick_duration_s, **kw)
        print(f"  r* {1e3 * cyclic_radius.r_star(calibration=calibration, **kw):.2f} mm, "
              f"r_s {1e3 * cyclic_radius.slip_radius_m(**kw):.2f} mm, outline limit "
              f"{1e3 * limit:.2f} mm (inradius {1e3 * kw['thin_object'].inradius_m:.2f}), "
              f"r_c {1e3 * rc:.2f} mm, predicted drift there "
              f"{1e3 * cyclic_radius.radial_drift_m_s(calibration=calibration, r_m=rc, **kw):+.3f}"
              " mm/s")


if __name__ == "__main__":
    main()
