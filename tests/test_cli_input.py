"""Bad values on the command line (issue 14's families 3 and 4): each is one line naming
the flag or the field, the value and the allowed range, with exit status 2, before any
simulation runs; an output that cannot be written is refused before the run; a signal
ends a run with one line."""

import os
import signal
import subprocess
import sys

import pytest
from interruptible import sigint_default

from vfm_drake.cli import main

DRIFT = ["drift", "--frequency-hz", "200", "--seconds", "0.05", "--fidelity", "averaged"]


@pytest.mark.parametrize("args, line", [
    (["simulate", "--frequency-hz", "1e308", "--fidelity", "averaged", "--theta-deg", "0"],
     "--frequency-hz 1e308 is not allowed: must be in [0, 1000] Hz (0 = off)"),
    (["simulate", "--frequency-hz", "200", "--theta-deg", "1e308"],
     "--theta-deg 1e308 is not allowed: must be in [-360, 360] deg"),
    (["campaign", "--seed", "-1"],
     "--seed -1 is not allowed: must be an integer in [0, 4294967295]"),
    (["calibrate-averaged", "--points", "0", "--output", "table.yaml"],
     "--points 0 is not allowed: must be an integer in [2, 1000]"),
    (["sweep-frequency", "--rotation-seconds", "0"],
     "--rotation-seconds 0 is not allowed: must be in (0, 3600] s"),
    (["sweep-frequency", "--rotation-seconds", "0.6"],
     "--rotation-seconds 0.6 is not allowed: must be >= 0.7 s"),
    (["sweep-frequency", "--drift-seconds", "-1"], "--drift-seconds -1 is not allowed"),
    (["drift", "--frequency-hz", "200", "--seconds", "1e9"],
     "--seconds 1e9 is not allowed: must be in [0.02, 3600] s"),
    (["cyclic", "--seconds", "inf"], "--seconds inf is not allowed: must be in (0, 3600] s"),
    (["manipulate", "--timeout-s", "1e6"], "--timeout-s 1e6 is not allowed"),
    (["campaign", "--trials", "100000000"],
     "--trials 100000000 is not allowed: must be an integer in [1, 10000]"),
    (["campaign", "--workers", "100000"], "--workers 100000 is not allowed: must be an "
                                          "integer in [1, "),
    (["tasks", "--trials", "0"], "--trials 0 is not allowed"),
    (["driver", "--can-interface", "virtual", "--can-channel", "x", "--seconds", "inf"],
     "--seconds inf is not allowed: must be in (0, 86400] s"),
    (["perception-check", "--frames", "nan"], "--frames 'nan' is not an integer"),
    (["manipulate", "--goal", "1e308", "0", "0"], "--goal r = 1e+308 is not allowed"),
    (["manipulate", "--start", "5", "nan", "0"], "--start nan is not allowed: must be a "
                                                 "finite number"),
    (["simulate", "--frequency-hz", "200", "--theta-deg", "0", "--psidot0-deg-s", "1e5"],
     "--psidot0-deg-s 1e5 is not allowed: must be in [-5729.58, 5729.58] deg/s"),
    (["sweep-frequency", "--frequencies-hz", *["200"] * 101],
     "--frequencies-hz with 101 values is not allowed: must be at most 100"),
    ([*DRIFT, "--scenario-text", "{steering: {gear_ratio: 1e308}}"],
     "steering.gear_ratio = 1e+308 is not allowed: must be in [1, 1000]"),
    ([*DRIFT, "--scenario-text", "{contact: {static_friction: 0.7}}"],
     "simulation.fidelity averaged needs a calibration table made for this scenario"),
    (["perception-check", "--frames", "2", "--scenario-text",
      "{camera: {vertical_fov_deg: 1.0}}"],  # a 7 mm view: no pose shows the marker
     "camera.vertical_fov_deg = 1.0, camera.position_m = [0.0, 0.0, 0.4]: the whole "
     "marker is in view, with the contact on the disk, in 0 of 12000 random poses"),
    ([*DRIFT, "--json", ""], "--json '' is not allowed: must name a file"),
    ([*DRIFT, "--json", "/proc/out.json"], "--json /proc/out.json: cannot write in /proc"),
    ([*DRIFT, "--json", "/tmp"], "--json /tmp is a directory: must name a file"),
    ([*DRIFT, "--json", "same.json", "--plot", "same.json"],
     "--plot same.json is not allowed: --json names the same file"),
])
def test_a_bad_value_is_one_line_naming_it_and_exit_2(args, line, capsys, tmp_path,
                                                      monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(args) == 2
    captured = capsys.readouterr()
    assert captured.out == ""  # nothing ran
    assert captured.err.count("\n") == 1 and line in captured.err, captured.err
    assert os.listdir(tmp_path) == []  # no output, no temporary file


def test_a_failed_check_leaves_the_previous_output(tmp_path):
    out = tmp_path / "keep.json"
    out.write_text('{"kept": true}\n')
    assert main([*DRIFT, "--json", str(out), "--seconds", "0"]) == 2
    assert out.read_text() == '{"kept": true}\n'


@pytest.mark.parametrize("sig, status, line", [
    (signal.SIGTERM, 143, "vfm-drake simulate: stopped (SIGTERM)"),
    (signal.SIGINT, 130, "vfm-drake simulate: interrupted (SIGINT)"),
])
def test_a_signal_ends_a_run_with_one_line_and_no_file(tmp_path, sig, status, line):
    """--verbose prints the parameters once the run is set up: the signal comes then."""
    run = subprocess.Popen(
        [sys.executable, "-m", "vfm_drake.cli", "simulate", "--frequency-hz", "200",
         "--theta-deg", "0", "--seconds", "3600", "--verbose", "--json",
         str(tmp_path / "out.json")], stderr=subprocess.PIPE, text=True, preexec_fn=sigint_default)
    try:
        while not run.stderr.readline().startswith("parameters:"):
            assert run.poll() is None
        run.send_signal(sig)
        rest = run.stderr.read()
        run.wait(timeout=30)
    finally:
        if run.poll() is None:
            run.kill()
            run.wait()
    assert run.returncode == status, rest[-2000:]
    assert "Traceback" not in rest and rest.splitlines()[-1] == line
    assert os.listdir(tmp_path) == []
