"""``bench``: the simulation's speed, both fidelities side by side."""

from __future__ import annotations

import json

from vfm_drake.cli import arguments as a
from vfm_drake.cli import reporting as out


def cmd_bench(args) -> int:
    """Runs a 240 Hz translation of the disk in both fidelities and reports their real-
    time factors."""
    from vfm_drake.experiments.benchmark import run_benchmark

    out.check_outputs(args)
    figures = run_benchmark(progress=None if args.quiet else print)
    out.verbose(args, "figures: " + json.dumps(figures, indent=2))
    machine = figures["machine"]
    return out.report(
        args, f"cycle model    {figures['cycle_realtime_factor']:8.1f} x real time\n"
              f"averaged model {figures['averaged_realtime_factor']:8.1f} x real time\n"
              f"on {machine['processor']} ({machine['cpus']} cpus), drake {machine['drake']}",
        data=figures)


def register(sub) -> None:
    p = a.command(sub, "bench", cmd_bench,
                  help="simulated seconds per wall second of both fidelities")
    a.add_outputs(p)
