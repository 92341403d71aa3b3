"""Drift speed against motor frequency, both fidelities side by side (the `drift` job).

    python examples/drift_sweep.py [--object disk] [--seconds 1]

Prints one row per frequency: the slip threshold of eq. 9 at the COM, the cycle model's
and the averaged model's mean drift speed over the second half of the run, and their ratio.
"""

import argparse

from vfm_drake.config import load_scenario
from vfm_drake.config.objects import get_object
from vfm_drake.experiments.open_loop import drift_velocity_m_s, simulate_open_loop
from vfm_drake.physics.contact import slip_threshold_frequency_hz


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--object", default="disk")
    parser.add_argument("--seconds", type=float, default=1.0)
    args = parser.parse_args()
    scenario = load_scenario()
    scenario.object.name = args.object
    threshold = slip_threshold_frequency_hz(get_object(args.object), scenario.contact,
                                            scenario.erm)
    print(f"{args.object}: slip threshold (eq. 9) at the COM {threshold:.1f} Hz")
    print(" f [Hz]   cycle [mm/s]   averaged [mm/s]   averaged/cycle")
    for frequency in (100, 150, 175, 200, 225, 250, 275, 300):
        speeds = []
        for fidelity in ("cycle", "averaged"):
            scenario.simulation.fidelity = fidelity
            result = simulate_open_loop(scenario=scenario, frequency_hz=frequency,
                                        seconds=args.seconds, alpha_rad=0.0)
            speeds.append(1e3 * drift_velocity_m_s(result))
        ratio = speeds[1] / speeds[0] if speeds[0] else float("nan")
        speeds = [round(v, 6) + 0.0 for v in speeds]  # no "-0.000" from rounding noise
        print(f"{frequency:7.0f} {speeds[0]:14.3f} {speeds[1]:17.3f} {ratio:16.3f}")


if __name__ == "__main__":
    main()
