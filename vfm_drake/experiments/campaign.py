"""Table I: Algorithm 1 over random goals, in worker processes.

Goals are uniform over the object's workspace (area-uniform in the disc of radius
vfm_drake.physics.workspace.workspace_radius_m, phi and psi uniform). Trial k starts at the goal
of trial k - 1, the paper's "initiated from the endpoint of the previous trial" taken as
its intended endpoint: the trials are then independent, each with its own seed, so the
results do not depend on the number of workers (the true endpoint differs from the goal
by the previous trial's error, a millimetre or a degree or two).
"""

from __future__ import annotations

import contextlib
import dataclasses as dc
import math
import multiprocessing
import os
import signal
import threading
import time

import numpy as np

from vfm_drake.config import InitialState, Scenario
from vfm_drake.config.objects import thin_object_from_params
from vfm_drake.io import RowLog, write_csv
from vfm_drake.physics.workspace import workspace_radius_m
from vfm_drake.trial import run_trial

CSV_FIELDS = ("trial", "seed", "start_r_mm", "start_phi_deg", "start_psi_deg", "goal_r_mm",
              "goal_phi_deg", "goal_psi_deg", "position_error_mm", "orientation_error_deg",
              "success", "dropped", "reason", "sim_seconds", "wall_seconds",
              "rotate_psi_deg", "align_psi_deg", "psi_path_deg")
# How often a worker checks that its parent lives [s].
PARENT_POLL_S = 0.1


def campaign_poses(scenario: Scenario, trials: int, seed: int) -> list:
    """trials + 1 poses (r [m], phi, psi [rad]): the first start, then each goal."""
    rng = np.random.default_rng(seed)
    radius = workspace_radius_m(scenario, thin_object_from_params(scenario.object))
    poses = []
    for _ in range(trials + 1):
        r = radius * math.sqrt(rng.uniform())
        phi, psi = rng.uniform(-math.pi, math.pi, 2)
        poses.append((r, phi, psi))
    return poses


def _campaign_trial(job):
    scenario, trial, seed, start, goal = job
    scenario = dc.replace(scenario, initial_state=InitialState(
        r_m=start[0], phi_rad=start[1], psi_rad=start[2]))
    scenario.camera = dc.replace(scenario.camera, seed=seed)
    result = run_trial(scenario=scenario, goal=goal)
    return {
        "trial": trial, "seed": seed,
        "start_r_mm": 1e3 * start[0], "start_phi_deg": math.degrees(start[1]),
        "start_psi_deg": math.degrees(start[2]),
        "goal_r_mm": 1e3 * goal[0], "goal_phi_deg": math.degrees(goal[1]),
        "goal_psi_deg": math.degrees(goal[2]),
        "position_error_mm": 1e3 * result.position_error_m,
        "orientation_error_deg": math.degrees(result.orientation_error_rad),
        "success": result.success, "dropped": result.dropped, "reason": result.reason,
        "sim_seconds": result.sim_seconds, "wall_seconds": result.wall_seconds,
        **_orientation_changes(result),
    }


def _orientation_changes(result) -> dict:
    """ROTATE's and ALIGN's signed psi change [deg] and the path of psi: the sum of every
    phase's change in magnitude [deg]."""
    change = result.orientation_change_by_phase_rad
    return {"rotate_psi_deg": math.degrees(change["rotate"]),
            "align_psi_deg": math.degrees(change["align"]),
            "psi_path_deg": math.degrees(sum(abs(v) for v in change.values()))}


def run_campaign(*, scenario: Scenario, trials: int, seed: int = 0, workers: int = 1,
                 csv_path: str | None = None, progress=None) -> tuple[dict, list]:
    """Runs the trials on ``workers`` processes (at most one per trial); returns (summary,
    rows sorted by trial).

    ``csv_path``, if given, gets each row as its trial finishes (vfm_drake.io.RowLog: the
    previous file is replaced only once the first row is ready, every row is whole), and
    is rewritten sorted by trial at the end. ``progress`` gets the fraction done.

    The worker processes end with this one: on any exception here (a KeyboardInterrupt,
    the command line's SIGTERM) the pool is terminated before it propagates, workers
    ignore SIGINT (a terminal's Ctrl+C reaches the whole process group: this process
    stops them), and a worker whose parent has died (SIGKILL) exits within
    PARENT_POLL_S.
    """
    poses = campaign_poses(scenario, trials, seed)
    jobs = [(scenario, k, seed * 100_003 + k, poses[k], poses[k + 1]) for k in range(trials)]
    rows = []
    with contextlib.ExitStack() as stack:
        log = stack.enter_context(RowLog(csv_path, CSV_FIELDS)) if csv_path else None
        processes = min(workers, trials)
        if processes > 1:
            pool = stack.enter_context(multiprocessing.get_context("spawn").Pool(
                processes, initializer=_start_worker, initargs=(os.getpid(),)))
            results = pool.imap_unordered(_campaign_trial, jobs)
        else:
            results = map(_campaign_trial, jobs)
        for row in results:
            rows.append(row)
            if log is not None:
                log.write(row)
            if progress:
                progress(len(rows) / trials)
    rows.sort(key=lambda row: row["trial"])
    if csv_path:
        write_csv(csv_path, CSV_FIELDS, rows)
    return summarize(scenario, rows), rows


def _start_worker(parent_pid: int) -> None:
    """A worker's start: SIGINT ignored (the parent stops the pool) and a thread that ends
    the process once ``parent_pid`` is no longer its parent (the parent died)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)

    def watch():
        while os.getppid() == parent_pid:
            time.sleep(PARENT_POLL_S)
        os._exit(1)

    threading.Thread(target=watch, name="parent-watch", daemon=True).start()


def summarize(scenario: Scenario, rows: list) -> dict:
    """Table I's statistics over the rows (errors over all trials that did not drop)."""
    kept = [row for row in rows if not row["dropped"]]
    position = np.array([row["position_error_mm"] for row in kept])
    orientation = np.array([row["orientation_error_deg"] for row in kept])
    successes = [row for row in rows if row["success"]]

    def stats(values):
        if len(values) == 0:
            return {"mean": float("nan"), "std": float("nan")}
        return {"mean": float(values.mean()), "std": float(values.std())}

    return {
        "object": scenario.object.name,
        "translation": scenario.controller.translation,
        "kick_short_way": scenario.controller.kick_short_way,
        "trials": len(rows),
        "position_error_mm": stats(position),
        "orientation_error_deg": stats(orientation),
        "success_rate": len(successes) / len(rows) if rows else float("nan"),
        "mean_time_to_goal_s": (float(np.mean([row["sim_seconds"] for row in successes]))
                                if successes else float("nan")),
        "dropped": sum(1 for row in rows if row["dropped"]),
        "orientation_share": _orientation_share(rows),
    }


def _orientation_share(rows: list) -> dict:
    """The shares of the orientation change done by ROTATE and by ALIGN: each phase's
    change in magnitude summed over the trials, over the path of psi so summed (the rest
    is the other phases': the coasts, the translations' and the pauses' drag)."""
    path = sum(row.get("psi_path_deg", 0.0) for row in rows)
    return {name: (sum(abs(row[f"{name}_psi_deg"]) for row in rows) / path if path > 0.0
                   else float("nan")) for name in ("rotate", "align")}
