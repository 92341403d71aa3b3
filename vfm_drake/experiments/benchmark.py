"""The speed benchmark: real-time factors of both fidelities with the compiled and the python
kernels, side by side in one run, with the machine it ran on. A benchmark, never a test:
these machines are shared and noisy, so each figure is the best of a few runs, taken in
turn with its counterpart, and the load average is recorded.

- compile: the first-use compile time of each fidelity's block loop, of the pose
  filter's kernels and of the supervisor's in a fresh process with an empty numba cache,
  and the time to load them from that cache in the next process (experiments.first_use).
- open_loop: the ``drift`` job, the disk from rest at O, the shaft along +x, the motor at
  240 Hz (the paper's constant-drive translation), through the whole station with its
  logger and drop monitor (experiments.open_loop); 3 s of the cycle model, 60 s averaged.
- closed_loop: the Quick start, ``vfm-drake manipulate`` (trial.run_trial: the disk
  from (10 mm, -30 deg, 0) to (15 mm, 60 deg, 45 deg)), with its result, which must not
  depend on the kernels.
- campaign: the wall time of a Table I campaign (experiments.campaign.run_campaign) of
  the disk on the given workers, its summary, and the time spent outside the trials'
  simulations (worker start-up, imports, building the diagrams).
- peer: the paper's eqs. 11-13 with the averaged law's drive and no resistance, written as
  a script would (scipy.integrate.solve_ivp, the drive interpreted), over the same drift
  as the averaged fidelity with ``averaged_resistance: none``, until the same drop.
- sil: ``vfm-drake sil`` with its default rendered camera, with each renderer
  (experiments.sil_benchmark): the real-time factor it keeps, the status
  and camera rates received, its CPU seconds per simulated second.
"""

from __future__ import annotations

import math
import os
import platform
import statistics
import tempfile
import time
from importlib.metadata import PackageNotFoundError, version

import numpy as np

from vfm_drake.config import InitialState, load_scenario
from vfm_drake.config.objects import thin_object_from_params
from vfm_drake.experiments.campaign import run_campaign
from vfm_drake.experiments.first_use import compile_times
from vfm_drake.experiments.open_loop import simulate_open_loop
from vfm_drake.experiments.sil_benchmark import sil_rates
from vfm_drake.physics.averaged import AveragedContactLaw, load_calibration
from vfm_drake.trial import run_trial

CYCLE_SECONDS = 3.0
AVERAGED_SECONDS = 60.0
FREQUENCY_HZ = 240.0
KERNELS = ("compiled", "python")
FIDELITIES = ("cycle", "averaged")
QUICK_START = ((0.010, math.radians(-30.0), 0.0), (0.015, math.radians(60.0), math.radians(45.0)))
# The python cycle campaign would take hours: not run by default.
CAMPAIGNS = (("averaged", "compiled"), ("averaged", "python"), ("cycle", "compiled"))
TARGETS = {"open_loop_cycle": 300.0, "open_loop_averaged": 1000.0, "closed_loop_cycle": 100.0,
           "closed_loop_averaged": 300.0, "campaign_averaged_wall_s": 15.0,
           "campaign_cycle_wall_s": 90.0, "quick_start_wall_s": 0.5, "sil_status_rate_hz": 95.0}
# The SIL's LCM: multicast on this host only, on a port of this process's own (sil_url).
SIL_GROUP, SIL_FIRST_PORT, SIL_PORTS = "239.255.76.67", 7700, 20000


def sil_url(pid: int | None = None) -> str:
    """The SIL benchmark's LCM URL: multicast on this host only (ttl=0), on a port given by
    the process id ``pid`` (default this process's), away from the LCM default 7667: a
    SIL of another session (or ``vfm-drake sil`` on its default URL) running meanwhile
    would add its messages to the rates counted (the status and camera rates read double
    when two run at once)."""
    pid = os.getpid() if pid is None else pid
    return f"udpm://{SIL_GROUP}:{SIL_FIRST_PORT + pid % SIL_PORTS}?ttl=0"


