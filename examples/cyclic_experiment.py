"""The paper's cyclic-motion figure: 10 trials of Algorithm 1's rotation from O with the
disk, whether the circle at r_c is sustained, and r, phi, psi of the first trial.

    python examples/cyclic_experiment.py [--out-dir out]
"""

import argparse
import os

from vfm_drake.cli import main


def run():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out-dir", default="out")
    args = parser.parse_args()
    os.makedirs(args.out_dir, exist_ok=True)
    stem = os.path.join(args.out_dir, "cyclic")
    main(["cyclic", "--object", "disk", "--trials", "10", "--json", stem + ".json", "--csv",
          stem + ".csv", "--plot", stem + ".png"])


if __name__ == "__main__":
    run()
