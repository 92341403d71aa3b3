"""Table I of the paper: Algorithm 1 over 100 random goals, for the disk and the rectangle,
with the pulsed and the constant translation drive; JSON, CSV and error histograms per run.

    python examples/table1_campaign.py [--trials 100] [--workers 2] [--out-dir out]
"""

import argparse
import os

from vfm_drake.cli import main


def run():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=100)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out-dir", default="out")
    args = parser.parse_args()
    os.makedirs(args.out_dir, exist_ok=True)
    for name in ("disk", "rectangle"):
        for translation in ("duty", "constant"):
            stem = os.path.join(args.out_dir, f"table1_{name}_{translation}")
            main(["campaign", "--object", name, "--translation", translation, "--trials",
                  str(args.trials), "--workers", str(args.workers), "--json", stem + ".json",
                  "--csv", stem + ".csv", "--plot", stem + ".png"])


if __name__ == "__main__":
    run()