def machine_description() -> dict:
    """Processor, core count, load, platform and the versions that set the speed."""
    processor = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    processor = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    versions = {}
    for package in ("drake", "numba", "numpy", "scipy"):
        try:
            versions[package] = version(package)
        except PackageNotFoundError:
            versions[package] = None
    return {"processor": processor, "cpus": os.cpu_count(), "platform": platform.platform(),
            "python": platform.python_version(), **versions,
            "load_average": list(os.getloadavg())}


def _scenario(fidelity: str, kernels: str, **simulation):
    scenario = load_scenario()
    scenario.simulation.fidelity = fidelity
    scenario.simulation.kernels = kernels
    for name, value in simulation.items():
        setattr(scenario.simulation, name, value)
    return scenario


def open_loop_realtime_factor(fidelity: str, kernels: str, seconds: float,
                              scenario=None) -> float:
    """Simulated seconds per wall second of the drift job (the kernels already loaded), in
    ``scenario`` if given, else the default one."""
    scenario = scenario or _scenario(fidelity, kernels)
    simulate_open_loop(scenario=scenario, frequency_hz=FREQUENCY_HZ, seconds=0.01,
                       alpha_rad=0.0)  # compile or load the kernels, outside the timing
    result = simulate_open_loop(scenario=scenario, frequency_hz=FREQUENCY_HZ,
                                seconds=seconds, alpha_rad=0.0)
    return result.sim_seconds / result.wall_seconds


def closed_loop_run(fidelity: str, kernels: str, timeout_s: float | None = None) -> dict:
    """The Quick start: its real-time factor, this process's CPU seconds for the trial
    (the diagram's building included: the figure a loaded machine does not distort), and
    its result."""
    scenario = _scenario(fidelity, kernels)
    start, goal = QUICK_START
    scenario.initial_state = InitialState(r_m=start[0], phi_rad=start[1], psi_rad=start[2])
    if timeout_s is not None:
        scenario.controller.timeout_s = timeout_s
    cpu = time.process_time()
    result = run_trial(scenario=scenario, goal=goal)
    return {"realtime_factor": result.sim_seconds / result.wall_seconds,
            "sim_seconds": result.sim_seconds, "wall_seconds": result.wall_seconds,
            "cpu_seconds": time.process_time() - cpu,  # building included; load-proof
            "reason": result.reason, "position_error_mm": 1e3 * result.position_error_m,
            "orientation_error_deg": math.degrees(result.orientation_error_rad)}


def campaign_run(fidelity: str, kernels: str, trials: int, workers: int) -> dict:
    """A Table I campaign of the disk (seed 0): wall time, summary, and the wall time not
    spent simulating trials (workers x wall - the trials' own wall seconds)."""
    scenario = _scenario(fidelity, kernels)
    scenario.object.name = "disk"
    start = time.perf_counter()
    summary, rows = run_campaign(scenario=scenario, trials=trials, seed=0, workers=workers)
    wall = time.perf_counter() - start
    in_trials = sum(row["wall_seconds"] for row in rows)
    return {"wall_seconds": wall, "sim_seconds": sum(row["sim_seconds"] for row in rows),
            "trial_wall_seconds": in_trials,
            "outside_trials_seconds": max(0.0, min(workers, trials) * wall - in_trials),
            "position_error_mm": summary["position_error_mm"],
            "orientation_error_deg": summary["orientation_error_deg"],
            "success_rate": summary["success_rate"], "dropped": summary["dropped"]}


