"""Software in the loop: the simulation station as a process behind the hardware
station's LCM channels (``vfm-drake sil``), so the controller's hardware path runs end to
end on one machine.

VFM_COMMAND -> VfmCommandDecoder -> simulation station -> VfmStatusEncoder -> VFM_STATUS
(100 Hz), and the station's rendered ``camera_image`` -> VFM_CAMERA at the camera rate,
JPEG-compressed as a webcam's MJPEG stream (1.6 ms a frame; zlib took 9.9), each frame
stamped with the time of the state it shows (ExposureClock), as a camera stamps its
exposure.
The SIL applies a command exactly as the driver does (vfm_drake.hardware.command_check):
a message that is not exactly one lcmt_vfm_command is counted as malformed and ignored, a
command the checks refuse is not applied (the vibration off, the shaft held, the status
carrying FAULT_INVALID_COMMAND) until the next valid one, and with no new message for
100 ms the vibration goes off (FAULT_COMMAND_TIMEOUT). The command subscriber keeps only
the latest message between two of its updates (Drake's LcmSubscriberSystem), so unlike the
driver's the SIL's counts cover the messages it samples, not every message of a flood.
The simulation runs paced to the wall clock; when rendering cannot keep up it runs slower
than real time, and the status's ``utime`` is its own clock.
"""

from __future__ import annotations

import dataclasses as dc
import time

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.lcm import (
    LcmInterfaceSystem,
    LcmPublisherSystem,
    LcmSubscriberSystem,
    SerializerInterface,
)

from vfm_drake.hardware.camera_publisher import ExposureClock, add_camera_image_publisher
from vfm_drake.hardware.command_check import MalformedCommand, command_error, decode_command
from vfm_drake.hardware.lcm_url import check_lcm_url
from vfm_drake.hardware.signals import run_until_stopped
from vfm_drake.lcmtypes import lcmt_vfm_command, lcmt_vfm_status
from vfm_drake.lcmtypes.channels import with_receive_buffer
from vfm_drake.station import make_simulation_station
from vfm_drake.station.hardware import HardwareConfig

_S = lcmt_vfm_status
# State of VfmCommandDecoder: messages decoded, time of the last [s], utime of the applied
# command [us], steering [rad], motor (3), last command refused (0/1), refused count,
# malformed count.
(_SEQUENCE, _CHANGED, _UTIME, _STEER, _MOTOR, _INVALID, _INVALID_COUNT,
 _MALFORMED_COUNT) = 0, 1, 2, 3, 4, 7, 8, 9
_STATE_SIZE = 10
_MOTOR_OFF = (0.0, 0.0, 0.1)
_INT64 = (-2.0**63, 2.0**63 - 1024)   # the doubles that fit an int64


@dc.dataclass(frozen=True)
class ReceivedCommand:
    """The SIL's command subscriber's value: the latest VFM_COMMAND that decoded, how
    many did (``sequence``) and how many did not (``malformed_count``)."""

    message: lcmt_vfm_command = dc.field(default_factory=lcmt_vfm_command)
    sequence: int = 0
    malformed_count: int = 0


class CheckedCommandSerializer(SerializerInterface):
    """VFM_COMMAND bytes -> ReceivedCommand by command_check.decode_command, for an
    LcmSubscriberSystem; bytes that do not decode keep the last command."""

    def CreateDefaultValue(self):
        return AbstractValue.Make(ReceivedCommand())

    def Deserialize(self, buffer, abstract_value):
        previous = abstract_value.get_value()
        try:
            message = decode_command(buffer)
        except MalformedCommand:
            abstract_value.set_value(dc.replace(
                previous, malformed_count=previous.malformed_count + 1))
            return
        abstract_value.set_value(dc.replace(previous, message=message,
                                            sequence=previous.sequence + 1))

    def Serialize(self, abstract_value):
        return abstract_value.get_value().message.encode()


