"""The cost of the engines on the same Table I trials, side by side in one run: the local
pool with forked workers (the default on Linux), the local pool with spawned workers, and
Ray (a local instance of the same number of CPUs, started and stopped by the run, as
``--engine ray`` without ``--ray-address`` does). Each line: the wall time, the time the
workers spent outside the trials' own simulations (start-up, imports, scheduling: workers x
wall - the trials' wall), and the ratio to the forked pool; the rows must agree.

    PYTHONPATH=$PWD nice -n 10 python examples/engine_overhead.py --trials 100 --workers 2

docs/cluster.md gives the numbers of one run.
"""

import argparse
import contextlib
import multiprocessing
import time
from unittest import mock

from vfm_drake.config import load_scenario
from vfm_drake.experiments import engine
from vfm_drake.experiments.campaign import run_campaign


def timed(scenario, trials: int, run_engine, start_method: str | None = None) -> dict:
    """Wall [s], trial wall [s] and rows of one campaign of ``trials``."""
    with (mock.patch.object(engine, "pool_context",
                            lambda: multiprocessing.get_context(start_method))
          if start_method else contextlib.nullcontext()):
        start = time.perf_counter()
        _, rows = run_campaign(scenario=scenario, trials=trials, seed=0, engine=run_engine)
        wall = time.perf_counter() - start
    return {"wall": wall, "in_trials": sum(row["wall_seconds"] for row in rows),
            "rows": [{k: v for k, v in row.items() if k != "wall_seconds"} for row in rows]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--trials", type=int, default=100)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    scenario = load_scenario(overrides=["{simulation: {fidelity: averaged}}"])
    runs = {
        "local pool, fork": timed(scenario, args.trials, engine.Engine(workers=args.workers)),
        "local pool, spawn": timed(scenario, args.trials, engine.Engine(workers=args.workers),
                                   "spawn"),
        "ray, local instance": timed(scenario, args.trials,
                                     engine.Engine(kind="ray", workers=args.workers)),
    }
    base = runs["local pool, fork"]
    print(f"{args.trials} Table I trials (disk, averaged) on {args.workers} workers")
    for name, run in runs.items():
        outside = args.workers * run["wall"] - run["in_trials"]
        print(f"  {name:20s} wall {run['wall']:7.1f} s ({run['wall'] / base['wall']:.2f} x), "
              f"outside the trials {outside:6.1f} s of worker time, rows "
              f"{'identical' if run['rows'] == base['rows'] else 'DIFFERENT'}")


if __name__ == "__main__":
    main()
