"""Every file a command writes is mode 0644 whatever the umask, its JSON strict (null,
never NaN), and a rerun keeps the previous CSV until it has a row of its own."""

import json
import os
import stat

import pytest

from vfm_drake.cli import main


def _strict(text):
    def refuse(constant):
        raise ValueError(f"not strict JSON: {constant}")

    return json.loads(text, parse_constant=refuse)


@pytest.fixture
def umask_077():
    previous = os.umask(0o077)
    yield
    os.umask(previous)


def _mode(path) -> int:
    return stat.S_IMODE(os.stat(path).st_mode)


def test_every_output_of_a_run_is_0644_and_its_json_strict(tmp_path, umask_077):
    """drift's --json, --plot and --html, calibrate-averaged's table, a campaign's CSV."""
    files = {name: tmp_path / name for name in ("drift.json", "drift.png", "drift.html",
                                                "table.yaml", "rows.csv", "campaign.json")}
    assert main(["drift", "--frequency-hz", "200", "--seconds", "0.05", "--json",
                 str(files["drift.json"]), "--plot", str(files["drift.png"]), "--html",
                 str(files["drift.html"]), "--quiet"]) == 0
    assert main(["calibrate-averaged", "--points", "2", "--cycles", "10", "--output",
                 str(files["table.yaml"]), "--quiet"]) == 0
    assert main(["campaign", "--trials", "1", "--timeout-s", "0.3", "--csv",
                 str(files["rows.csv"]), "--json", str(files["campaign.json"]),
                 "--quiet"]) == 0
    assert {name: _mode(path) for name, path in files.items()} == {
        name: 0o644 for name in files}
    _strict(files["drift.json"].read_text())
    summary = _strict(files["campaign.json"].read_text())
    assert summary["trials"] == 1
    assert sorted(os.listdir(tmp_path)) == sorted(files)  # no temporary file left


def test_a_campaign_s_undefined_statistics_are_null(tmp_path):
    """A campaign whose every trial dropped has no mean error: null in the JSON, n/a on
    the screen, never NaN."""
    from vfm_drake.config import load_scenario
    from vfm_drake.experiments.campaign import summarize

    rows = [{"dropped": True, "success": False, "position_error_mm": 1.0,
             "orientation_error_deg": 1.0, "sim_seconds": 1.0}]
    summary = summarize(load_scenario(), rows)
    from vfm_drake.io import write_json

    write_json(str(tmp_path / "s.json"), summary)
    data = _strict((tmp_path / "s.json").read_text())
    assert data["position_error_mm"] == {"mean": None, "std": None}
    assert data["mean_time_to_goal_s"] is None


def test_a_rerun_keeps_the_previous_csv_when_it_stops_before_its_first_row(
        tmp_path, monkeypatch, scenario):
    """Ctrl+C during a rerun's first trial: the previous run's rows are still there."""
    from vfm_drake.experiments import campaign

    rows = tmp_path / "rows.csv"
    rows.write_text("trial\n0\n")

    def interrupted(job):
        raise KeyboardInterrupt

    monkeypatch.setattr(campaign, "_campaign_trial", interrupted)
    with pytest.raises(KeyboardInterrupt):
        campaign.run_campaign(scenario=scenario, trials=3, csv_path=str(rows))
    assert rows.read_text() == "trial\n0\n"
