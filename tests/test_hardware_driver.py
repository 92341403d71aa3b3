"""VfmDriver against the FirmwareEmulator, in lock-step on a shared clock (no wall-clock
timing), and the driver process's SIGTERM."""

import json
import math
import os
import signal
import subprocess
import sys
import time

import can
import pytest
from hardware_rig import Rig, end_process

from vfm_drake.config import SteeringParams
from vfm_drake.hardware import can_protocol as cp
from vfm_drake.lcmtypes import lcmt_vfm_status
from vfm_drake.lcmtypes.channels import COMMAND_CHANNEL

_S = lcmt_vfm_status


@pytest.fixture
def rig():
    r = Rig()
    yield r
    r.close()


@pytest.fixture
def unhomed_rig():
    r = Rig(home=False)
    yield r
    r.close()


def test_emulator_refuses_start_before_homing(rig):
    rig.spare.send(cp.encode(cp.Frame(cp.CMD_START)))
    rig.emulator.step_to(0.001)
    reply = cp.decode(rig.buses[1].recv(timeout=1.0))
    assert (reply.code, reply.flag) == (cp.CMD_START, 0)
    assert not rig.emulator.running


def test_driver_refuses_to_start_before_homing(unhomed_rig):
    rig = unhomed_rig
    rig.run(0.5, command=dict(angle_rad=1.0, frequency_hz=200.0))
    status = rig.statuses[-1]
    assert not status.running and not status.homed
    assert status.fault_flags & _S.FAULT_NOT_HOMED
    assert status.motor_state == _S.MOTOR_OFF
    assert rig.emulator.vibration_log == [] and not rig.emulator.running


def test_homes_starts_and_tracks_position_to_the_encoder(rig):
    rig.run(1.0)
    assert rig.emulator.homed and rig.emulator.running and rig.statuses[-1].running
    counts_per_rad = SteeringParams().counts_per_rev / (2 * math.pi)
    for target in (1.0, -0.7):
        rig.run(12.0, command=dict(angle_rad=target))
        status = rig.statuses[-1]
        # The status is the firmware's encoder (float32), and the loop settles within a
        # count of the target plus the floor of quantisation (the integral works off the
        # motor's dead band).
        assert status.steering_angle_measured_rad == pytest.approx(
            rig.emulator.measured_angle_rad(), abs=1e-6)
        assert abs(status.steering_angle_measured_rad - target) * counts_per_rad <= 2.0
        assert status.fault_flags == 0
    rates = len(rig.statuses) / rig.t
    assert rates >= 100.0


def test_vibration_follows_commands_and_stops_within_150_ms(rig):
    rig.run(1.0)
    rig.run(0.5, command=dict(angle_rad=0.2, frequency_hz=240.0, duty=0.5, period_s=0.1))
    last_command_t = rig.t
    assert rig.emulator.vibration == pytest.approx((240.0, 128 / 255, 0.1))
    assert rig.statuses[-1].motor_state == _S.MOTOR_ON
    assert 0 <= last_command_t - 1e-6 * rig.statuses[-1].last_command_utime <= 0.0105
    rig.run(0.5)
    on = [t for t, f in rig.emulator.vibration_log if f > 0]
    off = [t for t, f in rig.emulator.vibration_log if f == 0 and t > on[-1]]
    assert off and off[0] - last_command_t <= 0.150
    assert rig.statuses[-1].fault_flags & _S.FAULT_COMMAND_TIMEOUT
    assert rig.statuses[-1].motor_state == _S.MOTOR_OFF
    rig.run(0.2, command=dict(angle_rad=0.2, frequency_hz=240.0))   # fresh commands resume
    assert rig.emulator.vibration[0] == 240.0 and rig.statuses[-1].fault_flags == 0


def test_malformed_lcm_and_can_are_counted_and_ignored(rig):
    rig.run(1.0)
    rig.lcm.publish(COMMAND_CHANNEL, b"\x00\x01garbage")
    rig.lcm.publish(COMMAND_CHANNEL, b"")
    for data in (b"\x20\x00", bytes([0x55] + [0] * 7), b"\x20\x00\x00\x00\x00\x00\xc0\x7f"):
        rig.spare.send(can.Message(arbitration_id=cp.NODE_ID, is_extended_id=False,
                                   data=data))
    rig.spare.send(can.Message(arbitration_id=0x123, is_extended_id=False, data=b"\x20"))
    rig.run(0.3, command=dict(angle_rad=0.5, frequency_hz=200.0))
    status = rig.statuses[-1]
    assert status.malformed_lcm_count == 2
    # The short frame and the NaN one reach the driver; the emulator answers all three
    # with 0xFF, which the driver counts as well.
    assert status.malformed_can_count >= 3
    assert status.running and status.motor_state == _S.MOTOR_ON
    rig.run(0.1, command=dict(angle_rad=math.nan, frequency_hz=200.0))
    assert rig.statuses[-1].fault_flags & _S.FAULT_INVALID_COMMAND
    assert rig.emulator.vibration[0] == 0.0


def test_silent_firmware_raises_a_fault_and_stops_the_vibration(rig):
    rig.run(1.0)
    rig.run(0.3, command=dict(angle_rad=0.5, frequency_hz=200.0))
    assert rig.emulator.vibration[0] == 200.0
    rig.emulator.replying = False
    rig.run(0.3, command=dict(angle_rad=0.5, frequency_hz=200.0))
    status = rig.statuses[-1]
    assert status.fault_flags & _S.FAULT_FIRMWARE_TIMEOUT
    assert status.motor_state == _S.MOTOR_OFF
    assert rig.emulator.vibration[0] == 0.0


def test_sigterm_sends_stop(tmp_path):
    summary_file = tmp_path / "driver.json"
    port = 7700 + os.getpid() % 200
    process = subprocess.Popen(
        [sys.executable, "-m", "vfm_drake.cli", "driver", "--can-interface", "virtual",
         "--can-channel", "vfm-sigterm", "--lcm-url", f"udpm://239.255.76.67:{port}?ttl=0",
         "--json", str(summary_file)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True)
    try:
        deadline = time.monotonic() + 60
        line = ""
        while "running" not in line and time.monotonic() < deadline:
            line = process.stdout.readline()
            if not line and process.poll() is not None:
                break
        assert "running" in line, process.stderr.read()
        time.sleep(0.3)
        process.send_signal(signal.SIGTERM)
        process.wait(timeout=30)
        assert process.returncode == 0
    finally:
        end_process(process)
    summary = json.loads(summary_file.read_text())
    assert summary["emulator"]["last_command_code"] == cp.CMD_STOP
    assert not summary["emulator"]["running"]
    assert summary["emulator"]["vibration_frequency_hz"] == 0.0
