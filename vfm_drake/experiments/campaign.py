"""Table I: Algorithm 1 over random goals, in worker processes.

Goals are uniform over the object's workspace (area-uniform in the disc of radius
vfm_drake.physics.workspace.workspace_radius_m, phi and psi uniform). Trial k starts at the goal
of trial k - 1, the paper's "initiated from the endpoint of the previous trial" taken as
its intended endpoint: the trials are then independent, each with its own seed, so the
results do not depend on the number of workers (the true endpoint differs from the goal
by the previous trial's error, a millimetre or a degree or two).

The trials run on an experiments.engine Engine (this process, the local pool or Ray) and
each row goes to the CSV as it finishes, with the digest of the run's settings: a run
stopped anyhow continues with ``resume`` (experiments.trial_log).
"""

from __future__ import annotations

import contextlib
import dataclasses as dc
import math

import numpy as np

from vfm_drake.config import InitialState, Scenario, scenario_as_dict
from vfm_drake.config.objects import thin_object_from_params
from vfm_drake.experiments.engine import Engine, run_unordered
from vfm_drake.experiments.trial_log import (
    SETTINGS_FIELD,
    parse_bool,
    read_rows,
    resumed_rows,
    settings_digest,
)
from vfm_drake.io import RowLog, write_csv
from vfm_drake.physics.workspace import workspace_radius_m
from vfm_drake.trial import run_trial

CSV_FIELDS = ("trial", "seed", "start_r_mm", "start_phi_deg", "start_psi_deg", "goal_r_mm",
              "goal_phi_deg", "goal_psi_deg", "position_error_mm", "orientation_error_deg",
              "success", "dropped", "reason", "sim_seconds", "wall_seconds",
              "rotate_psi_deg", "align_psi_deg", "psi_path_deg", SETTINGS_FIELD)
# How a CSV cell reads back (experiments.trial_log.read_rows; the others are floats).
CSV_TYPES = {"trial": int, "seed": int, "success": parse_bool, "dropped": parse_bool,
             "reason": str, SETTINGS_FIELD: str}


@dc.dataclass(frozen=True)
class CampaignJob:
    """One trial: from ``start`` to ``goal`` (r [m], phi, psi [rad]) with the camera's
    ``seed``; ``extra`` holds the row's further columns (robustness: the drawn physics)."""

    scenario: Scenario
    trial: int
    seed: int
    start: tuple
    goal: tuple
    settings: str
    extra: dict = dc.field(default_factory=dict)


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


def campaign_jobs(scenario: Scenario, trials: int, seed: int, *, command: str = "campaign"
                  ) -> list:
    """The trials' CampaignJobs: trial k from pose k to pose k + 1 with the camera seed
    seed * 100003 + k, all with the settings digest of (``command``, scenario, seed)."""
    poses = campaign_poses(scenario, trials, seed)
    settings = settings_digest(command, scenario_as_dict(scenario), seed)
    return [CampaignJob(scenario, k, seed * 100_003 + k, poses[k], poses[k + 1], settings)
            for k in range(trials)]


def _campaign_trial(job: CampaignJob) -> dict:
    """Runs one trial; its CSV row."""
    start, goal = job.start, job.goal
    scenario = dc.replace(job.scenario, initial_state=InitialState(
        r_m=start[0], phi_rad=start[1], psi_rad=start[2]))
    scenario.camera = dc.replace(scenario.camera, seed=job.seed)
    result = run_trial(scenario=scenario, goal=goal)
    return {
        "trial": job.trial, "seed": job.seed,
        "start_r_mm": 1e3 * start[0], "start_phi_deg": math.degrees(start[1]),
        "start_psi_deg": math.degrees(start[2]),
        "goal_r_mm": 1e3 * goal[0], "goal_phi_deg": math.degrees(goal[1]),
        "goal_psi_deg": math.degrees(goal[2]),
        "position_error_mm": 1e3 * result.position_error_m,
        "orientation_error_deg": math.degrees(result.orientation_error_rad),
        "success": result.success, "dropped": result.dropped, "reason": result.reason,
        "sim_seconds": result.sim_seconds, "wall_seconds": result.wall_seconds,
        **_orientation_changes(result), **job.extra, SETTINGS_FIELD: job.settings,
    }


def _orientation_changes(result) -> dict:
    """ROTATE's and ALIGN's signed psi change [deg] and the path of psi: the sum of every
    phase's change in magnitude [deg]."""
    change = result.orientation_change_by_phase_rad
    return {"rotate_psi_deg": math.degrees(change["rotate"]),
            "align_psi_deg": math.degrees(change["align"]),
            "psi_path_deg": math.degrees(sum(abs(v) for v in change.values()))}


def run_trials(*, jobs: list, engine: Engine, fields=CSV_FIELDS, types=CSV_TYPES,
               trial=None, csv_path: str | None = None, resume: bool = False,
               progress=None) -> list:
    """Runs ``jobs`` (CampaignJobs), one trial each by ``trial`` (a module-level function
    of a job giving its row; default the campaign's), on ``engine``; returns their rows
    sorted by trial, read back from ``csv_path`` if given.

    ``csv_path`` gets each row as its trial finishes (vfm_drake.io.RowLog: without
    ``resume`` a previous file is replaced only once the first row is ready), and is
    rewritten sorted by trial at the end. With ``resume`` the trials that have a row there
    are not run again (experiments.trial_log.resumed_rows). ``progress`` gets the fraction
    of ``jobs`` done.
    """
    rows = (resumed_rows(csv_path, fields, types, settings=jobs[0].settings,
                         trials=len(jobs)) if resume else [])
    done = {row["trial"] for row in rows}
    todo = [job for job in jobs if job.trial not in done]
    if progress and rows:
        progress(len(rows) / len(jobs))
    with contextlib.ExitStack() as stack:
        log = (stack.enter_context(RowLog(csv_path, fields, append=resume))
               if csv_path else None)
        for row in stack.enter_context(run_unordered(engine, trial or _campaign_trial, todo)):
            rows.append(row)
            if log is not None:
                log.write(row)
            if progress:
                progress(len(rows) / len(jobs))
    rows.sort(key=lambda row: row["trial"])
    if csv_path:
        write_csv(csv_path, fields, rows)
        rows = read_rows(csv_path, fields, types)
    return rows


def run_campaign(*, scenario: Scenario, trials: int, seed: int = 0, workers: int = 1,
                 engine: Engine | None = None, csv_path: str | None = None,
                 resume: bool = False, progress=None) -> tuple[dict, list]:
    """Table I's ``trials`` on ``engine`` (default: the local pool of ``workers``
    processes, at most one per trial); returns (summary, rows sorted by trial). The CSV
    and ``resume``: run_trials."""
    rows = run_trials(jobs=campaign_jobs(scenario, trials, seed),
                      engine=engine or Engine(workers=workers), csv_path=csv_path,
                      resume=resume, progress=progress)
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
        "orientation_share": _orientation_share(rows),
    }


def _orientation_share(rows: list) -> dict:
    """The shares of the orientation change done by ROTATE and by ALIGN: each phase's
    change in magnitude summed over the trials, over the path of psi so summed (the rest
    is the other phases': the coasts, the translations' and the pauses' drag)."""
    path = sum(row.get("psi_path_deg", 0.0) for row in rows)
    return {name: (sum(abs(row[f"{name}_psi_deg"]) for row in rows) / path if path > 0.0
                   else float("nan")) for name in ("rotate", "align")}
