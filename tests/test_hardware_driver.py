"""VfmDriver against the FirmwareEmulator, in lock-step on a shared clock (no wall-clock
timing), and the driver process's SIGTERM."""

import json
import math
import os
import signal
import subprocess
import sys
import time
import uuid

import can
import pytest
from pydrake.lcm import DrakeLcm

from vfm_drake.config import SteeringParams
from vfm_drake.hardware import can_protocol as cp
from vfm_drake.hardware.driver import VfmDriver
from vfm_drake.hardware.firmware_emulator import FirmwareEmulator
from vfm_drake.lcmtypes import lcmt_vfm_command, lcmt_vfm_status
from vfm_drake.lcmtypes.channels import COMMAND_CHANNEL, STATUS_CHANNEL

_S = lcmt_vfm_status


class Rig:
    """A driver, an emulator and a spare bus node on one virtual CAN channel, a memq LCM,
    and a clock advanced by ``run``."""

    def __init__(self, home=True):
        channel = f"vfm-test-{uuid.uuid4().hex}"
        self.buses = [can.Bus(interface="virtual", channel=channel) for _ in range(3)]
        self.lcm = DrakeLcm("memq://")
        self.statuses = []
        self.lcm.Subscribe(STATUS_CHANNEL, lambda data: self.statuses.append(
            lcmt_vfm_status.decode(data)))
        self.emulator = FirmwareEmulator(self.buses[0], SteeringParams())
        self.driver = VfmDriver(lcm=self.lcm, bus=self.buses[1], home=home)
        self.spare = self.buses[2]
        self.t = 0.0

    def command(self, angle_rad=0.0, frequency_hz=0.0, duty=1.0, period_s=0.1):
        c = lcmt_vfm_command()
        c.utime = int(1e6 * self.t)
        c.steering_angle_rad, c.motor_frequency_hz = angle_rad, frequency_hz
        c.duty_cycle, c.pulse_period_s = duty, period_s
        self.lcm.Publish(COMMAND_CHANNEL, c.encode())

    def run(self, seconds, command=None):
        """Advances both by ``seconds`` in 1 ms steps, publishing ``command`` (kwargs of
        ``command()``) every 10 ms if given."""
        end = self.t + seconds
        while self.t < end - 1e-12:
            self.t += 0.001
            if command is not None and round(self.t * 1000) % 10 == 0:
                self.command(**command)
            self.driver.spin_once(self.t)
            self.emulator.step_to(self.t)

    def close(self):
        for bus in self.buses:
            bus.shutdown()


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
    rig.lcm.Publish(COMMAND_CHANNEL, b"\x00\x01garbage")
    rig.lcm.Publish(COMMAND_CHANNEL, b"")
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
        if process.poll() is None:
            process.kill()
            process.wait()
        process.stdout.close()
        process.stderr.close()
    summary = json.loads(summary_file.read_text())
    assert summary["emulator"]["last_command_code"] == cp.CMD_STOP
    assert not summary["emulator"]["running"]
    assert summary["emulator"]["vibration_frequency_hz"] == 0.0
