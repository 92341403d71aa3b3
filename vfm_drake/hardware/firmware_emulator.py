"""FirmwareEmulator: a python-can node that behaves as the VFM firmware does on its CAN
bus (vfm_drake.hardware.can_protocol), for the driver's tests and for
``vfm-drake driver --can-interface virtual``.

- Home (0x19) turns the shaft at 0.5 duty (the firmware's homing) until the optical switch
  at the raw angle 0, zeroes the encoder there, sets the target to 0 and only then replies.
- Start (0x17) is refused (reply byte 1 = 0) until homed; then the position loop runs. As
  in the firmware, whose Controller::start only sets RUN (PID::start runs once, when the
  gains are set at boot), a start keeps the target and the PI integral: after a stop and
  a start the loop resumes where it stood.
- Absolute/incremental position (0x20/0x21) set the loop's target and reply with the
  encoder reading; the loop is vfm_drake.physics.steering.SteeringLoop (the firmware's PI
  on counts and the geared motor) ticking at its control period.
- The ERM extension (0x22) sets the vibration; stop (0x18) stops the loop and the ERM.
- Frames on other ids are not for it; frames on its id that do not parse get the
  firmware's 0xFF reply.

The emulator keeps its own clock ``now_s``: ``step_to(t)`` processes the received frames
and advances the shaft to t, so a test can run it in lock-step with the driver, and
``start_thread()`` runs it against the wall clock. ``vibration_log`` lists (time [s],
frequency [Hz]) of every change of the ERM frequency, on the emulator's clock. Setting
``replying = False`` emulates a firmware that hangs: it still acts on frames but sends
nothing.
"""

from __future__ import annotations

import math
import threading
import time

import can

from vfm_drake.hardware import can_protocol as cp
from vfm_drake.physics.steering import SteeringLoop

# Homing: the firmware turns the shaft at half duty until the switch.
_HOMING_DUTY = 0.5


class FirmwareEmulator:
    """The VFM firmware on ``bus`` (a python-can Bus), with the shaft of ``steering``
    (vfm_drake.config.SteeringParams) starting ``initial_angle_rad`` before the homing
    switch."""

    def __init__(self, bus: can.BusABC, steering, *, initial_angle_rad: float = -0.5):
        self._bus = bus
        self._loop = SteeringLoop(steering)
        self.now_s = 0.0
        self.alpha_rad = initial_angle_rad   # raw shaft angle; the switch is at 0
        self._rate = 0.0
        self._integral = 0.0
        self._target_rad = 0.0
        self.homed = False
        self.homing = False
        self.running = False
        self.vibration = (0.0, 0.0, 0.0)     # frequency [Hz], duty, pulse period [s]
        self.vibration_log = []
        self.replying = True
        self.frames_received = []            # (time [s], code) of every valid frame
        self._tick_time = 0.0
        self._thread = None
        self._stop = threading.Event()
        self._lock = threading.Lock()

    @property
    def integral(self) -> float:
        """The position loop's integral term i [PID output units]."""
        return self._integral

    def measured_angle_rad(self) -> float:
        """The encoder reading relative to home [rad] (0 before homing)."""
        return self._loop.measured_angle(self.alpha_rad) if self.homed else 0.0

    def _reply(self, frame: cp.Frame) -> None:
        if self.replying:
            self._bus.send(cp.encode(frame))

    def _set_vibration(self, frequency_hz, duty, period_s):
        if frequency_hz != self.vibration[0]:
            self.vibration_log.append((self.now_s, frequency_hz))
        self.vibration = (frequency_hz, duty, period_s)

    def _handle(self, message: can.Message) -> None:
        if message.arbitration_id != cp.NODE_ID or message.is_extended_id:
            return
        try:
            frame = cp.decode(message, allowed=cp.COMMANDS)
        except cp.MalformedFrame:
            self._reply(cp.Frame(cp.REPLY_UNKNOWN))
            return
        self.frames_received.append((self.now_s, frame.code))
        position = self.measured_angle_rad()
        if frame.code == cp.CMD_START:
            self.running = self.homed
            self._reply(cp.Frame(cp.CMD_START, int(self.running)))
        elif frame.code == cp.CMD_STOP:
            self.running = False
            self._set_vibration(0.0, 0.0, 0.0)
            self._reply(cp.Frame(cp.CMD_STOP))
        elif frame.code == cp.CMD_HOME:
            self.running = False
            self.homing = True
        elif frame.code in (cp.CMD_ABSOLUTE, cp.CMD_INCREMENTAL):
            self._target_rad = frame.value + (position if frame.code == cp.CMD_INCREMENTAL
                                              else 0.0)
            self._reply(cp.Frame(frame.code, value=position))
        else:
            self._set_vibration(frame.value, frame.flag / 255.0, 1e-3 * frame.period_ms)
            self._reply(cp.Frame(cp.CMD_VIBRATION, int(frame.value > 0.0), value=position))

    def _tick(self) -> None:
        loop = self._loop
        if self.homing:
            dead = loop.breakaway
            target_rate = loop.w_max * (_HOMING_DUTY - dead) / (1.0 - dead)
            delta = self._rate - target_rate
            self.alpha_rad += target_rate * loop.h + delta * loop.gain
            self._rate = target_rate + delta * loop.decay
            if self.alpha_rad >= 0.0:     # the optical switch: zero the encoder here
                self.alpha_rad -= math.floor(self.alpha_rad * loop.counts_per_rad) / (
                    loop.counts_per_rad)
                self.homing, self.homed, self._rate = False, True, 0.0
                self._target_rad = 0.0
                self._reply(cp.Frame(cp.CMD_HOME))
        elif self.running:
            self.alpha_rad, self._rate, self._integral = loop.step(
                self.alpha_rad, self._rate, self._integral, self._target_rad)
        else:
            self._rate *= loop.decay   # motor off: the shaft coasts to rest
            self.alpha_rad += self._rate * loop.h

    def step_to(self, t_s: float) -> None:
        """Handles every frame received so far, then advances the shaft to ``t_s`` [s]."""
        with self._lock:
            while (message := self._bus.recv(timeout=0.0)) is not None:
                self._handle(message)
            while self._tick_time + self._loop.h <= t_s:
                self._tick_time += self._loop.h
                self.now_s = self._tick_time
                self._tick()
            self.now_s = max(self.now_s, t_s)

    def start_thread(self) -> None:
        """Runs the emulator on the wall clock (from 0 at this call) in a daemon thread
        until ``stop_thread()``."""
        origin = time.monotonic()

        def run():
            while not self._stop.is_set():
                try:
                    message = self._bus.recv(timeout=self._loop.h)
                    with self._lock:
                        if message is not None:
                            self._handle(message)
                    self.step_to(time.monotonic() - origin)
                except can.CanError:
                    continue   # a datagram that is no CAN frame (udp_multicast)

        self._thread = threading.Thread(target=run, name="vfm-firmware-emulator",
                                        daemon=True)
        self._thread.start()

    def stop_thread(self) -> None:
        """Stops the thread of ``start_thread()`` (if any), waits for it, and handles the
        frames still queued (a driver's last stop among them)."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
            self._thread = None
        self.step_to(self.now_s)

    def state(self) -> dict:
        """A JSON-able summary: homed, running, vibration and the last frame's code."""
        with self._lock:
            last = self.frames_received[-1][1] if self.frames_received else None
            return {"homed": self.homed, "running": self.running,
                    "vibration_frequency_hz": self.vibration[0],
                    "measured_angle_rad": self.measured_angle_rad(),
                    "last_command_code": last, "frames_received": len(self.frames_received)}
