"""The cyclic-motion experiment: trials, the sustain criterion, and its outputs."""

import json
import math

import pytest

from vfm_drake.cli import main
from vfm_drake.experiments.cyclic import RADIUS_BAND, TURNS, run_cyclic


def test_trials_rotate_after_reaching_r_c_and_are_judged_by_the_criterion(scenario):
    scenario.simulation.fidelity = "averaged"
    summary, rows, first = run_cyclic(scenario=scenario, trials=2, seed=3, seconds=20.0)
    assert summary["trials"] == 2 and len(rows) == 2
    r_c_mm = summary["cyclic_radius_mm"]
    for row in rows:
        # ROTATE starts after the circle was initiated and kicked.
        assert row["rotate_start_s"] > scenario.controller.kick_duration_s
        within_band = (row["r_max_mm"] <= (1 + RADIUS_BAND) * r_c_mm
                       and row["r_min_mm"] >= (1 - RADIUS_BAND) * r_c_mm)
        assert row["sustained"] == (row["turns"] >= TURNS and within_band)
    assert summary["sustained_fraction"] == sum(r["sustained"] for r in rows) / 2
    assert math.isfinite(first.sim_seconds)


def test_cyclic_command_writes_its_outputs(tmp_path):
    out, csv_path, png = tmp_path / "c.json", tmp_path / "c.csv", tmp_path / "c.png"
    assert main(["cyclic", "--trials", "1", "--seconds", "8", "--fidelity", "averaged",
                 "--json", str(out), "--csv", str(csv_path), "--plot", str(png),
                 "--quiet"]) == 0
    data = json.loads(out.read_text())
    assert {"trials", "sustained", "sustained_fraction", "rows", "params"} <= set(data)
    assert len(csv_path.read_text().strip().splitlines()) == 2
    assert png.read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize("args, flag", [(["--trials", "0"], "--trials"),
                                        (["--seconds", "-1"], "--seconds")])
def test_bad_arguments(args, flag, capsys):
    assert main(["cyclic", *args]) == 2
    assert flag in capsys.readouterr().err
