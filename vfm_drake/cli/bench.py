"""``bench``: the simulation's speed, compiled and python kernels side by side; with
``--hardware``, the LCM round trip through the driver and the camera publisher's rate."""

from __future__ import annotations

import json
import tempfile

from vfm_drake.cli import arguments as a
from vfm_drake.cli import reporting as out
from vfm_drake.config.checks import Range
from vfm_drake.config.ranges import MAX_TRIALS

CAMPAIGN_TRIALS = Range(0, MAX_TRIALS, integer=True, note="(0: no campaign)")


def cmd_bench(args) -> int:
    """Real-time factors of both fidelities with the compiled and the python kernels,
    open and closed loop, a Table I campaign's wall time, the first-use compile time and
    a solve_ivp peer of the paper's eqs. 11-13; or, with --hardware, the driver's round
    trip and status rate and the camera publisher's rate over LCM."""
    out.check_outputs(args)
    if args.hardware:
        from vfm_drake.experiments.hardware_benchmark import run_hardware_benchmark

        with tempfile.TemporaryDirectory() as workdir:
            figures = run_hardware_benchmark(url=a.lcm_url_from_arg(args.lcm_url),
                                             seconds=args.seconds, workdir=workdir)
        out.verbose(args, "figures: " + json.dumps(figures, indent=2))
        return out.report(args, json.dumps(figures, indent=2), data=figures)
    from vfm_drake.experiments.benchmark import format_benchmark, run_benchmark

    figures = run_benchmark(trials=args.trials, workers=args.workers,
                            progress=None if args.quiet else print)
    out.verbose(args, "figures: " + json.dumps(figures, indent=2))
    return out.report(args, format_benchmark(figures), data=figures)


def register(sub) -> None:
    p = a.command(sub, "bench", cmd_bench,
                  help="speed: compiled and python kernels, open and closed loop, a campaign")
    a.option(p, "--trials", CAMPAIGN_TRIALS,
             "trials of the benchmark's Table I campaign (default 100)", default=100)
    a.option(p, "--workers", a.WORKERS, "worker processes of that campaign (default 2)",
             default=min(2, a.WORKERS.high))
    p.add_argument("--hardware", action="store_true",
                   help="instead: the LCM round trip through a driver on the firmware "
                        "emulator, and the camera publisher's rate")
    a.add_seconds(p, 10.0, "with --hardware: length of each part [s] (default 10)",
                  wall=True)
    p.add_argument("--lcm-url", default="udpm://239.255.76.67:7667?ttl=0", metavar="URL",
                   help="with --hardware: LCM URL, udpm://GROUP:PORT?ttl=0 (default "
                        "udpm://239.255.76.67:7667?ttl=0, this host only)")
    a.add_outputs(p)
