"""``bench``: the simulation's speed, compiled and python kernels side by side; with
``--hardware``, the LCM round trip through the driver and the camera publisher's rate."""

from __future__ import annotations

import json
import tempfile

from vfm_drake.cli import arguments as a
from vfm_drake.cli import reporting as out

# The longest a hardware benchmark may run [s]: each part runs for --seconds.
MAX_HARDWARE_SECONDS = 600.0
# The largest campaign a benchmark may run.
MAX_TRIALS = 10000


def cmd_bench(args) -> int:
    """Real-time factors of both fidelities with the compiled and the python kernels,
    open and closed loop, a Table I campaign's wall time, the first-use compile time and
    a solve_ivp peer of the paper's eqs. 11-13; or, with --hardware, the driver's round
    trip and status rate and the camera publisher's rate over LCM."""
    out.check_outputs(args)
    if args.hardware:
        from vfm_drake.experiments.hardware_benchmark import run_hardware_benchmark

        seconds = a.check_number(args.seconds, "--seconds",
                                 f"in (0, {MAX_HARDWARE_SECONDS:g}] s", low=0,
                                 high=MAX_HARDWARE_SECONDS, low_open=True)
        with tempfile.TemporaryDirectory() as workdir:
            figures = run_hardware_benchmark(url=a.lcm_url_from_arg(args.lcm_url),
                                             seconds=seconds, workdir=workdir)
        out.verbose(args, "figures: " + json.dumps(figures, indent=2))
        return out.report(args, json.dumps(figures, indent=2), data=figures)
    from vfm_drake.experiments.benchmark import format_benchmark, run_benchmark

    trials = a.check_count(args.trials, "--trials", low=0, high=MAX_TRIALS)
    workers = a.check_count(args.workers, "--workers", high=64)
    figures = run_benchmark(trials=trials, workers=workers,
                            progress=None if args.quiet else print)
    out.verbose(args, "figures: " + json.dumps(figures, indent=2))
    return out.report(args, format_benchmark(figures), data=figures)


def register(sub) -> None:
    p = a.command(sub, "bench", cmd_bench,
                  help="speed: compiled and python kernels, open and closed loop, a campaign")
    p.add_argument("--trials", type=int, default=100,
                   help="trials of the benchmark's Table I campaign (default 100; 0: none)")
    p.add_argument("--workers", type=int, default=2,
                   help="worker processes of that campaign (default 2)")
    p.add_argument("--hardware", action="store_true",
                   help="instead: the LCM round trip through a driver on the firmware "
                        "emulator, and the camera publisher's rate")
    p.add_argument("--seconds", type=float, default=10.0,
                   help="with --hardware: length of each part [s] (default 10)")
    p.add_argument("--lcm-url", default="udpm://239.255.76.67:7667?ttl=0", metavar="URL",
                   help="with --hardware: LCM URL, udpm://GROUP:PORT?ttl=0 (default "
                        "udpm://239.255.76.67:7667?ttl=0, this host only)")
    a.add_outputs(p)
