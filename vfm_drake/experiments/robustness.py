"""Table I under model uncertainty: the campaign's trials (experiments.campaign: the same
goals, starts and camera seeds), each with its physics drawn from the scenario's
``uncertainty`` ranges (config/uncertainty.py; sources in docs/robustness.md).

Trial k's physics comes from its own generator, seeded by (the trial's camera seed,
DRAW_STREAM), so it is the same on every engine and for any number of workers, and a
resumed run draws what the interrupted one would have. The summary holds the campaign's
statistics over all trials and, for each parameter, the success rate and the errors in
BINS equal bins of its range (latency: one bin per whole frame); the parameters the
controller depends on most are those whose bins' success rates differ beyond chance
(chi-square test of independence, p < SIGNIFICANCE), in the order of the spread of their
bins' success rates, and those whose bins' mean errors differ beyond chance (one-way
analysis of variance, p < SIGNIFICANCE), in the order of that spread relative to the mean
error.
"""

from __future__ import annotations

import dataclasses as dc
import math
import os
import tempfile

import numpy as np

from vfm_drake.config import Scenario, thin_object_from_params, validate_scenario
from vfm_drake.config.uncertainty import UNCERTAIN
from vfm_drake.errors import InputError
from vfm_drake.experiments.campaign import CSV_FIELDS as CAMPAIGN_FIELDS
from vfm_drake.experiments.campaign import CSV_TYPES as CAMPAIGN_TYPES
from vfm_drake.experiments.campaign import (
    _campaign_trial,
    campaign_jobs,
    run_trials,
    summarize,
)
from vfm_drake.experiments.engine import Engine
from vfm_drake.experiments.trial_log import SETTINGS_FIELD
from vfm_drake.physics.averaged_calibration import calibrate_averaged, calibration_yaml
from vfm_drake.physics.workspace import workspace_radius_m

# The drawn parameters as reported: CSV column -> (label, how it is drawn: the uncertainty
# field, the factor from SI to the column's unit).
PARAMETERS = {
    "contact_patch_radius_mm": ("contact patch radius [mm]", "contact_patch_radius_m", 1e3),
    "static_friction": ("static friction mu_s", "static_friction", 1.0),
    "kinetic_friction": ("kinetic friction mu_k", "kinetic_friction_ratio", None),
    "grip_force_n": ("grip force f_b [N]", "grip_force_n", 1.0),
    "eccentric_moment_g_mm": ("eccentric moment m l [g mm]", "eccentric_moment_kg_m", 1e6),
    "camera_noise_scale": ("camera noise [x measured]", "camera_noise_scale", 1.0),
    "latency_frames": ("camera latency [frames]", "latency_frames", 1.0),
    "dropout_probability": ("frame dropout probability", "dropout_probability", 1.0),
}
CSV_FIELDS = (*(f for f in CAMPAIGN_FIELDS if f != SETTINGS_FIELD), *PARAMETERS,
              "workspace_mm", SETTINGS_FIELD)
CSV_TYPES = {**CAMPAIGN_TYPES, "latency_frames": int}
# The generator stream of a trial's physics, beside its camera's seed ("rob" in ASCII).
DRAW_STREAM = 0x726F62
BINS = 5
SIGNIFICANCE = 0.01


def draw_physics(scenario: Scenario, rng: np.random.Generator) -> tuple[Scenario, dict]:
    """``scenario`` with its uncertain physics drawn by ``rng`` from its ``uncertainty``
    ranges; returns (the scenario, the drawn values as PARAMETERS' columns)."""
    u = scenario.uncertainty
    value = {name: rng.uniform(*getattr(u, name)) for name in UNCERTAIN
             if name != "latency_frames"}
    value["latency_frames"] = int(rng.integers(u.latency_frames[0], u.latency_frames[1] + 1))
    mu_s = value["static_friction"]
    contact = dc.replace(scenario.contact, contact_patch_radius_m=value["contact_patch_radius_m"],
                         static_friction=mu_s,
                         kinetic_friction=mu_s * value["kinetic_friction_ratio"],
                         grip_force_n=value["grip_force_n"])
    noise = scenario.camera.pose_noise
    camera = dc.replace(
        scenario.camera, latency_frames=value["latency_frames"],
        dropout_probability=value["dropout_probability"],
        pose_noise=dc.replace(
            noise, position_sigma_m=noise.position_sigma_m * value["camera_noise_scale"],
            orientation_sigma_deg=noise.orientation_sigma_deg * value["camera_noise_scale"]))
    drawn = dc.replace(scenario, contact=contact, camera=camera, erm=dc.replace(
        scenario.erm, eccentric_moment_kg_m=value["eccentric_moment_kg_m"]))
    columns = {column: (contact.kinetic_friction if factor is None
                        else value[name] * factor)
               for column, (_, name, factor) in PARAMETERS.items()}
    columns["latency_frames"] = value["latency_frames"]
    return drawn, columns


