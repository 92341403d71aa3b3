"""The driver never dies on input (issue 14, families 1 and 6): bad commands, bytes that
are not a command, exceptions on the CAN side, a lost guardian, floods, and LCM URLs that
cannot work; and the emulator's start as the firmware's."""

import os
import subprocess
import sys
import time
import uuid

import can
import lcm
import pytest
from hardware_rig import BAD_COMMANDS, GOOD_COMMAND, Rig, command_message

from vfm_drake.config import SteeringParams
from vfm_drake.errors import InputError
from vfm_drake.hardware import can_protocol as cp
from vfm_drake.hardware import driver as driver_module
from vfm_drake.hardware.driver import VfmDriver, run_driver
from vfm_drake.hardware.firmware_emulator import FirmwareEmulator
from vfm_drake.hardware.lcm_url import check_lcm_url
from vfm_drake.lcmtypes import lcmt_vfm_status
from vfm_drake.lcmtypes.channels import COMMAND_CHANNEL

_S = lcmt_vfm_status


@pytest.fixture
def rig():
    r = Rig()
    r.run(1.0)   # homed and started
    yield r
    r.close()


@pytest.mark.parametrize("bad", BAD_COMMANDS.values(), ids=BAD_COMMANDS.keys())
def test_a_bad_command_is_refused_and_stops_the_vibration(rig, bad):
    rig.run(0.3, command=GOOD_COMMAND)
    assert rig.emulator.vibration[0] == 240.0
    published = len(rig.statuses)
    rig.run(0.2, command={**GOOD_COMMAND, **bad})
    status = rig.statuses[-1]
    assert status.fault_flags & _S.FAULT_INVALID_COMMAND
    assert status.motor_state == _S.MOTOR_OFF and rig.emulator.vibration[0] == 0.0
    assert rig.driver.invalid_command_count == 20 and status.invalid_command_count >= 19
    assert rig.driver.driver_error_count == 0
    assert len(rig.statuses) - published == 40    # 200 Hz throughout
    rig.run(0.1, command=GOOD_COMMAND)
    assert rig.emulator.vibration[0] == 240.0 and rig.statuses[-1].fault_flags == 0


def test_bytes_that_are_not_exactly_one_command_are_malformed(rig):
    data = command_message(angle_rad=0.5, frequency_hz=240.0).encode()
    for _ in range(10):
        for malformed in (data + b"\x00", data[:-1], b"", b"\xff" * len(data)):
            rig.publish(malformed)
        rig.run(0.01)
    status = rig.statuses[-1]
    assert status.malformed_lcm_count == 40 and status.invalid_command_count == 0
    assert rig.emulator.vibration_log == [] and status.running


def test_the_controllers_off_command_steers_with_the_motor_off(rig):
    # Before its first drive the controller's motor command is (0, 0, 0): valid, the
    # shaft aims while the motor stays off.
    rig.run(8.0, command=dict(angle_rad=1.0, frequency_hz=0.0, duty=0.0, period_s=0.0))
    status = rig.statuses[-1]
    assert status.fault_flags == 0 and status.motor_state == _S.MOTOR_OFF
    assert status.steering_angle_measured_rad == pytest.approx(1.0, abs=0.01)


class FlakyBus:
    """A bus whose ``recv`` and ``send`` raise ``failure`` (not a CanError) while set."""

    def __init__(self, bus):
        self.bus, self.failure = bus, None

    def recv(self, timeout=None):
        if self.failure is not None:
            raise self.failure
        return self.bus.recv(timeout=timeout)

    def send(self, message, timeout=None):
        if self.failure is not None and message.data[0] == cp.CMD_ABSOLUTE:
            raise self.failure
        self.bus.send(message, timeout)


@pytest.mark.parametrize("failure", [OverflowError("float too large to pack"),
                                     RuntimeError("bus driver bug")],
                         ids=["OverflowError", "RuntimeError"])
def test_an_exception_in_the_can_path_is_counted_and_survived(failure):
    flaky = []
    rig = Rig(wrap_bus=lambda bus: flaky.append(FlakyBus(bus)) or flaky[0])
    try:
        rig.run(1.0)
        rig.run(0.3, command=GOOD_COMMAND)
        assert rig.emulator.vibration[0] == 240.0
        flaky[0].failure = failure
        rig.run(0.05, command=GOOD_COMMAND)
        status = rig.statuses[-1]
        assert status.fault_flags & _S.FAULT_DRIVER_ERROR
        assert status.driver_error_count > 0 and status.motor_state == _S.MOTOR_OFF
        assert rig.emulator.vibration[0] == 0.0
        assert type(failure).__name__ in rig.driver.last_error
        flaky[0].failure = None
        rig.run(0.1, command=GOOD_COMMAND)
        assert rig.emulator.vibration[0] == 240.0 and rig.statuses[-1].fault_flags == 0
    finally:
        rig.close()


class FakeGuardian:
    def __init__(self):
        self.is_alive = True

    def alive(self):
        return self.is_alive


def test_a_lost_guardian_stops_the_vibration():
    guardian = FakeGuardian()
    rig = Rig(guardian=guardian)
    try:
        rig.run(1.0)
        rig.run(0.3, command=GOOD_COMMAND)
        assert rig.emulator.vibration[0] == 240.0
        guardian.is_alive = False
        rig.run(0.05, command=GOOD_COMMAND)
        assert rig.statuses[-1].fault_flags & _S.FAULT_NO_GUARDIAN
        assert rig.emulator.vibration[0] == 0.0
    finally:
        rig.close()


