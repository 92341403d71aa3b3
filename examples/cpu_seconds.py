"""CPU seconds of the benchmark's runs, the figure a shared machine distorts least: the
Quick start's ``run_trial`` (its building included) of each fidelity, the averaged open
loop's 60 s (building included), and with ``--campaign`` the worker processes' CPU seconds
of the 100-trial averaged campaign on 2 workers. Each the least of ``--runs`` runs in this
process, after one run to load the kernels. To compare two checkouts, alternate them in
fresh processes at the same load:

    for i in 1 2; do for tree in /path/before /path/after; do
        PYTHONPATH=$tree python examples/cpu_seconds.py; done; done

docs/performance.md has the figures.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import time

from vfm_drake.config import load_scenario
from vfm_drake.experiments.benchmark import FREQUENCY_HZ, campaign_run, closed_loop_run
from vfm_drake.experiments.open_loop import simulate_open_loop


def quick_start(fidelity: str, runs: int) -> dict:
    closed_loop_run(fidelity, "compiled")
    results = [closed_loop_run(fidelity, "compiled") for _ in range(runs)]
    cpu = min(r["cpu_seconds"] for r in results)
    return {"cpu_seconds": cpu, "sim_seconds": results[0]["sim_seconds"],
            "x_real_time_per_cpu": results[0]["sim_seconds"] / cpu,
            "result": [results[0]["reason"], results[0]["position_error_mm"],
                       results[0]["orientation_error_deg"]]}


def open_loop(runs: int, seconds: float = 60.0) -> dict:
    scenario = load_scenario()
    scenario.simulation.fidelity = "averaged"
    simulate_open_loop(scenario=scenario, frequency_hz=FREQUENCY_HZ, seconds=0.01,
                       alpha_rad=0.0)
    best = float("inf")
    for _ in range(runs):
        start = time.process_time()
        simulate_open_loop(scenario=scenario, frequency_hz=FREQUENCY_HZ, seconds=seconds,
                           alpha_rad=0.0)
        best = min(best, time.process_time() - start)
    return {"cpu_seconds": best, "x_real_time_per_cpu": seconds / best}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--campaign", action="store_true",
                        help="also the averaged campaign's worker CPU seconds")
    args = parser.parse_args()
    out = {"load_before": os.getloadavg()[0]}
    for fidelity in ("cycle", "averaged"):
        out[f"quick_start_{fidelity}"] = quick_start(fidelity, args.runs)
    out["open_loop_averaged"] = open_loop(args.runs)
    if args.campaign:
        run = campaign_run("averaged", "compiled", 100, 2)
        children = resource.getrusage(resource.RUSAGE_CHILDREN)
        out["campaign_averaged"] = {
            "worker_cpu_seconds": children.ru_utime + children.ru_stime,
            "wall_seconds": run["wall_seconds"], "sim_seconds": run["sim_seconds"],
            "position_error_mm": run["position_error_mm"],
            "orientation_error_deg": run["orientation_error_deg"]}
    out["load_after"] = os.getloadavg()[0]
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
