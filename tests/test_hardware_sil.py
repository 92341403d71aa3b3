"""The SIL applies commands as the driver does (in-process, on memq://), and end to end on
one host: ``vfm-drake sil`` and ``vfm-drake manipulate --hardware`` as two processes over
udpm://...?ttl=0, with the SIL's LCM log replayable."""

import dataclasses as dc
import json
import math
import os
import signal
import subprocess
import sys
import time

import lcm
import numpy as np
import pytest
from hardware_rig import BAD_COMMANDS, GOOD_COMMAND, command_message, end_process
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator

from vfm_drake.hardware.sil import make_sil_diagram
from vfm_drake.lcmtypes import lcmt_vfm_status
from vfm_drake.lcmtypes.channels import COMMAND_CHANNEL, STATUS_CHANNEL

_S = lcmt_vfm_status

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


class SilRig:
    """The SIL diagram (averaged model, no camera) on a memq:// LCM shared with the test."""

    def __init__(self, scenario):
        scenario = dc.replace(scenario, simulation=dc.replace(scenario.simulation,
                                                              fidelity="averaged"))
        self.lcm = DrakeLcm("memq://")
        self.statuses = []
        self.lcm.Subscribe(STATUS_CHANNEL, lambda data: self.statuses.append(
            lcmt_vfm_status.decode(data)))
        diagram, _ = make_sil_diagram(scenario=scenario, lcm=self.lcm)
        self.decoder = diagram.GetSubsystemByName("command_decoder")
        self.simulator = Simulator(diagram)
        self.simulator.Initialize()

    def run(self, seconds, command=None, data=None):
        """Advances ``seconds`` in 10 ms steps, publishing command_message(**command) or
        ``data`` before each."""
        context = self.simulator.get_context()
        for _ in range(round(seconds / 0.01)):
            if command is not None:
                utime = int(1e6 * context.get_time()) + 1
                data = command_message(utime, **command).encode()
            if data is not None:
                self.lcm.Publish(COMMAND_CHANNEL, data)
            self.simulator.AdvanceTo(context.get_time() + 0.01)

    def motor_command(self):
        context = self.decoder.GetMyContextFromRoot(self.simulator.get_context())
        return self.decoder.GetOutputPort("motor_command").Eval(context)


@pytest.mark.parametrize("bad", BAD_COMMANDS.values(), ids=BAD_COMMANDS.keys())
def test_the_sil_refuses_what_the_driver_refuses(scenario, bad):
    sil = SilRig(scenario)
    sil.run(0.2, command=GOOD_COMMAND)
    np.testing.assert_array_equal(sil.motor_command(), [240.0, 0.5, 0.1])
    assert sil.statuses[-1].motor_state == _S.MOTOR_ON
    sil.run(0.2, command={**GOOD_COMMAND, **bad})
    status = sil.statuses[-1]
    assert status.fault_flags & _S.FAULT_INVALID_COMMAND
    assert status.motor_state == _S.MOTOR_OFF and sil.motor_command()[0] == 0.0
    assert status.invalid_command_count >= 10
    sil.run(0.2, command=GOOD_COMMAND)
    assert sil.statuses[-1].fault_flags == 0 and sil.motor_command()[0] == 240.0


def test_the_sil_ignores_and_counts_bytes_that_are_not_one_command(scenario):
    sil = SilRig(scenario)
    data = command_message(1, **GOOD_COMMAND).encode()
    for malformed in (data + b"\x00", data[:-1], b"", b"\xff" * len(data)):
        sil.run(0.05, data=malformed)
    status = sil.statuses[-1]
    assert status.malformed_lcm_count == 20 and status.fault_flags == 0
    assert sil.motor_command()[0] == 0.0


def _cli(*args):
    return [sys.executable, "-m", "vfm_drake.cli", *args]


@pytest.fixture
def processes():
    started = []
    yield started
    for process in started:
        end_process(process)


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
