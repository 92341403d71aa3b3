"""The Table I campaign machinery: goals, per-trial seeds, workers and the CSV."""

import csv
import math

import numpy as np
import pytest

from vfm_drake.config.objects import OBJECT_CATALOGUE
from vfm_drake.experiments.campaign import CSV_FIELDS, campaign_poses, run_campaign
from vfm_drake.physics.workspace import workspace_radius_m


@pytest.fixture
def short(scenario):
    scenario.simulation.fidelity = "averaged"
    scenario.controller.timeout_s = 1.5
    return scenario


def test_goals_are_uniform_over_the_workspace(scenario):
    poses = np.array(campaign_poses(scenario, 4000, seed=3))
    radius = workspace_radius_m(scenario, OBJECT_CATALOGUE["disk"])
    assert np.all(poses[:, 0] <= radius)
    # Area-uniform in the disc: P(r < R/2) = 1/4; phi and psi uniform.
    assert np.mean(poses[:, 0] < radius / 2) == pytest.approx(0.25, abs=0.03)
    for angle in (poses[:, 1], poses[:, 2]):
        assert np.mean(angle > 0) == pytest.approx(0.5, abs=0.03)
        assert np.all(np.abs(angle) <= math.pi)


def test_results_do_not_depend_on_the_number_of_workers(short, tmp_path):
    one, rows_one = run_campaign(scenario=short, trials=3, seed=5, workers=1)
    two, rows_two = run_campaign(scenario=short, trials=3, seed=5, workers=2,
                                 csv_path=str(tmp_path / "rows.csv"))
    keys = ("position_error_mm", "orientation_error_deg", "success", "reason")
    assert [[row[k] for k in keys] for row in rows_one] == [[row[k] for k in keys]
                                                           for row in rows_two]
    assert one["position_error_mm"] == two["position_error_mm"]
    with open(tmp_path / "rows.csv", newline="") as f:
        written = list(csv.DictReader(f))
    assert sorted(int(row["trial"]) for row in written) == [0, 1, 2]
    assert set(written[0]) == set(CSV_FIELDS)
    # Each trial starts at the previous trial's goal.
    for previous, row in zip(rows_one, rows_one[1:]):
        assert row["start_r_mm"] == pytest.approx(previous["goal_r_mm"])
        assert row["start_psi_deg"] == pytest.approx(previous["goal_psi_deg"])
    assert {"object", "translation", "trials", "position_error_mm", "orientation_error_deg",
            "success_rate", "mean_time_to_goal_s", "dropped"} <= set(one)
