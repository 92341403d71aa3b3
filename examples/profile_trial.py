"""Where a closed-loop trial's time goes: the exclusive wall time of every Python callback
of the systems, estimators and controller (a timer wrapped around each private method of
their LeafSystems, minus the time of the callbacks it calls), per simulated second of the
Quick start, and the rest (Drake's event dispatch, caching and ports, the loggers).

    python examples/profile_trial.py --fidelity averaged

The timer adds about half a microsecond a call; docs/performance.md has the figures.
"""

from __future__ import annotations

import argparse
import collections
import functools
import importlib
import inspect
import pkgutil
import time

from pydrake.systems.framework import LeafSystem

import vfm_drake.trial as trial
from vfm_drake.control.named_state import StateLayout
from vfm_drake.control.supervisor_compiled import CompiledDecisions
from vfm_drake.control.supervisor_ports import RecordCache, SupervisorInputs, SupervisorOutputs
from vfm_drake.control.supervisor_steering import SupervisorSteering
from vfm_drake.experiments.benchmark import closed_loop_run

PACKAGES = ("vfm_drake.systems", "vfm_drake.estimation", "vfm_drake.control")
# Classes whose methods are a system's callbacks, or the parts of one, though they are no
# LeafSystem: their public methods timed too (the compiled supervisor's callbacks; the
# python one's reading, packing and writing of its state).
HELPERS = (CompiledDecisions, SupervisorSteering, SupervisorInputs, SupervisorOutputs,
           RecordCache, StateLayout)


def instrument(totals: dict, counts: collections.Counter) -> None:
    """Wraps the private methods of every LeafSystem in PACKAGES, every method of HELPERS
    and the trial monitor, with an exclusive timer adding into ``totals`` [s] and ``counts``."""
    stack = [0.0]

    def timed(name, method):
        @functools.wraps(method)
        def wrapper(*args, **kwargs):
            stack.append(0.0)
            start = time.perf_counter()
            try:
                return method(*args, **kwargs)
            finally:
                elapsed = time.perf_counter() - start
                inner = stack.pop()
                totals[name] += elapsed - inner
                counts[name] += 1
                stack[-1] += elapsed
        return wrapper

    for package in PACKAGES:
        for info in pkgutil.iter_modules(importlib.import_module(package).__path__):
            module = importlib.import_module(f"{package}.{info.name}")
            for cls in vars(module).values():
                if not (inspect.isclass(cls) and (issubclass(cls, LeafSystem) or cls in HELPERS)
                        and cls.__module__ == module.__name__):
                    continue
                for name, method in list(vars(cls).items()):
                    if (not name.startswith("__") and inspect.isfunction(method)
                            and (name.startswith("_") or cls in HELPERS)):
                        setattr(cls, name, timed(f"{cls.__name__}.{name}", method))
    trial.RunMonitor.__call__ = timed("RunMonitor.__call__", trial.RunMonitor.__call__)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fidelity", choices=("cycle", "averaged"), default="cycle")
    args = parser.parse_args()
    totals, counts = collections.defaultdict(float), collections.Counter()
    instrument(totals, counts)
    closed_loop_run(args.fidelity, "compiled")  # compile or load the kernels first
    totals.clear()
    counts.clear()
    run = closed_loop_run(args.fidelity, "compiled")
    sim, wall = run["sim_seconds"], run["wall_seconds"]
    print(f"{args.fidelity}: {sim:.2f} s simulated in {wall:.3f} s: "
          f"{1e3 * wall / sim:.2f} ms per simulated s ({sim / wall:.0f}x)")
    print(f"{'ms per sim s':>13}{'calls per s':>13}{'us a call':>11}  callback")
    for name, seconds in sorted(totals.items(), key=lambda item: -item[1]):
        print(f"{1e3 * seconds / sim:13.3f}{counts[name] / sim:13.1f}"
              f"{1e6 * seconds / counts[name]:11.1f}  {name}")
    rest = wall - sum(totals.values())
    print(f"{1e3 * rest / sim:13.3f}{'':24}  the rest: Drake's dispatch, ports, loggers")


if __name__ == "__main__":
    main()