def _peer_drift():
    """Eqs. 11-13 in Cartesian form (M x'' = F cos alpha, M y'' = F sin alpha,
    I psi'' = -(x F_y - y F_x), alpha = 0) with the averaged law's drive F(F_0(r), w) and
    the rotor's first-order spin-up, from rest at O, integrated by solve_ivp until the
    drive stops: f_d(r) has grown until eq. 9 fails (the averaged model then brakes the
    disk by friction, which eqs. 11-13 leave out). Returns (solution, wall seconds)."""
    from scipy.integrate import solve_ivp

    scenario = load_scenario()
    sim = scenario.simulation
    disk = thin_object_from_params(scenario.object)
    law = AveragedContactLaw(disk, scenario.contact, scenario.erm, sim.averaged_time_step_s,
                             load_calibration(sim.averaged_calibration_file), resistive=False)
    mass, inertia = disk.mass_kg, disk.rotational_inertia_kg_m2
    target, tau = 2.0 * math.pi * FREQUENCY_HZ, scenario.erm.spin_up_time_constant_s
    moment, threshold = law.averaged.eccentric_moment, law.averaged.threshold

    def rates(t, s):
        x, y, psi, vx, vy, w, speed = s
        force = law.drive_and_resistance(law.mean_load(math.hypot(x, y)), speed)[0]
        return [vx, vy, w, force / mass, 0.0, y * force / inertia, (target - speed) / tau]

    def drive_stops(t, s):  # the amplitude ratio of eq. 9 over its threshold, falling
        return moment * s[6] ** 2 / law.mean_load(math.hypot(s[0], s[1])) - threshold

    drive_stops.terminal, drive_stops.direction = True, -1.0
    start = time.perf_counter()
    solution = solve_ivp(rates, (0.0, AVERAGED_SECONDS), [0.0] * 7, rtol=1e-9, atol=1e-12,
                         events=drive_stops, dense_output=True)
    return solution, time.perf_counter() - start


def peer_run(repeats: int) -> dict:
    """solve_ivp of eqs. 11-13 against the averaged fidelity without resistance over the
    same drift, with both kernels: the best real-time factors of ``repeats`` runs, and the
    largest distance between the trajectories."""
    walls = []
    for _ in range(repeats):
        solution, wall = _peer_drift()
        walls.append(wall)
    drift = float(solution.t[-1])
    out = {"sim_seconds": drift, "solve_ivp_realtime_factor": drift / min(walls),
           "solve_ivp_rhs_evaluations": int(solution.nfev)}
    for kernels in KERNELS:
        scenario = _scenario("averaged", kernels, averaged_resistance="none")
        factors = [open_loop_realtime_factor("averaged", kernels, drift, scenario=scenario)
                   for _ in range(repeats)]
        out[f"averaged_none_{kernels}_realtime_factor"] = max(factors)
    result = simulate_open_loop(scenario=scenario, frequency_hz=FREQUENCY_HZ, seconds=drift,
                                alpha_rad=0.0)
    xy = result.cartesian()[:, :2] - solution.sol(result.times)[:2].T
    out["max_difference_mm"] = 1e3 * float(np.max(np.hypot(*xy.T)))
    out["drift_mm"] = 1e3 * float(math.hypot(*solution.y[:2, -1]))
    return out


# run_benchmark's options and their defaults.
DEFAULTS = {
    "cycle_seconds": CYCLE_SECONDS, "averaged_seconds": AVERAGED_SECONDS,
    "repeats": 3, "open_loop_repeats": 7,  # runs per figure (the best; the loops' median)
    "closed_loop_repeats": 7,
    "closed_loop": True,
    "closed_loop_timeout_s": None,  # None: the scenario's
    "trials": 100, "workers": 2,    # the campaigns; 0 trials: none
    "campaigns": CAMPAIGNS,         # (fidelity, kernels) pairs
    "peer": True, "compile_time": True,
    "sil_seconds": 10.0,            # each SIL run, simulated [s]; 0: no SIL
    "sil_renderers": ("sprite", "vtk"),
    "progress": None,               # gets a line before each part
}


