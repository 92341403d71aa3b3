"""The driver's guardian stops the vibration when the driver is killed (issue 14, family
6): the emulator in this process and the driver in another, on python-can's udp_multicast
bus (TTL 0: this host only; it needs no CAN hardware and no vcan kernel module)."""

import os
import signal
import subprocess
import sys
import time

import lcm
import pytest
from hardware_rig import GOOD_COMMAND, command_message, end_process, read_line

from vfm_drake.config import SteeringParams
from vfm_drake.hardware import can_protocol as cp
from vfm_drake.hardware.can_bus import open_can_bus
from vfm_drake.hardware.firmware_emulator import FirmwareEmulator
from vfm_drake.lcmtypes.channels import COMMAND_CHANNEL

ATTEMPTS = 20
DEADLINE_S = 0.2
DRIVER = """
import sys
from vfm_drake.hardware.driver import run_driver
run_driver(can_interface="udp_multicast", can_channel=sys.argv[1], lcm_url=sys.argv[2],
           ready=lambda: print("running", flush=True))
"""


def _wait_for(predicate, timeout_s, *, poll_s=0.001, each=None):
    deadline = time.monotonic() + timeout_s
    while not predicate() and time.monotonic() < deadline:
        if each is not None:
            each()
        time.sleep(poll_s)
    return predicate()


@pytest.fixture
def emulator():
    channel = f"239.74.163.2:{55000 + os.getpid() % 10000}"
    bus = open_can_bus(can_interface="udp_multicast", can_channel=channel)
    firmware = FirmwareEmulator(bus, SteeringParams())
    firmware.start_thread()
    yield channel, firmware
    firmware.stop_thread()
    bus.shutdown()


def _kill_driver_while_vibrating(channel, firmware, publisher, lcm_url):
    """Starts a driver, drives the vibration on, SIGKILLs the driver; returns the seconds
    from the kill until the emulator's vibration went off, on the emulator's clock, or
    None if it went off before the kill (the driver's own command timeout, when this
    process was held up for 100 ms: that attempt says nothing of the guardian)."""
    driver = subprocess.Popen([sys.executable, "-c", DRIVER, channel, lcm_url],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert read_line(driver).strip() == "running", "the driver did not start"

        def command():
            publisher.publish(COMMAND_CHANNEL, command_message(
                int(1e6 * time.monotonic()), **GOOD_COMMAND).encode())

        assert _wait_for(lambda: firmware.vibration[0] == 240.0, 30.0, poll_s=0.005,
                         each=command)
        kill_time = firmware.now_s
        driver.send_signal(signal.SIGKILL)
        assert _wait_for(lambda: firmware.vibration[0] == 0.0, 5.0), "still vibrating"
        on_time, off_time = (t for t, _ in firmware.vibration_log[-2:])
        return off_time - kill_time if on_time < kill_time <= off_time else None
    finally:
        end_process(driver)


def test_the_guardian_stops_the_vibration_within_200_ms_of_a_sigkill(emulator):
    channel, firmware = emulator
    lcm_url = f"udpm://239.255.76.67:{45000 + os.getpid() % 10000}?ttl=0"
    publisher = lcm.LCM(lcm_url)
    delays = []
    for _ in range(2 * ATTEMPTS):
        delay = _kill_driver_while_vibrating(channel, firmware, publisher, lcm_url)
        # The guardian's stop: the firmware idles until the next driver starts it.
        assert _wait_for(lambda: firmware.frames_received[-1][1] == cp.CMD_STOP, 2.0)
        assert not firmware.running
        if delay is not None:
            delays.append(delay)
        if len(delays) == ATTEMPTS:
            break
    assert len(delays) == ATTEMPTS, f"only {len(delays)} attempts vibrated at the kill"
    assert max(delays) <= DEADLINE_S, [round(1e3 * d) for d in delays]
