"""The robustness study: each trial's physics drawn from the scenario's uncertainty ranges
(in range, mu_k <= mu_s, the same for the same seed), its goals inside the drawn physics'
workspace, the ranges checked like every field, the dependence analysis naming what the
success truly depends on and nothing else, and the command's files."""

import csv
import dataclasses as dc
import json

import numpy as np
import pytest

from vfm_drake.cli import main
from vfm_drake.config import load_scenario, thin_object_from_params
from vfm_drake.config.uncertainty import UNCERTAIN
from vfm_drake.errors import InputError
from vfm_drake.experiments.robustness import (
    CSV_FIELDS,
    PARAMETERS,
    draw_physics,
    robustness_jobs,
    summarize_robustness,
)
from vfm_drake.physics.workspace import workspace_radius_m


def test_the_drawn_physics_lies_in_the_scenario_s_ranges(scenario):
    u = scenario.uncertainty
    draws = [draw_physics(scenario, np.random.default_rng(k))[0] for k in range(300)]
    for values, (low, high) in (
            ([d.contact.contact_patch_radius_m for d in draws], u.contact_patch_radius_m),
            ([d.contact.static_friction for d in draws], u.static_friction),
            ([d.contact.grip_force_n for d in draws], u.grip_force_n),
            ([d.erm.eccentric_moment_kg_m for d in draws], u.eccentric_moment_kg_m),
            ([d.camera.dropout_probability for d in draws], u.dropout_probability),
            ([d.camera.latency_frames for d in draws], u.latency_frames)):
        assert low <= min(values) and max(values) <= high
        assert min(values) < low + 0.1 * (high - low) and max(values) > high - 0.1 * (high - low)
    assert {d.camera.latency_frames for d in draws} == set(range(u.latency_frames[0],
                                                                 u.latency_frames[1] + 1))
    for d in draws:
        ratio = d.contact.kinetic_friction / d.contact.static_friction
        assert u.kinetic_friction_ratio[0] <= ratio <= u.kinetic_friction_ratio[1]
        scale = d.camera.pose_noise.position_sigma_m / scenario.camera.pose_noise.position_sigma_m
        assert scale == pytest.approx(d.camera.pose_noise.orientation_sigma_deg
                                      / scenario.camera.pose_noise.orientation_sigma_deg)
        assert u.camera_noise_scale[0] <= scale <= u.camera_noise_scale[1]
    # Nothing else changes.
    assert dc.replace(draws[0], contact=scenario.contact, erm=scenario.erm,
                      camera=scenario.camera) == scenario


def test_trials_draw_the_same_physics_for_the_same_seed_and_reach_their_goals(scenario):
    first, again = robustness_jobs(scenario, 20, seed=2), robustness_jobs(scenario, 20, seed=2)
    assert [job.extra for job in first] == [job.extra for job in again]
    assert len({job.extra["grip_force_n"] for job in first}) == 20
    thin_object = thin_object_from_params(scenario.object)
    for job in first:
        radius = workspace_radius_m(job.scenario, thin_object)
        assert job.start[0] <= radius and job.goal[0] <= radius


@pytest.mark.parametrize("override, message", [
    ("{uncertainty: {grip_force_n: [0.8, 0.3]}}", r"uncertainty\.grip_force_n .*low <= high"),
    ("{uncertainty: {static_friction: [0.5, 3.0]}}",
     r"uncertainty\.static_friction = \[0\.5, 3\.0\] .*each in \[0\.01, 2\]"),
    ("{uncertainty: {latency_frames: [0]}}", r"uncertainty\.latency_frames .*\[low, high\]"),
    ("{uncertainty: {kinetic_friction_ratio: [0.5, 1.2]}}",
     r"uncertainty\.kinetic_friction_ratio .*mu_k <= mu_s"),
])
def test_a_bad_range_is_refused_naming_it(override, message):
    with pytest.raises(InputError, match=message):
        load_scenario(overrides=[override])


def test_a_draw_contradicting_another_field_is_refused(scenario):
    scenario.uncertainty.contact_patch_radius_m = [0.001, 0.02]  # beyond the 8 mm finger
    with pytest.raises(InputError, match=r"uncertainty: trial \d+'s draw .*contact_patch"):
        robustness_jobs(scenario, 30, seed=0)


def _rows(scenario, n, success_of):
    """``n`` synthetic rows with every parameter uniform over its range and the success
    (and the errors) as ``success_of(row, rng)`` says."""
    rng = np.random.default_rng(0)
    rows = []
    for k in range(n):
        _, columns = draw_physics(scenario, np.random.default_rng((k, 1)))
        row = {**columns, "trial": k, "dropped": False, "sim_seconds": 10.0}
        row["success"] = success_of(row, rng)
        row["position_error_mm"] = 0.5 if row["success"] else 3.0
        row["orientation_error_deg"] = 0.5 + rng.uniform()
        rows.append(row)
    return rows


def test_the_analysis_names_what_the_success_depends_on_and_nothing_else(scenario):
    rows = _rows(scenario, 600, lambda row, rng: bool(row["grip_force_n"] < 0.6
                                                      or rng.uniform() < 0.3))
    summary = summarize_robustness(scenario, rows)
    assert summary["success_depends_most_on"] == ["grip_force_n"]
    assert summary["errors_depend_most_on"] == ["grip_force_n"]
    bins = summary["parameters"]["grip_force_n"]["bins"]
    assert [b["success_rate"] for b in bins[:3]] == [1.0, 1.0, 1.0]
    assert bins[-1]["success_rate"] == pytest.approx(0.3, abs=0.12)
    assert sum(b["trials"] for b in bins) == 600
    chance = summarize_robustness(scenario, _rows(scenario, 600,
                                                  lambda row, rng: bool(rng.uniform() < 0.8)))
    assert chance["success_depends_most_on"] == chance["errors_depend_most_on"] == []


def test_the_command_writes_its_rows_summary_and_figure(tmp_path):
    files = {name: tmp_path / name for name in ("rows.csv", "summary.json", "figure.png")}
    assert main(["robustness", "--trials", "2", "--timeout-s", "0.5", "--csv",
                 str(files["rows.csv"]), "--json", str(files["summary.json"]), "--plot",
                 str(files["figure.png"]), "--quiet"]) == 0
    with open(files["rows.csv"], newline="") as f:
        rows = list(csv.DictReader(f))
    assert [row["trial"] for row in rows] == ["0", "1"] and tuple(rows[0]) == CSV_FIELDS
    summary = json.loads(files["summary.json"].read_text())
    assert set(summary["parameters"]) == set(PARAMETERS)
    assert summary["trials"] == 2 and set(summary["uncertainty"]) == set(UNCERTAIN)
    assert files["figure.png"].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # Resumed with every trial done: nothing runs again, the record stays as it was.
    before = files["rows.csv"].read_text()
    assert main(["robustness", "--trials", "2", "--timeout-s", "0.5", "--csv",
                 str(files["rows.csv"]), "--resume", "--quiet"]) == 0
    assert files["rows.csv"].read_text() == before