def robustness_jobs(scenario: Scenario, trials: int, seed: int) -> list:
    """The campaign's jobs with each trial's physics drawn (draw_physics), its start and
    goal distances scaled by its workspace radius over the nominal one (the workspace
    shrinks as the slip threshold rises: a goal is always one the drawn physics can
    reach); InputError if a drawn scenario is not valid (an uncertainty range that
    contradicts another field).
    The averaged model's calibration table is not checked here: _robust_trial makes one
    for the drawn friction."""
    thin_object = thin_object_from_params(scenario.object)
    nominal = workspace_radius_m(scenario, thin_object)
    jobs = []
    for job in campaign_jobs(scenario, trials, seed, command="robustness"):
        drawn, columns = draw_physics(scenario, np.random.default_rng((job.seed, DRAW_STREAM)))
        radius = workspace_radius_m(drawn, thin_object)
        columns["workspace_mm"] = 1e3 * radius
        try:
            validate_scenario(dc.replace(drawn, simulation=dc.replace(
                drawn.simulation, fidelity="cycle")))
        except InputError as e:
            raise InputError(f"uncertainty: trial {job.trial}'s draw is not allowed: {e}") from None
        start, goal = ((min(radius, pose[0] * radius / nominal), *pose[1:])
                       for pose in (job.start, job.goal))
        jobs.append(dc.replace(job, scenario=drawn, start=start, goal=goal, extra=columns))
    return jobs


def _robust_trial(job) -> dict:
    """The campaign's trial; on the averaged model with the drift law calibrated from the
    cycle law for the trial's friction (physics.averaged_calibration, about 0.3 s), in a
    temporary file of the worker's own machine."""
    simulation = job.scenario.simulation
    if simulation.fidelity != "averaged":
        return _campaign_trial(job)
    table = calibrate_averaged(job.scenario.contact, job.scenario.erm)
    fd, path = tempfile.mkstemp(prefix="vfm-averaged-", suffix=".yaml")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(calibration_yaml(table))
        return _campaign_trial(dc.replace(job, scenario=dc.replace(
            job.scenario, simulation=dc.replace(simulation, averaged_calibration_file=path))))
    finally:
        os.unlink(path)


def run_robustness(*, scenario: Scenario, trials: int, seed: int = 0,
                   engine: Engine = Engine(), csv_path: str | None = None,
                   resume: bool = False, progress=None) -> tuple[dict, list]:
    """The ``trials`` on ``engine``; returns (summary, rows sorted by trial). The CSV and
    ``resume``: experiments.campaign.run_trials."""
    rows = run_trials(jobs=robustness_jobs(scenario, trials, seed), engine=engine,
                      fields=CSV_FIELDS, types=CSV_TYPES, trial=_robust_trial,
                      csv_path=csv_path, resume=resume, progress=progress)
    return summarize_robustness(scenario, rows), rows


def parameter_edges(scenario: Scenario, column: str) -> np.ndarray:
    """The bin edges of a parameter's column over its drawn range (BINS equal bins; whole
    frames for the latency)."""
    _, name, factor = PARAMETERS[column]
    low, high = getattr(scenario.uncertainty, name)
    if column == "latency_frames":
        return np.arange(low, high + 2) - 0.5
    if factor is None:  # mu_k: from the smallest ratio of the smallest mu_s to the largest mu_s
        mu_s = scenario.uncertainty.static_friction
        low, high, factor = mu_s[0] * low, mu_s[1] * high, 1.0
    return np.linspace(factor * low, factor * high, BINS + 1)


