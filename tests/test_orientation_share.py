"""The orientation change by phase (trial.py) and its shares in the campaign's summary."""

import math

import numpy as np
import pytest

from vfm_drake.config import InitialState
from vfm_drake.experiments.campaign import run_campaign
from vfm_drake.trial import run_trial


def test_the_phases_changes_add_up_to_the_turn_made(scenario):
    """Every log step counts to one phase: the per-phase changes of psi sum to the true
    psi's turn from start to end; a trial that must turn 150 degrees at O does most of
    it in ROTATE and ALIGN."""
    scenario.simulation.fidelity = "averaged"
    scenario.initial_state = InitialState(r_m=0.005, phi_rad=0.3, psi_rad=0.0)
    result = run_trial(scenario=scenario, goal=(0.005, 0.3, math.radians(150.0)))
    change = result.orientation_change_by_phase_rad
    psi = np.unwrap(result.states[:, 2])
    assert sum(change.values()) == pytest.approx(psi[-1] - psi[0], abs=1e-9)
    assert change["rotate"] + change["align"] == pytest.approx(psi[-1] - psi[0],
                                                               abs=math.radians(75.0))


def test_the_campaign_reports_the_shares_of_rotate_and_align(scenario):
    scenario.simulation.fidelity = "averaged"
    summary, rows = run_campaign(scenario=scenario, trials=2, seed=1)
    share = summary["orientation_share"]
    assert 0.0 <= share["rotate"] and 0.0 <= share["align"]
    assert share["rotate"] + share["align"] <= 1.0 + 1e-12
    path = sum(row["psi_path_deg"] for row in rows)
    assert share["rotate"] == pytest.approx(sum(abs(row["rotate_psi_deg"]) for row in rows)
                                            / path)
