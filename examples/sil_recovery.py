"""The calibration's recovery through the SIL, run after run (issue 16, docs/calibration.md).

Each run starts ``vfm-drake sil`` on the hidden gripper (calibration.hidden_gripper; the
object at O) and ``vfm-drake probe --hardware --protocol short`` as two processes on a
udpm ttl=0 URL, then fits the five fields from the defaults and prints each field's error
against the hidden value, the fitted pose delay, the frames the probe logged against the
SIL's, and the machine's load average. ``--load N`` runs N busy processes (a Python
loop each) alongside the SIL and the probe, as a machine shared with other work.

    PYTHONPATH=. python examples/sil_recovery.py --runs 3 --load 1 --keep /tmp/sil
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import tempfile
import time

from vfm_drake.calibration.hidden_gripper import HIDDEN_FIELDS, SIL_SCENARIO_YAML
from vfm_drake.calibration.identify import identify
from vfm_drake.calibration.probe_log import read_probe_log
from vfm_drake.config import load_scenario

SHORT = {"erm.eccentric_moment_kg_m": "ecc", "contact.static_friction": "mu_s",
         "contact.kinetic_friction": "mu_k", "contact.grip_force_n": "grip",
         "contact.contact_patch_radius_m": "patch"}


def _cli(*args):
    return [sys.executable, "-m", "vfm_drake.cli", *args]


def probe_through_the_sil(scenario: str, log: str, url: str) -> None:
    """The SIL and the probe as two processes on ``url``; the probe's log at ``log``."""
    sil = subprocess.Popen(_cli("sil", "--scenario", scenario, "--start", "0", "0", "0",
                                "--lcm-url", url), stdout=subprocess.PIPE, text=True)
    try:
        if "running" not in sil.stdout.readline():
            raise RuntimeError("the SIL did not start")
        subprocess.run(_cli("probe", "--hardware", "--protocol", "short", "--scenario",
                            scenario, "--lcm-url", url, "--log", log), check=True,
                       capture_output=True, timeout=300)
        sil.send_signal(signal.SIGTERM)
        sil.wait(timeout=60)
    finally:
        if sil.poll() is None:
            sil.kill()
            sil.wait()


def busy() -> subprocess.Popen:
    """A process that keeps a core busy until killed."""
    return subprocess.Popen([sys.executable, "-c", "while True: pass"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=1)
    parser.add_argument("--load", type=int, default=0, help="busy processes alongside")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--max-evaluations", type=int, default=60)
    parser.add_argument("--keep", default="", help="a directory to keep the logs in")
    parser.add_argument("--logs", nargs="*", default=[],
                        help="fit these logs instead of probing")
    args = parser.parse_args()
    directory = args.keep or tempfile.mkdtemp(prefix="sil_recovery_")
    os.makedirs(directory, exist_ok=True)
    scenario = os.path.join(directory, "sil.yaml")
    with open(scenario, "w") as f:
        f.write(SIL_SCENARIO_YAML)
    logs = list(args.logs)
    for run in range(args.runs if not logs else 0):
        log = os.path.join(directory, f"sil-{time.strftime('%H%M%S')}-{run}.lcmlog")
        url = f"udpm://239.255.76.67:{24000 + (os.getpid() + run) % 20000}?ttl=0"
        loaders = [busy() for _ in range(args.load)]
        try:
            probe_through_the_sil(scenario, log, url)
            load = os.getloadavg()[0]
        finally:
            for process in loaders:
                process.kill()
                process.wait()
        print(f"probed {log} (load {load:.1f}, {args.load} busy)", flush=True)
        logs.append(log)
    print("| log | " + " | ".join(SHORT.values())
          + " | delay | frames | cost | simulations | seconds |")
    for log in logs:
        probe_log = read_probe_log(log)
        start = time.monotonic()
        result = identify(log=probe_log, scenario=load_scenario(), fields=list(HIDDEN_FIELDS),
                          workers=args.workers, max_evaluations=args.max_evaluations)
        seconds = time.monotonic() - start
        errors = [100 * (e.value / HIDDEN_FIELDS[e.field] - 1.0) for e in result.estimates]
        frames = sum(len(s.times) for s in probe_log.segments)
        expected = sum(round(30 * s.duration_s) for s in probe_log.segments)
        print(f"| {os.path.basename(log)} | " + " | ".join(f"{e:+.1f} %" for e in errors)
              + f" | {1e3 * result.delay.value:.1f} ms | {frames}/{expected} | "
              f"{result.cost_fitted:.0f} | {result.evaluations} | {seconds:.0f} |", flush=True)


if __name__ == "__main__":
    main()