def test_a_flood_on_udpm_is_counted_in_full():
    """DrakeLcm's Python subscription holds one message: of a burst on udpm its handler
    sees one. The driver's own subscription must see them all."""
    # A port of its own: test_probe_sil.py takes 22000 + pid % 20000 in the same process.
    url = f"udpm://239.255.76.67:{24000 + os.getpid() % 20000}?ttl=0"
    bus = can.Bus(interface="virtual", channel=uuid.uuid4().hex)
    driver = VfmDriver(lcm=lcm.LCM(url), bus=bus, home=False)
    publisher = lcm.LCM(url)
    bad = command_message(frequency_hz=1e6).encode()
    t = 0.0
    try:
        for burst in range(1, 41):   # 100 per burst: well within a socket's buffer
            for _ in range(50):
                publisher.publish(COMMAND_CHANNEL, b"\x00" * 7)
                publisher.publish(COMMAND_CHANNEL, bad)
            deadline = time.monotonic() + 5.0
            while driver.malformed_lcm_count + driver.invalid_command_count < 100 * burst \
                    and time.monotonic() < deadline:
                t += 0.001
                driver.spin_once(t)
        assert (driver.malformed_lcm_count, driver.invalid_command_count) == (2000, 2000)
    finally:
        bus.shutdown()


def test_the_emulator_keeps_the_integral_over_a_stop_and_start():
    """The firmware's Controller::start only sets RUN: the PI integral and the target
    survive a stop (0x18) and a start (0x17)."""
    channel = uuid.uuid4().hex
    firmware_bus, host = (can.Bus(interface="virtual", channel=channel) for _ in range(2))
    emulator = FirmwareEmulator(firmware_bus, SteeringParams())
    try:
        t = 0.0
        for code, seconds in ((cp.CMD_HOME, 2.0), (cp.CMD_START, 0.1),
                              (cp.CMD_ABSOLUTE, 4.0), (cp.CMD_STOP, 0.5)):
            host.send(cp.encode(cp.Frame(code, value=1.0)))
            t += seconds
            emulator.step_to(t)
        assert emulator.homed and not emulator.running
        integral, target = emulator.integral, emulator.measured_angle_rad()
        assert integral != 0.0 and target == pytest.approx(1.0, abs=0.01)
        host.send(cp.encode(cp.Frame(cp.CMD_START)))
        emulator.step_to(t + 0.001)
        assert emulator.running and emulator.integral == pytest.approx(integral, rel=0.01)
        emulator.step_to(t + 2.0)
        assert emulator.measured_angle_rad() == pytest.approx(1.0, abs=0.01)
    finally:
        firmware_bus.shutdown()
        host.shutdown()


@pytest.mark.parametrize("url", [
    "udpm://239.255.76.67:99999?ttl=0", "udpm://239.255.76.67:0?ttl=0",
    "udpm://1.2.3.4:7667?ttl=0", "udpm://239.255.76.67:7667?ttl=300",
    "udpm://239.255.76.67:7667?ttl=0&zzz=1", "udpm://localhost:7667?ttl=0", "bogus://x",
    "memq://x", ""])
def test_an_lcm_url_that_cannot_work_is_one_input_error(url):
    with pytest.raises(InputError, match="--lcm-url"):
        check_lcm_url(url)


@pytest.mark.parametrize("url", ["memq://", "udpm://239.255.76.67:7667?ttl=0",
                                 "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=65536"])
def test_lcm_urls_that_work_pass(url):
    assert check_lcm_url(url) == url


@pytest.mark.parametrize("command", [
    ["driver", "--can-interface", "virtual", "--can-channel", "vfm-bad-url"], ["sil"]],
    ids=["driver", "sil"])
def test_a_process_with_a_bad_port_says_so_and_exits_2(command):
    process = subprocess.run(
        [sys.executable, "-m", "vfm_drake.cli", *command, "--seconds", "1", "--lcm-url",
         "udpm://239.255.76.67:99999?ttl=0"], capture_output=True, text=True, timeout=120)
    assert process.returncode == 2
    assert process.stderr.count("\n") == 1 and "99999" in process.stderr
    assert "running" not in process.stdout


class UnpublishableLcm:
    """An lcm.LCM whose publish fails, as on a host that cannot send to the group."""

    def __init__(self, url):
        self._lcm = lcm.LCM("memq://")

    def subscribe(self, channel, handler):
        return self._lcm.subscribe(channel, handler)

    def handle_timeout(self, timeout_ms):
        return self._lcm.handle_timeout(timeout_ms)

    def publish(self, channel, data):
        raise OSError(101, "Network is unreachable")


def test_a_driver_that_cannot_publish_says_so(monkeypatch):
    monkeypatch.setattr(driver_module, "open_lcm", UnpublishableLcm)
    ready = []
    with pytest.raises(InputError, match="cannot publish on it .*unreachable"):
        run_driver(can_interface="virtual", can_channel=uuid.uuid4().hex,
                   lcm_url="memq://", duration_s=5.0, ready=lambda: ready.append(1))
    assert ready == []
