"""VfmDriver: bridges LCM (VFM_COMMAND in, VFM_STATUS out) to the VFM firmware on CAN
(vfm_drake.hardware.can_protocol); ``run_driver`` is the process behind ``vfm-drake
driver``.

At start it homes the firmware (0x19, whose reply comes when homing is done) and then
starts it (0x17); the firmware refuses a start before homing and so does the driver: with
``home=False`` on a firmware that has not homed, the start is refused, FAULT_NOT_HOMED is
set and no command is ever forwarded. Once running, every tick (``tick_period_s``, 5 ms)
it sends the latest absolute steering target (0x20), whose reply carries the measured
position, and sends the ERM drive (0x22, our extension) when it changes; it publishes
lcmt_vfm_status every tick (200 Hz).

Fail-safe, in every case the vibration goes off (an off frame is sent) and a fault flag
is set while the cause lasts:
- no fresh VFM_COMMAND for ``command_timeout_s`` (100 ms): FAULT_COMMAND_TIMEOUT;
- no reply from the firmware for ``firmware_timeout_s`` (100 ms; ``homing_timeout_s``,
  10 s, while it homes): FAULT_FIRMWARE_TIMEOUT;
- a command that vfm_drake.hardware.command_check refuses: FAULT_INVALID_COMMAND (not
  applied; ``invalid_command_count``) until the next valid command;
- any exception in the command or CAN path: FAULT_DRIVER_ERROR (``driver_error_count``),
  the command dropped until the next valid one; the loop goes on;
- with a ``guardian`` (vfm_drake.hardware.guardian), the guardian gone: FAULT_NO_GUARDIAN.
Messages on VFM_COMMAND that are not exactly one lcmt_vfm_command and CAN frames on the
VFM's id that do not parse are counted (``malformed_lcm_count``, ``malformed_can_count``)
and ignored. ``close()`` sends the ERM off and stop (0x18).

LCM is the lcm package's ``lcm.LCM`` (not DrakeLcm, whose Python ``Subscribe`` leaves the
subscription's queue at one message: of a burst on udpm its handler sees one). The command
subscription queues up to COMMAND_QUEUE_CAPACITY messages and every spin handles up to
MAX_MESSAGES_PER_SPIN of them (and as many CAN frames), so every message LCM receives is
counted, while a flood on either side cannot starve the tick. A status that cannot be
published (``publish`` raises) is counted in ``publish_failures``, with
``publish_failing_since`` [s] the start of the current run of failures.

The driver takes its clock as an argument of ``spin_once(now_s)``, so tests run it in
lock-step with a FirmwareEmulator; ``run_driver`` uses the wall clock.
"""

from __future__ import annotations

import math
import time

import can

from vfm_drake.errors import InputError
from vfm_drake.hardware import can_protocol as cp
from vfm_drake.hardware.can_bus import open_can_bus
from vfm_drake.hardware.command_check import MalformedCommand, command_error, decode_command
from vfm_drake.hardware.lcm_url import open_lcm
from vfm_drake.hardware.signals import stop_on_signals
from vfm_drake.lcmtypes import lcmt_vfm_status
from vfm_drake.lcmtypes.channels import COMMAND_CHANNEL, STATUS_CHANNEL

_S = lcmt_vfm_status
_OFF = (0.0, 0.0, 0.0)
_INT32_MAX = 2**31 - 1
COMMAND_QUEUE_CAPACITY = 100000
MAX_MESSAGES_PER_SPIN = 250
# run_driver gives up (and says so) after this long without a status published [s].
PUBLISH_GIVE_UP_S = 1.0