class VfmCommandDecoder(LeafSystem):
    """The received commands as the station's inputs, checked as the driver checks them.

    .. pydrake_system::

        name: VfmCommandDecoder
        input_ports:
        - vfm_command
        output_ports:
        - steering_angle_command
        - motor_command
        - command_state

    ``vfm_command`` is a ReceivedCommand. Sampled every ``period_s``; ``motor_command`` is
    off (0, 0, 0.1) until the first valid command, after a refused one and whenever no
    message has decoded for ``timeout_s``. ``steering_angle_command`` holds
    ``initial_angle_rad`` until the first valid command and the last valid one after.
    ``command_state`` (10): messages decoded, when the last did [s], utime of the applied
    command [us], steering [rad], motor (3), last command refused (0/1), refused and
    malformed counts."""

    def __init__(self, *, period_s: float, timeout_s: float, initial_angle_rad: float):
        LeafSystem.__init__(self)
        self._timeout = timeout_s
        self._command_port = self.DeclareAbstractInputPort(
            "vfm_command", AbstractValue.Make(ReceivedCommand()))
        initial = np.zeros(_STATE_SIZE)
        initial[_CHANGED], initial[_STEER] = -np.inf, initial_angle_rad
        initial[_MOTOR:_MOTOR + 3] = _MOTOR_OFF
        self._state_index = self.DeclareDiscreteState(initial)
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)
        self._steer_port = self.DeclareVectorOutputPort(
            "steering_angle_command", 1, self._calc_steer,
            prerequisites_of_calc={self.xd_ticket()})
        self._motor_port = self.DeclareVectorOutputPort(
            "motor_command", 3, self._calc_motor,
            prerequisites_of_calc={self.xd_ticket(), self.time_ticket()})
        self._state_port = self.DeclareStateOutputPort("command_state", self._state_index)

    def _update(self, context, discrete_state):
        x = context.get_discrete_state(self._state_index).value().copy()
        received = self._command_port.Eval(context)
        x[_MALFORMED_COUNT] = received.malformed_count
        if received.sequence != x[_SEQUENCE]:
            x[_SEQUENCE], x[_CHANGED] = received.sequence, context.get_time()
            message = received.message
            if command_error(message) is None:
                x[_UTIME], x[_STEER], x[_INVALID] = message.utime, \
                    message.steering_angle_rad, 0.0
                x[_MOTOR:_MOTOR + 3] = (message.motor_frequency_hz, message.duty_cycle,
                                        message.pulse_period_s)
            else:
                x[_INVALID], x[_INVALID_COUNT] = 1.0, x[_INVALID_COUNT] + 1
                x[_MOTOR:_MOTOR + 3] = _MOTOR_OFF
        discrete_state.get_mutable_vector(self._state_index).SetFromVector(x)

    def stale(self, context) -> bool:
        """Whether no message has decoded for the timeout (or none ever has)."""
        x = context.get_discrete_state(self._state_index).value()
        return context.get_time() - x[_CHANGED] > self._timeout

    def _calc_steer(self, context, output):
        output.SetAtIndex(0, context.get_discrete_state(self._state_index).value()[_STEER])

    def _calc_motor(self, context, output):
        x = context.get_discrete_state(self._state_index).value()
        on = not self.stale(context) and x[_MOTOR] > 0.0
        output.SetFromVector(x[_MOTOR:_MOTOR + 3] if on else _MOTOR_OFF)


class VfmStatusEncoder(LeafSystem):
    """The simulated shaft and the applied command as an lcmt_vfm_status (homed and
    running, as a started firmware).

    .. pydrake_system::

        name: VfmStatusEncoder
        input_ports:
        - steering_angle_measured
        - motor_command
        - command_state
        output_ports:
        - vfm_status
    """

    def __init__(self, *, timeout_s: float):
        LeafSystem.__init__(self)
        self._timeout = timeout_s
        self._angle_port = self.DeclareVectorInputPort("steering_angle_measured", 1)
        self._motor_port = self.DeclareVectorInputPort("motor_command", 3)
        self._command_port = self.DeclareVectorInputPort("command_state", _STATE_SIZE)
        self.DeclareAbstractOutputPort("vfm_status",
                                       lambda: AbstractValue.Make(lcmt_vfm_status()),
                                       self._calc)

    def _calc(self, context, output):
        s = lcmt_vfm_status()
        now = context.get_time()
        s.utime = int(1e6 * now)
        s.steering_angle_measured_rad = float(self._angle_port.Eval(context)[0])
        s.homed = s.running = True
        frequency = float(self._motor_port.Eval(context)[0])
        s.motor_state = _S.MOTOR_ON if frequency > 0.0 else _S.MOTOR_OFF
        s.motor_frequency_hz = frequency
        command = self._command_port.Eval(context)
        stale = now - command[_CHANGED] > self._timeout and command[_SEQUENCE] > 0
        s.fault_flags = (_S.FAULT_COMMAND_TIMEOUT if stale else 0) | (
            _S.FAULT_INVALID_COMMAND if command[_INVALID] else 0)
        s.last_command_utime = int(np.clip(command[_UTIME], *_INT64))
        s.malformed_lcm_count = int(min(command[_MALFORMED_COUNT], 2**31 - 1))
        s.invalid_command_count = int(min(command[_INVALID_COUNT], 2**31 - 1))
        output.set_value(s)


