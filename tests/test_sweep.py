"""The frequency sweep: what the drift and the rotation runs must show."""

import csv
import json

import numpy as np
import pytest

from vfm_drake.cli import main
from vfm_drake.config.cyclic_radius import PAPER_CYCLIC_RADIUS_M
from vfm_drake.config.objects import OBJECT_CATALOGUE
from vfm_drake.experiments.sweep import sweep_frequency
from vfm_drake.physics.contact import slip_threshold_frequency_hz


def test_drift_rises_with_frequency_and_pulses_drift_less(scenario):
    """Zero below eq. 9's threshold; above it the drift rises with frequency, and the
    pulsed drive, powered half the time and spinning up each pulse, drifts less."""
    threshold = slip_threshold_frequency_hz(OBJECT_CATALOGUE["disk"], scenario.contact,
                                            scenario.erm)
    rows = sweep_frequency(scenario=scenario, frequencies_hz=[0.9 * threshold, 200.0, 280.0],
                           duty_cycle=0.5, pulse_period_s=0.1, drift_seconds=0.6,
                           rotation_seconds=1.0)
    assert abs(rows[0]["drift_mm_s"]) < 1e-9 and abs(rows[0]["drift_duty_mm_s"]) < 1e-9
    assert 0 < rows[1]["drift_mm_s"] < rows[2]["drift_mm_s"]
    for row in rows[1:]:
        assert 0 < row["drift_duty_mm_s"] < row["drift_mm_s"]


def test_below_the_threshold_the_com_stays_at_r_c(scenario):
    """Well below eq. 9's threshold at r_c the contact cannot slide: whatever the turning
    shaft does to the object (it can only carry it round O), r stays at r_c (there no
    circle holds: the paper's 7.75 mm)."""
    threshold = slip_threshold_frequency_hz(OBJECT_CATALOGUE["disk"], scenario.contact,
                                            scenario.erm, 0.0)
    rows = sweep_frequency(scenario=scenario, frequencies_hz=[0.7 * threshold],
                           duty_cycle=0.5, pulse_period_s=0.1, drift_seconds=0.2,
                           rotation_seconds=1.5)
    assert rows[0]["r_c_mm"] == pytest.approx(1e3 * PAPER_CYCLIC_RADIUS_M)
    assert rows[0]["mean_r_mm"] == pytest.approx(rows[0]["r_c_mm"], abs=0.05)


def test_sweep_frequency_command_writes_json_csv_and_plot(tmp_path):
    paths = {name: tmp_path / f"sweep.{name}" for name in ("json", "csv", "png")}
    assert main(["sweep-frequency", "--frequencies-hz", "150", "240", "--drift-seconds",
                 "0.3", "--rotation-seconds", "1.0", "--json", str(paths["json"]), "--csv",
                 str(paths["csv"]), "--plot", str(paths["png"]), "--quiet"]) == 0
    data = json.loads(paths["json"].read_text())
    assert [row["frequency_hz"] for row in data["rows"]] == [150.0, 240.0]
    with open(paths["csv"], newline="") as f:
        assert len(list(csv.DictReader(f))) == 2
    assert paths["png"].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert np.isfinite([row["rotation_deg_s"] for row in data["rows"]]).all()
