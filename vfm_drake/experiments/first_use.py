"""First use of the compiled kernels, for the speed benchmark (experiments.benchmark): the
seconds numba takes to compile each part's kernels in a fresh process with an empty
cache, and to load them from that cache in the next process."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile

# Builds each fidelity's station (its block loop), the pose-noise camera, a pose filter and
# a supervisor fed by it (their kernels), then prints physics.jit.STATUS.
COMPILE_PROGRAM = """
import json, sys
from vfm_drake.config import ControllerParams, load_scenario
from vfm_drake.control.supervisor import Algorithm1Supervisor
from vfm_drake.estimation.factory import make_pose_noise_estimator
from vfm_drake.estimation.pose_filter import PoseFilter
from vfm_drake.estimation.pose_filter_params import PoseFilterParams
from vfm_drake.physics import jit
from vfm_drake.station import make_simulation_station
for fidelity in sys.argv[1:]:
    scenario = load_scenario()
    scenario.simulation.fidelity = fidelity
    make_simulation_station(scenario)
make_pose_noise_estimator(load_scenario())
Algorithm1Supervisor(ControllerParams(cyclic_radius_m=0.0114),
                     PoseFilter(PoseFilterParams(), 60.0))
print(json.dumps(jit.STATUS))
"""
# The kernels timed together, by part (physics/jit.py's names).
PARTS = {"camera frame": ("frame_pcg64_state", "pose noise update"),
         "pose filter": ("pose filter update", "pose filter estimate",
                         "pose filter covariance"),
         "supervisor": ("supervisor update", "supervisor steering", "supervisor aim")}


def compile_times(fidelities=("cycle", "averaged")) -> dict:
    """First use in a fresh process with an empty numba cache (cold), then in the next
    process from that cache (warm): seconds per fidelity's block loop and per part of
    PARTS, and whether the second process loaded every kernel from the cache; and numba's
    import (in the warm process, paid once per process besides). All None when numba is
    not importable."""
    out = {"numba_import_seconds": None, "cold_seconds": None, "warm_seconds": None,
           "from_cache": None}
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        statuses = []
        for _ in range(2):
            done = subprocess.run([sys.executable, "-c", COMPILE_PROGRAM, *fidelities],
                                  env=env, capture_output=True, text=True, timeout=600)
            if done.returncode != 0:
                raise RuntimeError(done.stderr)
            statuses.append(json.loads(done.stdout.strip().splitlines()[-1]))
    if statuses[0]["numba"] is None:
        return out
    cold, warm = (status["kernels"] for status in statuses)
    names = {**{f: (f"run_block ({f})",) for f in fidelities}, **PARTS}

    def seconds(kernels, part):
        return sum(kernels[name]["seconds"] for name in names[part])

    return {"numba_import_seconds": statuses[1]["import_seconds"],
            "cold_seconds": {part: seconds(cold, part) for part in names},
            "warm_seconds": {part: seconds(warm, part) for part in names},
            "from_cache": all(warm[name]["from_cache"] and not cold[name]["from_cache"]
                              for part in names for name in names[part])}
