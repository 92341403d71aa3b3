"""A campaign's worker processes end with it: SIGTERM or SIGINT of the campaign (SIGINT to
its whole process group, as a terminal's Ctrl+C sends it) or SIGKILL, and within 1 s no
worker is left; SIGTERM and SIGINT end it with one line and no traceback; every row
written before the signal is whole."""

import csv
import os
import signal
import subprocess
import sys
import time

import pytest
from interruptible import sigint_default

from vfm_drake.experiments.campaign import CSV_FIELDS

WORKERS_GONE_S = 1.0


def _children(pid: int) -> list:
    """The pids whose parent is ``pid`` (from /proc)."""
    found = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as f:
                    fields = f.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                found.append(int(entry))
    return found


def _alive(pid: int) -> bool:
    """Whether ``pid`` runs (a zombie, dead but not yet reaped, does not)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def _rows(path) -> list:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


@pytest.mark.parametrize("sig, whole_group, status, line", [
    (signal.SIGTERM, False, 143, "vfm-drake campaign: stopped (SIGTERM)"),
    (signal.SIGINT, True, 130, "vfm-drake campaign: interrupted (SIGINT)"),
    (signal.SIGKILL, False, -signal.SIGKILL, None),
])
def test_workers_end_with_the_campaign_and_its_rows_are_whole(tmp_path, sig, whole_group,
                                                              status, line):
    rows_csv = tmp_path / "rows.csv"
    campaign = subprocess.Popen(
        [sys.executable, "-m", "vfm_drake.cli", "campaign", "--trials", "40", "--workers",
         "2", "--csv", str(rows_csv)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True, start_new_session=True, preexec_fn=sigint_default)
    try:
        deadline = time.monotonic() + 120
        while not (rows_csv.exists() and len(_rows(rows_csv)) >= 1):
            assert campaign.poll() is None and time.monotonic() < deadline
            time.sleep(0.05)
        workers = _children(campaign.pid)
        workers += [pid for worker in workers for pid in _children(worker)]
        assert len(workers) >= 2  # the pool's two workers (and its resource tracker)
        if whole_group:
            os.killpg(campaign.pid, sig)
        else:
            campaign.send_signal(sig)
        signalled = time.monotonic()
        while any(_alive(pid) for pid in workers) and (
                time.monotonic() - signalled < WORKERS_GONE_S):
            time.sleep(0.01)
        assert [pid for pid in workers if _alive(pid)] == []
        _, stderr = campaign.communicate(timeout=30)
    finally:
        if campaign.poll() is None:
            campaign.kill()
            campaign.wait()
    assert campaign.returncode == status
    assert "Traceback" not in stderr
    if line is not None:
        assert stderr.splitlines() == [line]
    rows = _rows(rows_csv)
    assert 1 <= len(rows) < 40
    for row in rows:  # every cell of every row there: none was cut short
        assert set(row) == set(CSV_FIELDS) and None not in row.values()
        assert row["reason"] and float(row["wall_seconds"]) > 0
    assert len({row["trial"] for row in rows}) == len(rows)
