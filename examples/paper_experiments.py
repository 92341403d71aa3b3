"""The paper's experiments through the command line, with JSON, CSV and PNG per run:

- ``table1``: Table I, Algorithm 1 over random goals for the disk and the rectangle, with
  the pulsed and the constant translation drive (``vfm-drake campaign``);
- ``cyclic``: the cyclic-motion figure, 10 trials of Algorithm 1's rotation from O with the
  disk (``vfm-drake cyclic``);
- ``sweep``: the FEM figure, rotation speed against frequency beside the translation drift,
  for the disk in both fidelities (``vfm-drake sweep-frequency``).

    python examples/paper_experiments.py [table1 cyclic sweep] [--trials 100]
        [--workers 2] [--out-dir out]
"""

import argparse
import os

from vfm_drake.cli import main


def runs(trials: int, workers: int):
    """(output stem, vfm-drake arguments) of each experiment's runs."""
    table1 = [(f"table1_{name}_{translation}",
               ["campaign", "--object", name, "--translation", translation, "--trials",
                str(trials), "--workers", str(workers)])
              for name in ("disk", "rectangle") for translation in ("duty", "constant")]
    cyclic = [("cyclic", ["cyclic", "--object", "disk", "--trials", "10"])]
    sweep = [(f"sweep_{fidelity}", ["sweep-frequency", "--object", "disk", "--fidelity",
                                    fidelity]) for fidelity in ("cycle", "averaged")]
    return {"table1": table1, "cyclic": cyclic, "sweep": sweep}


def run():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("experiments", nargs="*", choices=("table1", "cyclic", "sweep"),
                        default=["table1", "cyclic", "sweep"])
    parser.add_argument("--trials", type=int, default=100, help="Table I trials per run")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out-dir", default="out")
    args = parser.parse_args()
    os.makedirs(args.out_dir, exist_ok=True)
    for experiment in args.experiments:
        for stem, command in runs(args.trials, args.workers)[experiment]:
            stem = os.path.join(args.out_dir, stem)
            main([*command, "--json", stem + ".json", "--csv", stem + ".csv", "--plot",
                  stem + ".png"])


if __name__ == "__main__":
    run()
