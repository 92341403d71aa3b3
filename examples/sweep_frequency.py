"""The paper's FEM figure, rotation speed against frequency, beside the translation drift
with a constant and a pulsed drive, for the disk in both fidelities.

    python examples/sweep_frequency.py [--out-dir out]
"""

import argparse
import os

from vfm_drake.cli import main


def run():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out-dir", default="out")
    args = parser.parse_args()
    os.makedirs(args.out_dir, exist_ok=True)
    for fidelity in ("cycle", "averaged"):
        stem = os.path.join(args.out_dir, f"sweep_{fidelity}")
        main(["sweep-frequency", "--object", "disk", "--fidelity", fidelity, "--json",
              stem + ".json", "--csv", stem + ".csv", "--plot", stem + ".png"])


if __name__ == "__main__":
    run()