def run_benchmark(**options) -> dict:
    """All figures in one dict with fixed keys (a part not run is None); ``options`` as in
    DEFAULTS. Real-time factors are the best of ``repeats`` runs (``open_loop_repeats`` and
    ``closed_loop_repeats`` for the open and closed loops, whose median is given too),
    compiled and python in turn."""
    unknown = set(options) - set(DEFAULTS)
    if unknown:
        raise TypeError(f"run_benchmark: unknown options {sorted(unknown)}")
    o = {**DEFAULTS, **options}
    say = o["progress"] or (lambda text: None)
    seconds = {"cycle": o["cycle_seconds"], "averaged": o["averaged_seconds"]}
    repeats, trials, workers = o["repeats"], o["trials"], o["workers"]
    out = {"machine": machine_description(), "targets": TARGETS, "compile": None,
           "open_loop": {}, "closed_loop": {}, "campaign": None, "peer": None, "sil": None}
    if o["compile_time"]:
        say("compiling the kernels in fresh processes (cold, then from the cache) ...")
        out["compile"] = compile_times()
    for fidelity in FIDELITIES:
        say(f"open loop: {seconds[fidelity]:g} s of the {fidelity} model, "
            f"{o['open_loop_repeats']} x each kernels ...")
        samples = {k: [] for k in KERNELS}
        for _ in range(o["open_loop_repeats"]):
            for kernels in KERNELS:
                samples[kernels].append(open_loop_realtime_factor(fidelity, kernels,
                                                                  seconds[fidelity]))
        out["open_loop"][fidelity] = {
            "sim_seconds": seconds[fidelity], **{k: max(samples[k]) for k in KERNELS},
            "ratio": max(samples["compiled"]) / max(samples["python"]),
            "median": {k: statistics.median(samples[k]) for k in KERNELS},
            "samples": samples}
    for fidelity in FIDELITIES:
        out["closed_loop"][fidelity] = None
        if o["closed_loop"]:
            say(f"closed loop: the Quick start, {fidelity} model, "
                f"{o['closed_loop_repeats']} x each kernels ...")
            runs, samples = {}, {k: [] for k in KERNELS}
            for _ in range(o["closed_loop_repeats"]):  # the same trial: keep the fastest
                for kernels in KERNELS:
                    run = closed_loop_run(fidelity, kernels, o["closed_loop_timeout_s"])
                    samples[kernels].append(run["realtime_factor"])
                    if kernels not in runs or (run["realtime_factor"]
                                               > runs[kernels]["realtime_factor"]):
                        runs[kernels] = run
            runs["ratio"] = (runs["compiled"]["realtime_factor"]
                             / runs["python"]["realtime_factor"])
            runs["median"] = {k: statistics.median(samples[k]) for k in KERNELS}
            runs["samples"] = samples
            out["closed_loop"][fidelity] = runs
    if trials > 0:
        out["campaign"] = {"trials": trials, "workers": workers,
                           **{f: {k: None for k in KERNELS} for f in FIDELITIES}}
        for fidelity, kernels in o["campaigns"]:
            say(f"campaign: {trials} trials of the disk, {fidelity} model, {kernels} "
                f"kernels, {workers} workers ...")
            out["campaign"][fidelity][kernels] = campaign_run(fidelity, kernels, trials,
                                                              workers)
    if o["peer"]:
        say("peer: eqs. 11-13 by scipy.integrate.solve_ivp against the averaged model "
            "without resistance ...")
        out["peer"] = peer_run(max(repeats, 5))
    if o["sil_seconds"] > 0:
        say(f"sil: {o['sil_seconds']:g} s with each camera renderer "
            f"({', '.join(o['sil_renderers'])}) ...")
        with tempfile.TemporaryDirectory() as workdir:
            out["sil"] = sil_rates(url=sil_url(), seconds=o["sil_seconds"], workdir=workdir,
                                   renderers=o["sil_renderers"])
    out["machine"]["load_average_after"] = list(os.getloadavg())
    return out


