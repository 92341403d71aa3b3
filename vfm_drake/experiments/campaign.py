"""Table I: Algorithm 1 over random goals, in worker processes.

Goals are uniform over the object's workspace (area-uniform in the disc of radius
vfm_drake.physics.workspace.workspace_radius_m, phi and psi uniform). Trial k starts at the goal
of trial k - 1, the paper's "initiated from the endpoint of the previous trial" taken as
its intended endpoint: the trials are then independent, each with its own seed, so the
results do not depend on the number of workers (the true endpoint differs from the goal
by the previous trial's error, a millimetre or a degree or two).
"""

from __future__ import annotations

import dataclasses as dc
import math
import multiprocessing

import numpy as np

from vfm_drake.config import InitialState, Scenario
from vfm_drake.config.objects import thin_object_from_params
from vfm_drake.io import write_csv
from vfm_drake.physics.workspace import workspace_radius_m
from vfm_drake.trial import run_trial

CSV_FIELDS = ("trial", "seed", "start_r_mm", "start_phi_deg", "start_psi_deg", "goal_r_mm",
              "goal_phi_deg", "goal_psi_deg", "position_error_mm", "orientation_error_deg",
              "success", "dropped", "reason", "sim_seconds", "wall_seconds")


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
    }


def run_campaign(*, scenario: Scenario, trials: int, seed: int = 0, workers: int = 1,
                 csv_path: str | None = None, progress=None) -> tuple[dict, list]:
    """Runs the trials on ``workers`` processes; returns (summary, rows sorted by trial).

    ``csv_path``, if given, is rewritten (atomically, sorted by trial) each time a trial
    finishes, so an interrupted campaign keeps what it had. ``progress`` gets the
    fraction done.
    """
    poses = campaign_poses(scenario, trials, seed)
    jobs = [(scenario, k, seed * 100_003 + k, poses[k], poses[k + 1]) for k in range(trials)]
    rows = []

    def record(row):
        rows.append(row)
        rows.sort(key=lambda row: row["trial"])
        if csv_path:
            write_csv(csv_path, CSV_FIELDS, rows)
        if progress:
            progress(len(rows) / trials)

    if csv_path:
        write_csv(csv_path, CSV_FIELDS, rows)
    if workers > 1:
        with multiprocessing.get_context("spawn").Pool(workers) as pool:
            for row in pool.imap_unordered(_campaign_trial, jobs):
                record(row)
    else:
        for job in jobs:
            record(_campaign_trial(job))
    return summarize(scenario, rows), rows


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
    }