class VfmDriver:
    """LCM <-> CAN for one VFM; see the module docstring. ``lcm`` is an ``lcm.LCM``,
    ``bus`` a python-can bus, ``guardian`` (optional) has ``alive()``."""

    def __init__(self, *, lcm, bus, home: bool = True, guardian=None,
                 tick_period_s: float = 0.005, command_timeout_s: float = 0.1,
                 firmware_timeout_s: float = 0.1, homing_timeout_s: float = 10.0,
                 now_s: float = 0.0):
        self._lcm, self._bus, self._guardian = lcm, bus, guardian
        self.tick_period_s = tick_period_s
        self.command_timeout_s = command_timeout_s
        self.firmware_timeout_s = firmware_timeout_s
        self.homing_timeout_s = homing_timeout_s
        self.homed = False
        self.running = False
        self.stage = "homing" if home else "starting"
        self.measured_angle_rad = 0.0
        self.vibration = _OFF   # applied: frequency [Hz], duty, period [s]
        self.vibration_on_firmware = False
        self.fault_flags = 0
        self.malformed_lcm_count = 0
        self.malformed_can_count = 0
        self.invalid_command_count = 0
        self.driver_error_count = 0
        self.last_error = ""    # the latest refused command's or exception's one line
        self.frames_sent = 0
        self.statuses_published = 0
        self.publish_failures = 0
        self.publish_failing_since = None
        self._command = None            # latest valid lcmt_vfm_command
        self._command_time = -math.inf  # driver time it arrived
        self._not_homed = False
        self._last_reply_time = now_s
        self.next_tick_s = now_s
        self._now = now_s
        self._sent_vibration = None
        subscription = self._lcm.subscribe(COMMAND_CHANNEL, self._on_lcm)
        subscription.set_queue_capacity(COMMAND_QUEUE_CAPACITY)
        self._guarded(self._send, cp.Frame(cp.CMD_HOME if home else cp.CMD_START))

    def _guarded(self, action, *args) -> None:
        try:
            action(*args)
        except Exception as e:   # nothing on LCM or CAN may end the driver
            self._on_error(e)

    def _on_error(self, error: Exception) -> None:
        self.driver_error_count += 1
        self.last_error = f"{type(error).__name__}: {error}"
        self.fault_flags |= _S.FAULT_DRIVER_ERROR
        self._command = None
        self.vibration = _OFF
        try:
            self._bus.send(cp.encode(cp.vibration_off_frame()))
            self._sent_vibration = _OFF
        except Exception:   # the bus itself fails: the firmware timeout will show it
            self._sent_vibration = None

    def _send(self, frame: cp.Frame) -> None:
        try:
            self._bus.send(cp.encode(frame))
            self.frames_sent += 1
        except can.CanError:
            pass   # a full or absent bus shows up as missing replies: the firmware timeout

    def _on_lcm(self, _channel: str, data: bytes) -> None:
        self._guarded(self._on_command, data)

    def _on_command(self, data: bytes) -> None:
        try:
            message = decode_command(data)
        except MalformedCommand:
            self.malformed_lcm_count += 1
            return
        self._command_time = self._now
        error = command_error(message)
        if error is not None:
            self.invalid_command_count += 1
            self.last_error = error
            self.fault_flags |= _S.FAULT_INVALID_COMMAND
            self._command = None
            return
        self.fault_flags &= ~(_S.FAULT_INVALID_COMMAND | _S.FAULT_DRIVER_ERROR)
        self._command = message

    def _handle_lcm(self) -> None:
        for _ in range(MAX_MESSAGES_PER_SPIN):
            if self._lcm.handle_timeout(0) <= 0:
                return

    def _on_reply(self, frame: cp.Frame, now_s: float) -> None:
        self._last_reply_time = now_s
        if frame.code == cp.CMD_HOME:
            self.homed = True
            if self.stage == "homing":
                self.stage = "starting"
                self._send(cp.Frame(cp.CMD_START))
        elif frame.code == cp.CMD_START:
            self.running = bool(frame.flag)
            self.homed = self.homed or self.running
            self._not_homed = not self.running
            if self.stage == "starting":
                self.stage = "running" if self.running else "refused"
        elif frame.code == cp.CMD_STOP:
            self.running = False
            self.vibration_on_firmware = False
        elif frame.code in (cp.CMD_ABSOLUTE, cp.CMD_INCREMENTAL):
            self.measured_angle_rad = frame.value
        elif frame.code == cp.CMD_VIBRATION:
            self.measured_angle_rad = frame.value
            self.vibration_on_firmware = bool(frame.flag)

    def _read_can(self, now_s: float) -> None:
        for _ in range(MAX_MESSAGES_PER_SPIN):
            if (message := self._bus.recv(timeout=0.0)) is None:
                return
            if message.arbitration_id != cp.NODE_ID or message.is_extended_id:
                continue   # another node's frame
            try:
                frame = cp.decode(message)
            except cp.MalformedFrame:
                self.malformed_can_count += 1
                continue
            if frame.code == cp.REPLY_UNKNOWN:
                self.malformed_can_count += 1   # the firmware did not understand a frame
                self._last_reply_time = now_s
                continue
            self._on_reply(frame, now_s)

    def _wanted_vibration(self, now_s: float):
        stale = now_s - self._command_time > self.command_timeout_s
        dead = now_s - self._last_reply_time > (
            self.homing_timeout_s if self.stage == "homing" else self.firmware_timeout_s)
        unguarded = self._guardian is not None and not self._guardian.alive()
        self._set_flag(_S.FAULT_COMMAND_TIMEOUT, stale and self.stage == "running")
        self._set_flag(_S.FAULT_FIRMWARE_TIMEOUT, dead)
        self._set_flag(_S.FAULT_NOT_HOMED, self._not_homed)
        self._set_flag(_S.FAULT_NO_GUARDIAN, unguarded)
        if self.stage != "running" or stale or dead or unguarded or self._command is None:
            return _OFF
        c = self._command
        return (c.motor_frequency_hz, c.duty_cycle, c.pulse_period_s) \
            if c.motor_frequency_hz > 0.0 else _OFF

    def _set_flag(self, flag: int, on: bool) -> None:
        self.fault_flags = (self.fault_flags | flag) if on else (self.fault_flags & ~flag)

    def spin_once(self, now_s: float) -> None:
        """Handles the LCM messages and CAN replies received so far; at each tick (every
        ``tick_period_s`` of ``now_s`` [s]) checks the watchdogs, sends the commands and
        publishes the status."""
        self._now = now_s
        self._guarded(self._handle_lcm)
        self._guarded(self._read_can, now_s)
        if now_s < self.next_tick_s:
            return
        self.next_tick_s = max(self.next_tick_s + self.tick_period_s, now_s)
        self._guarded(self._tick, now_s)
        self._publish(now_s)

    def _tick(self, now_s: float) -> None:
        vibration = self._wanted_vibration(now_s)
        if self.stage == "running":
            if self._command is not None:
                self._send(cp.Frame(cp.CMD_ABSOLUTE, value=self._command.steering_angle_rad))
            else:
                self._send(cp.Frame(cp.CMD_INCREMENTAL, value=0.0))
        elif self.stage == "refused":
            self._send(cp.Frame(cp.CMD_INCREMENTAL, value=0.0))   # keeps the link checked
        if vibration != self._sent_vibration or (
                vibration[0] == 0.0 and self.vibration_on_firmware):
            self._send(cp.vibration_frame(*vibration) if vibration[0] > 0.0
                       else cp.vibration_off_frame())
            self._sent_vibration = vibration
        self.vibration = vibration

    def status(self, now_s: float) -> lcmt_vfm_status:
        """The lcmt_vfm_status the driver would publish at ``now_s``."""
        s = lcmt_vfm_status()
        s.utime = int(1e6 * now_s)
        s.steering_angle_measured_rad = self.measured_angle_rad
        s.homed, s.running = self.homed, self.running
        s.motor_state = _S.MOTOR_ON if self.vibration[0] > 0.0 else _S.MOTOR_OFF
        s.motor_frequency_hz = self.vibration[0]
        s.fault_flags = self.fault_flags
        s.last_command_utime = self._command.utime if self._command is not None else 0
        s.malformed_lcm_count = min(self.malformed_lcm_count, _INT32_MAX)
        s.malformed_can_count = min(self.malformed_can_count, _INT32_MAX)
        s.invalid_command_count = min(self.invalid_command_count, _INT32_MAX)
        s.driver_error_count = min(self.driver_error_count, _INT32_MAX)
        return s

    def _publish(self, now_s: float) -> None:
        try:
            self._lcm.publish(STATUS_CHANNEL, self.status(now_s).encode())
        except OSError as e:
            self.publish_failures += 1
            self.last_error = f"publishing VFM_STATUS: {e}"
            if self.publish_failing_since is None:
                self.publish_failing_since = now_s
            return
        self.publish_failing_since = None
        self.statuses_published += 1

    def close(self) -> None:
        """Turns the vibration off and stops the firmware (0x18)."""
        self._guarded(self._send, cp.vibration_off_frame())
        self._guarded(self._send, cp.Frame(cp.CMD_STOP))
        self.vibration = _OFF


