"""The driver's test rig: a VfmDriver and a FirmwareEmulator in lock-step on one virtual
CAN channel and a memq:// LCM, and the commands of issue 14's family 1 that once killed
the driver or the SIL; and read_line and end_process, for the tests that run processes."""

import math
import select
import uuid

import can
import lcm

from vfm_drake.config import SteeringParams
from vfm_drake.hardware.driver import VfmDriver
from vfm_drake.hardware.firmware_emulator import FirmwareEmulator
from vfm_drake.lcmtypes import lcmt_vfm_command, lcmt_vfm_status
from vfm_drake.lcmtypes.channels import COMMAND_CHANNEL, STATUS_CHANNEL

# A vibrating command, and what each bad command changes in it.
GOOD_COMMAND = dict(angle_rad=0.2, frequency_hz=240.0, duty=0.5, period_s=0.1)
BAD_COMMANDS = {
    "steering 1e39 (beyond float32)": dict(angle_rad=1e39),
    "frequency inf": dict(frequency_hz=math.inf),
    "frequency 1e6 Hz": dict(frequency_hz=1e6),
    "pulse period inf": dict(period_s=math.inf),
    "duty NaN": dict(duty=math.nan),
}


def read_line(process, timeout_s=60.0) -> str:
    """The next line of ``process``'s stdout, or "" if none comes within ``timeout_s``."""
    ready = select.select([process.stdout], [], [], timeout_s)[0]
    return process.stdout.readline() if ready else ""


def end_process(process):
    """Kills ``process`` (a subprocess.Popen) if it still runs, reaps it and closes its
    pipes."""
    if process.poll() is None:
        process.kill()
    process.wait()
    for stream in (process.stdout, process.stderr):
        if stream is not None:
            stream.close()


def command_message(utime=0, angle_rad=0.0, frequency_hz=0.0, duty=1.0, period_s=0.1):
    """An lcmt_vfm_command with these fields."""
    c = lcmt_vfm_command()
    c.utime = utime
    c.steering_angle_rad, c.motor_frequency_hz = angle_rad, frequency_hz
    c.duty_cycle, c.pulse_period_s = duty, period_s
    return c


class Rig:
    """A driver, an emulator and a spare bus node on one virtual CAN channel, a memq LCM,
    and a clock advanced by ``run``; ``wrap_bus`` wraps the driver's bus, ``guardian``
    is the driver's."""

    def __init__(self, home=True, guardian=None, wrap_bus=lambda bus: bus):
        channel = f"vfm-test-{uuid.uuid4().hex}"
        self.buses = [can.Bus(interface="virtual", channel=channel) for _ in range(3)]
        self.lcm = lcm.LCM("memq://")
        self.statuses = []
        self.lcm.subscribe(STATUS_CHANNEL, lambda _, data: self.statuses.append(
            lcmt_vfm_status.decode(data)))
        self.emulator = FirmwareEmulator(self.buses[0], SteeringParams())
        self.driver = VfmDriver(lcm=self.lcm, bus=wrap_bus(self.buses[1]), home=home,
                                guardian=guardian)
        self.spare = self.buses[2]
        self.t = 0.0

    def command(self, **fields):
        """Publishes command_message(**fields) stamped now."""
        self.publish(command_message(int(1e6 * self.t), **fields).encode())

    def publish(self, data: bytes):
        self.lcm.publish(COMMAND_CHANNEL, data)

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
