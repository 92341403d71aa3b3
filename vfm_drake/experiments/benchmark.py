"""The speed benchmark: simulated seconds per wall second of both fidelities, side by side
in one run, with the machine it ran on. A benchmark, never a test: these machines are
shared and noisy.

The workload is the ``drift`` job: the disk from rest at O, the shaft along +x, the motor at
240 Hz (the paper's constant-drive translation), through the whole station with its logger
and drop monitor; 3 s of the cycle model and 60 s of the averaged model.
"""

from __future__ import annotations

import os
import platform

from vfm_drake.config import load_scenario
from vfm_drake.experiments.open_loop import simulate_open_loop

CYCLE_SECONDS = 3.0
AVERAGED_SECONDS = 60.0


def machine_description() -> dict:
    """Processor, core count, platform, Python and Drake versions."""
    from importlib.metadata import version

    processor = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    processor = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return {"processor": processor, "cpus": os.cpu_count(), "platform": platform.platform(),
            "python": platform.python_version(),
            "drake": version("drake")}


def realtime_factor(fidelity: str, seconds: float) -> float:
    """Simulated seconds per wall second of the benchmark workload in ``fidelity``."""
    scenario = load_scenario()
    scenario.simulation.fidelity = fidelity
    result = simulate_open_loop(scenario=scenario, frequency_hz=240.0, seconds=seconds,
                                alpha_rad=0.0)
    return result.sim_seconds / result.wall_seconds


def run_benchmark(progress=None) -> dict:
    """Both real-time factors and the machine; ``progress`` gets a line per fidelity."""
    out = {}
    for fidelity, seconds in (("cycle", CYCLE_SECONDS), ("averaged", AVERAGED_SECONDS)):
        if progress:
            progress(f"running {seconds:g} s of the {fidelity} model ...")
        out[f"{fidelity}_realtime_factor"] = realtime_factor(fidelity, seconds)
    out["targets"] = {"cycle_realtime_factor": 5.0, "averaged_realtime_factor": 200.0}
    out["machine"] = machine_description()
    return out
