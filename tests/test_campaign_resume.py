"""``campaign --resume``: a run stopped anyhow (SIGTERM, SIGINT to its process group,
SIGKILL) continues where its CSV ends, and ends with the rows and the summary of a run
never stopped: no trial repeated or lost. A CSV of other settings is refused."""

import csv
import json
import os
import signal
import subprocess
import sys
import time

import pytest
from interruptible import sigint_default

from vfm_drake.cli import main
from vfm_drake.experiments.campaign import CSV_FIELDS, CSV_TYPES
from vfm_drake.experiments.trial_log import read_rows

TRIALS = 12
# Short trials (most time out): what is compared is the record, not the controller. Twelve
# of 10 s simulated (0.3 s each) leave the signal seconds to land before the last row, on a
# loaded machine too (twelve of 1.5 s all ended within one poll once at load 8).
RUN = ["campaign", "--trials", str(TRIALS), "--timeout-s", "10", "--seed", "3"]


def _rows(path) -> list:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _without_wall_time(path) -> list:
    return [{k: v for k, v in row.items() if k != "wall_seconds"} for row in _rows(path)]


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    """(rows, summary) of the run never stopped."""
    where = tmp_path_factory.mktemp("whole")
    assert main([*RUN, "--workers", "2", "--csv", str(where / "rows.csv"), "--json",
                 str(where / "summary.json"), "--quiet"]) == 0
    summary = json.loads((where / "summary.json").read_text())
    return _without_wall_time(where / "rows.csv"), summary


@pytest.mark.parametrize("sig, whole_group", [
    (signal.SIGTERM, False), (signal.SIGINT, True), (signal.SIGKILL, False)])
def test_a_stopped_campaign_resumes_without_repeating_or_losing_a_trial(
        tmp_path, uninterrupted, sig, whole_group):
    rows_csv = tmp_path / "rows.csv"
    run = [*RUN, "--workers", "2", "--csv", str(rows_csv)]
    campaign = subprocess.Popen([sys.executable, "-m", "vfm_drake.cli", *run],
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                start_new_session=True, preexec_fn=sigint_default)
    try:
        deadline = time.monotonic() + 120
        while not (rows_csv.exists() and len(_rows(rows_csv)) >= 1):
            assert campaign.poll() is None and time.monotonic() < deadline
            time.sleep(0.02)
        (os.killpg if whole_group else os.kill)(campaign.pid, sig)
        campaign.communicate(timeout=30)
    finally:
        if campaign.poll() is None:
            campaign.kill()
            campaign.wait()
    stopped = _rows(rows_csv)
    assert 1 <= len(stopped) < TRIALS
    assert main([*run, "--resume", "--json", str(tmp_path / "summary.json"), "--quiet"]) == 0
    rows, summary = uninterrupted
    assert _without_wall_time(rows_csv) == rows  # each trial once, sorted, as if never stopped
    # The trials finished before the stop were not run again.
    kept = {row["trial"]: row["wall_seconds"] for row in stopped}
    assert {row["trial"]: row["wall_seconds"] for row in _rows(rows_csv)
            if row["trial"] in kept} == kept
    recomputed = json.loads((tmp_path / "summary.json").read_text())
    assert {k: v for k, v in recomputed.items() if k != "params"} == {
        k: v for k, v in summary.items() if k != "params"}


def test_a_csv_of_other_settings_is_refused(tmp_path, uninterrupted, capsys):
    rows_csv = tmp_path / "rows.csv"
    with open(rows_csv, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=CSV_FIELDS)
        writer.writeheader()
        writer.writerow(uninterrupted[0][0] | {"wall_seconds": "0.5"})
    before = rows_csv.read_text()
    for other in (["--seed", "4"], ["--translation", "constant"], ["--object", "rectangle"]):
        assert main([*RUN, *other, "--csv", str(rows_csv), "--resume"]) == 2
        line = capsys.readouterr().err.strip()
        assert len(line.splitlines()) == 1
        assert line.startswith("vfm-drake campaign: error: --resume --csv")
        assert "other settings" in line
    assert rows_csv.read_text() == before  # refused before anything was written


def test_resume_needs_the_csv(capsys):
    assert main([*RUN, "--resume"]) == 2
    assert "--resume is not allowed without --csv" in capsys.readouterr().err


def test_a_row_cut_short_by_sigkill_is_dropped_and_rerun(tmp_path):
    """A last line without its newline (a write cut by SIGKILL) is not a row."""
    path = tmp_path / "rows.csv"
    path.write_text(",".join(CSV_FIELDS) + "\n" + "0,3,1.5")
    assert read_rows(str(path), CSV_FIELDS, CSV_TYPES) == []
    assert path.read_text() == ",".join(CSV_FIELDS) + "\n"


def test_a_csv_of_another_command_is_refused(tmp_path, capsys):
    path = tmp_path / "rows.csv"
    path.write_text("task,trial,seed\ncard,0,0\n")
    assert main([*RUN, "--csv", str(path), "--resume"]) == 2
    assert "has the columns task,trial,seed" in capsys.readouterr().err