def make_sil_diagram(*, scenario, lcm: DrakeLcm, config: HardwareConfig = HardwareConfig(),
                     status_period_s: float = 0.01, command_period_s: float = 0.005,
                     command_timeout_s: float = 0.1):
    """The SIL diagram: commands sampled every ``command_period_s``, status published
    every ``status_period_s`` [s], and with ``camera.mode: rendered`` (what ``run_sil``
    runs) the camera's frames."""
    builder = DiagramBuilder()
    builder.AddNamedSystem("lcm_interface", LcmInterfaceSystem(lcm))
    station = builder.AddNamedSystem("station", make_simulation_station(scenario))
    subscriber = builder.AddNamedSystem("command_subscriber", LcmSubscriberSystem(
        channel=config.command_channel, serializer=CheckedCommandSerializer(), lcm=lcm))
    decoder = builder.AddNamedSystem("command_decoder", VfmCommandDecoder(
        period_s=command_period_s, timeout_s=command_timeout_s,
        initial_angle_rad=scenario.initial_state.shaft_angle_rad))
    builder.Connect(subscriber.get_output_port(), decoder.GetInputPort("vfm_command"))
    for name in ("steering_angle_command", "motor_command"):
        builder.Connect(decoder.GetOutputPort(name), station.GetInputPort(name))
    encoder = builder.AddNamedSystem("status_encoder", VfmStatusEncoder(
        timeout_s=command_timeout_s))
    builder.Connect(station.GetOutputPort("steering_angle_measured"),
                    encoder.GetInputPort("steering_angle_measured"))
    builder.Connect(decoder.GetOutputPort("motor_command"),
                    encoder.GetInputPort("motor_command"))
    builder.Connect(decoder.GetOutputPort("command_state"),
                    encoder.GetInputPort("command_state"))
    publisher = builder.AddNamedSystem("status_publisher", LcmPublisherSystem.Make(
        channel=config.status_channel, lcm_type=lcmt_vfm_status, lcm=lcm,
        publish_period=status_period_s))
    builder.Connect(encoder.GetOutputPort("vfm_status"), publisher.get_input_port())
    if station.HasOutputPort("camera_image"):
        period = 1.0 / scenario.camera.frame_rate_hz
        simulation = scenario.simulation
        fused = simulation.fused and simulation.fidelity != "multibody"
        exposure = builder.AddNamedSystem("exposure_clock", ExposureClock(
            period_s=period, state_period_s=simulation.fused_block_period_s if fused
            else None))
        add_camera_image_publisher(builder, station.GetOutputPort("camera_image"), lcm=lcm,
                                   frame_rate_hz=scenario.camera.frame_rate_hz,
                                   channel=config.camera_channel, compression="jpeg",
                                   exposure_time_port=exposure.get_output_port())
    return builder.Build(), station


def run_sil(*, scenario, lcm_url: str, duration_s: float | None = None, log_file: str = "",
            ready=None) -> dict:
    """Runs the SIL paced to the wall clock until SIGINT/SIGTERM or ``duration_s``
    [simulated s]; returns the simulated and wall seconds and the final true state."""
    from vfm_drake.hardware.lcm_log import LcmLogRecorder

    scenario = dc.replace(scenario, camera=dc.replace(scenario.camera, mode="rendered"))
    lcm_url = with_receive_buffer(lcm_url)  # the camera's frames reach every socket
    lcm = DrakeLcm(check_lcm_url(lcm_url))
    recorder = LcmLogRecorder(lcm_url, log_file) if log_file else None
    diagram, station = make_sil_diagram(scenario=scenario, lcm=lcm)
    simulator = Simulator(diagram)
    simulator.set_target_realtime_rate(1.0)
    root = simulator.get_mutable_context()
    end = duration_s if duration_s is not None else float("inf")
    wall = time.monotonic()
    try:
        run_until_stopped(simulator, end, ready=ready, chunk_s=0.05)
    finally:
        if recorder is not None:
            recorder.close()
    wall = time.monotonic() - wall
    state = station.GetOutputPort("object_state").Eval(station.GetMyContextFromRoot(root))
    return {"sim_seconds": root.get_time(), "wall_seconds": wall,
            "real_time_factor": root.get_time() / wall,
            "final_state": [float(v) for v in state]}
