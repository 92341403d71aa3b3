"""End to end on one host: ``vfm-drake sil`` and ``vfm-drake manipulate --hardware`` as
two processes over udpm://...?ttl=0, with the SIL's LCM log replayable."""

import json
import math
import os
import signal
import subprocess
import sys
import time

import lcm
import pytest

# A 320x240 camera at 30 Hz keeps the SIL's rendering real time on two cores; the
# averaged model keeps its physics cheap.
SCENARIO = """\
simulation:
  fidelity: averaged
camera:
  mode: rendered
  frame_rate_hz: 30.0
  width_px: 320
  height_px: 240
  degradation:
    resolution_scale: 1.0
    blur_sigma_px: 0.5
controller:
  period_s: 0.03333333333333333
"""


def _cli(*args):
    return [sys.executable, "-m", "vfm_drake.cli", *args]


@pytest.fixture
def processes():
    started = []
    yield started
    for process in started:
        if process.poll() is None:
            process.kill()
        process.wait()
        for stream in (process.stdout, process.stderr):
            if stream is not None:
                stream.close()


def _wait_for_line(process, text, timeout_s=90):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        line = process.stdout.readline()
        if text in line:
            return
        if not line and process.poll() is not None:
            break
    raise AssertionError(f"no {text!r}: {process.stderr.read() if process.poll() else ''}")


def test_sil_and_hardware_manipulation_reach_the_goal(tmp_path, processes):
    scenario = tmp_path / "sil.yaml"
    scenario.write_text(SCENARIO)
    url = f"udpm://239.255.76.67:{21000 + os.getpid() % 20000}?ttl=0"
    sil_json, log = tmp_path / "sil.json", tmp_path / "sil.lcmlog"
    sil = subprocess.Popen(_cli("sil", "--scenario", str(scenario), "--start", "10", "-30",
                                "0", "--lcm-url", url, "--json", str(sil_json), "--log",
                                str(log)), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           text=True)
    processes.append(sil)
    _wait_for_line(sil, "running")
    manipulate_json = tmp_path / "manipulate.json"
    manipulate = subprocess.Popen(
        _cli("manipulate", "--hardware", "--scenario", str(scenario), "--goal", "5", "0",
             "0", "--lcm-url", url, "--json", str(manipulate_json), "--timeout-s", "90"),
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    processes.append(manipulate)
    manipulate.wait(timeout=180)
    assert manipulate.returncode == 0, manipulate.stderr.read()
    sil.send_signal(signal.SIGTERM)
    sil.wait(timeout=60)
    assert sil.returncode == 0, sil.stderr.read()
    result = json.loads(manipulate_json.read_text())
    truth = json.loads(sil_json.read_text())
    assert result["reason"] == "reached the goal"
    assert result["state_source"].startswith("estimate")
    # The true final position (from the SIL) is within the tolerance simulation meets
    # (`manipulate` on the same scenario: 1.1 mm) plus the camera's error.
    r, phi = truth["final_state"][:2]
    error_mm = 1e3 * math.hypot(r * math.cos(phi) - 5e-3, r * math.sin(phi))
    assert error_mm <= 3.0
    channels = {event.channel for event in lcm.EventLog(str(log), "r")}
    assert {"VFM_COMMAND", "VFM_STATUS", "VFM_CAMERA"} <= channels