def _bin_index(values, edges) -> np.ndarray:
    """The bin of each value (the ends included in the first and last bins)."""
    return np.clip(np.searchsorted(edges, values, side="right") - 1, 0, len(edges) - 2)


def _error_stats(rows: list) -> dict:
    kept = [row for row in rows if not row["dropped"]]

    def mean(key):
        return float(np.mean([row[key] for row in kept])) if kept else math.nan

    return {"trials": len(rows),
            "success_rate": (sum(row["success"] for row in rows) / len(rows)) if rows
            else math.nan,
            "position_error_mm": mean("position_error_mm"),
            "orientation_error_deg": mean("orientation_error_deg")}


def parameter_bins(scenario: Scenario, rows: list, column: str) -> list:
    """Per bin of ``column``: its range, trials, success rate and mean errors (over the
    trials that did not drop)."""
    edges = parameter_edges(scenario, column)
    index = _bin_index([row[column] for row in rows], edges)
    return [{"low": float(edges[i]), "high": float(edges[i + 1]),
             **_error_stats([row for row, j in zip(rows, index) if j == i])}
            for i in range(len(edges) - 1)]


def dependence(rows: list, column: str, bins: list) -> dict:
    """How the outcome depends on ``column``: the spread (largest less smallest) of its
    bins' success rates and mean errors, with the p-values that they differ by chance alone:
    a chi-square test of independence of success and bin, and a one-way analysis of
    variance of each error across the bins (over the trials that did not drop; the bins
    hold about as many trials each, where the F test stands unequal variances)."""
    from scipy import stats

    filled = [b for b in bins if b["trials"]]
    wins = np.array([round(b["success_rate"] * b["trials"]) for b in filled])
    table = np.array([wins, [b["trials"] for b in filled] - wins])
    uniform = table.sum(axis=1).min() == 0 or len(filled) < 2
    result = {"success_spread": float(np.ptp([b["success_rate"] for b in filled]))
              if filled else math.nan,
              "success_p": 1.0 if uniform else float(stats.chi2_contingency(table)[1])}
    kept = [row for row in rows if not row["dropped"]]
    index = _bin_index([row[column] for row in kept], [b["low"] for b in bins] + [
        bins[-1]["high"]])
    for name, key in (("position", "position_error_mm"),
                      ("orientation", "orientation_error_deg")):
        groups = [[row[key] for row, j in zip(kept, index) if j == i] for i in range(len(bins))]
        groups = [g for g in groups if g]
        means = [np.mean(g) for g in groups]
        p = (stats.f_oneway(*groups).pvalue if len(groups) > 1
             and sum(len(g) for g in groups) > len(groups) else math.nan)
        result[f"{name}_spread"] = float(np.ptp(means)) if means else math.nan
        result[f"{name}_p"] = float(p) if math.isfinite(p) else 1.0
    return result


def summarize_robustness(scenario: Scenario, rows: list) -> dict:
    """The campaign's summary of all the rows, then per parameter its range, bins and
    dependence, and the parameters the controller depends on most (module docstring)."""
    per_parameter = {}
    for column in PARAMETERS:
        bins = parameter_bins(scenario, rows, column)
        per_parameter[column] = {"label": PARAMETERS[column][0], "bins": bins,
                                 **dependence(rows, column, bins)}
    by_spread = sorted(per_parameter, key=lambda c: -per_parameter[c]["success_spread"])
    means = {name: _error_stats(rows)[f"{name}_error_{unit}"]
             for name, unit in (("position", "mm"), ("orientation", "deg"))}
    return {
        **summarize(scenario, rows),
        "uncertainty": dc.asdict(scenario.uncertainty),
        "parameters": per_parameter,
        "success_depends_most_on": [c for c in by_spread
                                    if per_parameter[c]["success_p"] < SIGNIFICANCE],
        "errors_depend_most_on": sorted(
            (c for c, d in per_parameter.items()
             if min(d["position_p"], d["orientation_p"]) < SIGNIFICANCE),
            key=lambda c: -max(per_parameter[c][f"{name}_spread"] / error
                               for name, error in means.items())),
    }