def format_benchmark(out: dict) -> str:
    """The figures as a table, the compiled kernels beside the python ones."""
    lines = []
    compiled = out["compile"]
    if compiled and compiled["cold_seconds"]:
        lines.append("first use (compile): " + ", ".join(
            f"{f} {compiled['cold_seconds'][f]:.1f} s cold, {compiled['warm_seconds'][f]:.2f} s"
            " from the cache" for f in compiled["cold_seconds"])
            + f" (numba's import {compiled['numba_import_seconds']:.2f} s)")
    lines.append(f"{'x real time':<30}{'compiled':>10}{'python':>10}{'ratio':>8}{'target':>8}")
    for part in ("open_loop", "closed_loop"):
        for fidelity in FIDELITIES:
            row = out[part].get(fidelity)
            if not row:
                continue
            c, p = (row[k] if part == "open_loop" else row[k]["realtime_factor"]
                    for k in KERNELS)
            lines.append(f"{part.replace('_', ' ') + ', ' + fidelity:<30}{c:>10.1f}{p:>10.1f}"
                         f"{row['ratio']:>8.1f}{out['targets'][part + '_' + fidelity]:>8.0f}")
    for part in ("open_loop", "closed_loop"):
        for fidelity, row in out[part].items():
            if row:
                lines.append(f"{part.replace('_', ' ')}, {fidelity}, the median of "
                             f"{len(row['samples']['compiled'])} runs (above: the best): "
                             f"{row['median']['compiled']:.1f} compiled, "
                             f"{row['median']['python']:.1f} python")
    campaign = out["campaign"]
    if campaign:
        for fidelity in FIDELITIES:
            for kernels in KERNELS:
                run = campaign[fidelity][kernels]
                if run:
                    lines.append(
                        f"campaign, {fidelity}, {kernels}: {campaign['trials']} trials on "
                        f"{campaign['workers']} workers in {run['wall_seconds']:.1f} s "
                        f"({run['outside_trials_seconds']:.1f} s outside the trials); "
                        f"{run['position_error_mm']['mean']:.2f} +- "
                        f"{run['position_error_mm']['std']:.2f} mm, "
                        f"{run['orientation_error_deg']['mean']:.2f} +- "
                        f"{run['orientation_error_deg']['std']:.2f} deg")
    peer = out["peer"]
    if peer:
        lines.append(
            f"peer, eqs. 11-13 by solve_ivp: {peer['solve_ivp_realtime_factor']:.1f} x real "
            f"time ({peer['solve_ivp_rhs_evaluations']} evaluations) vs the averaged model "
            f"without resistance {peer['averaged_none_compiled_realtime_factor']:.1f} x "
            f"compiled, {peer['averaged_none_python_realtime_factor']:.1f} x python, over "
            f"the {peer['drift_mm']:.1f} mm drift until the drive stops; trajectories "
            f"within {peer['max_difference_mm']:.3f} mm")
    quick_start = (out["closed_loop"].get("cycle") or {}).get("compiled")
    if quick_start:
        lines.append(f"the Quick start: {quick_start['wall_seconds']:.2f} s of simulation "
                     f"wall ({quick_start['cpu_seconds']:.2f} CPU s with the building) for "
                     f"{quick_start['sim_seconds']:.1f} s simulated (target "
                     f"{out['targets']['quick_start_wall_s']:g} s)")
    for renderer, run in (out["sil"] or {}).items():
        lines.append(f"sil, {renderer} camera: {run['real_time_factor']:.2f} x real time, "
                     f"status {run['status_rate_hz']:.0f} Hz, camera "
                     f"{run['camera_rate_hz']:.0f} Hz, "
                     f"{run['cpu_seconds_per_sim_second']:.2f} CPU s per simulated s")
    m = out["machine"]
    lines.append(f"on {m['processor']} ({m['cpus']} cpus), load "
                 f"{m['load_average'][0]:.2f} -> {m['load_average_after'][0]:.2f}; python "
                 f"{m['python']}, drake {m['drake']}, numba {m['numba']}")
    return "\n".join(lines)