def run_driver(*, can_interface: str, can_channel: str, lcm_url: str, steering=None,
               home: bool = True, duration_s: float | None = None, log_file: str = "",
               ready=None) -> dict:
    """Runs the driver on the wall clock until SIGINT/SIGTERM (or ``duration_s``), then
    sends stop; returns a summary. ``can_interface`` is one of
    vfm_drake.hardware.can_bus.INTERFACES. With ``virtual`` a FirmwareEmulator
    (``steering``: SteeringParams) runs in this process on the same virtual channel, since
    python-can's virtual bus does not cross processes; on any other interface a guardian
    process (vfm_drake.hardware.guardian) stops the VFM if this process dies.
    ``log_file`` records the LCM traffic (vfm_drake.hardware.lcm_log). ``ready``, if given,
    is called once the first status is out. Raises InputError (one line) for a URL or a
    channel that cannot be opened, and when no status could be published for
    PUBLISH_GIVE_UP_S."""
    from vfm_drake.hardware.lcm_log import LcmLogRecorder

    lcm = open_lcm(lcm_url)
    bus = open_can_bus(can_interface=can_interface, can_channel=can_channel)
    emulator = emulator_bus = recorder = guardian = None
    try:
        if can_interface == "virtual":
            from vfm_drake.config import SteeringParams
            from vfm_drake.hardware.firmware_emulator import FirmwareEmulator

            emulator_bus = open_can_bus(can_interface="virtual", can_channel=can_channel)
            emulator = FirmwareEmulator(emulator_bus, steering or SteeringParams())
            emulator.start_thread()
        else:
            from vfm_drake.hardware.guardian import Guardian

            guardian = Guardian(can_interface=can_interface, can_channel=can_channel)
        recorder = LcmLogRecorder(lcm_url, log_file) if log_file else None
        origin = time.monotonic()
        driver = VfmDriver(lcm=lcm, bus=bus, home=home, guardian=guardian)
        try:
            with stop_on_signals() as stop:
                driver.spin_once(0.0)
                if ready and driver.publish_failing_since is None:
                    ready()
                while not stop.is_set():
                    now = time.monotonic() - origin
                    if duration_s is not None and now >= duration_s:
                        break
                    if driver.publish_failing_since is not None and (
                            now - driver.publish_failing_since >= PUBLISH_GIVE_UP_S
                            or driver.statuses_published == 0):
                        raise InputError(f"--lcm-url {lcm_url}: cannot publish on it "
                                         f"({driver.last_error})")
                    driver.spin_once(now)
                    time.sleep(max(0.0, min(0.001, driver.next_tick_s - (
                        time.monotonic() - origin))))
        finally:
            driver.close()
            elapsed = time.monotonic() - origin
    finally:
        if guardian is not None:
            guardian.close()
        if emulator is not None:
            emulator.stop_thread()
        bus.shutdown()
        if emulator_bus is not None:
            emulator_bus.shutdown()
        if recorder is not None:
            recorder.close()
    return {"seconds": elapsed, "statuses_published": driver.statuses_published,
            "status_rate_hz": driver.statuses_published / max(elapsed, 1e-9),
            "frames_sent": driver.frames_sent, "homed": driver.homed,
            "fault_flags": driver.fault_flags,
            "malformed_lcm_count": driver.malformed_lcm_count,
            "malformed_can_count": driver.malformed_can_count,
            "invalid_command_count": driver.invalid_command_count,
            "driver_error_count": driver.driver_error_count,
            "publish_failures": driver.publish_failures, "last_error": driver.last_error,
            "guardian": guardian is not None,
            "emulator": emulator.state() if emulator is not None else None}
