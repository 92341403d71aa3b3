"""Software in the loop: the simulation station as a process behind the hardware
station's LCM channels (``vfm-drake sil``), so the controller's hardware path runs end to
end on one machine.

VFM_COMMAND -> VfmCommandDecoder -> simulation station -> VfmStatusEncoder -> VFM_STATUS
(100 Hz), and the station's rendered ``camera_image`` -> VFM_CAMERA at the camera rate.
The decoder holds the last command and applies the driver's watchdog: a command whose
utime has not changed for 100 ms turns the vibration off (the status then carries
FAULT_COMMAND_TIMEOUT). The simulation runs paced to the wall clock; when rendering cannot
keep up it runs slower than real time, and the status's ``utime`` is its own clock.
"""

from __future__ import annotations

import dataclasses as dc
import time

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.lcm import LcmInterfaceSystem, LcmPublisherSystem, LcmSubscriberSystem

from vfm_drake.hardware.camera_publisher import add_camera_image_publisher
from vfm_drake.hardware.signals import run_until_stopped
from vfm_drake.lcmtypes import lcmt_vfm_command, lcmt_vfm_status
from vfm_drake.station import make_simulation_station
from vfm_drake.station.hardware import HardwareConfig

_S = lcmt_vfm_status
# State of VfmCommandDecoder: last utime, time it changed [s], steering [rad], motor (3).
_UTIME, _CHANGED, _STEER, _MOTOR = 0, 1, 2, 3


class VfmCommandDecoder(LeafSystem):
    """The last lcmt_vfm_command as the station's inputs, off when stale.

    .. pydrake_system::

        name: VfmCommandDecoder
        input_ports:
        - vfm_command
        output_ports:
        - steering_angle_command
        - motor_command
        - command_state

    Sampled every ``period_s``; ``motor_command`` is off (0, 0, pulse period) until the
    first command and whenever the command's utime has not changed for ``timeout_s``.
    ``steering_angle_command`` holds ``initial_angle_rad`` until the first command.
    ``command_state`` (6): last utime [us], when it changed [s], steering, motor (3)."""

    def __init__(self, *, period_s: float, timeout_s: float, initial_angle_rad: float):
        LeafSystem.__init__(self)
        self._timeout = timeout_s
        self._command_port = self.DeclareAbstractInputPort(
            "vfm_command", AbstractValue.Make(lcmt_vfm_command()))
        self._state_index = self.DeclareDiscreteState(
            [0.0, -np.inf, initial_angle_rad, 0.0, 0.0, 0.1])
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
        message = self._command_port.Eval(context)
        if message.utime != x[_UTIME]:
            x[_UTIME], x[_CHANGED] = message.utime, context.get_time()
            x[_STEER] = message.steering_angle_rad
            x[_MOTOR:] = (message.motor_frequency_hz, message.duty_cycle,
                          message.pulse_period_s)
        discrete_state.get_mutable_vector(self._state_index).SetFromVector(x)

    def stale(self, context) -> bool:
        """Whether the command is older than the timeout (or there is none)."""
        x = context.get_discrete_state(self._state_index).value()
        return context.get_time() - x[_CHANGED] > self._timeout

    def _calc_steer(self, context, output):
        output.SetAtIndex(0, context.get_discrete_state(self._state_index).value()[_STEER])

    def _calc_motor(self, context, output):
        x = context.get_discrete_state(self._state_index).value()
        ok = not self.stale(context) and x[_MOTOR] > 0.0 and 0.0 <= x[_MOTOR + 1] <= 1.0 \
            and x[_MOTOR + 2] > 0.0
        output.SetFromVector(x[_MOTOR:] if ok else [0.0, 0.0, 0.1])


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
        self._command_port = self.DeclareVectorInputPort("command_state", 6)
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
        stale = now - command[_CHANGED] > self._timeout
        s.fault_flags = _S.FAULT_COMMAND_TIMEOUT if stale and command[_UTIME] != 0 else 0
        s.last_command_utime = int(command[_UTIME])
        output.set_value(s)


def make_sil_diagram(*, scenario, lcm: DrakeLcm, config: HardwareConfig = HardwareConfig(),
                     status_period_s: float = 0.01, command_period_s: float = 0.005,
                     command_timeout_s: float = 0.1):
    """The SIL diagram for a scenario with ``camera.mode: rendered``: commands sampled
    every ``command_period_s``, status published every ``status_period_s`` [s]."""
    builder = DiagramBuilder()
    builder.AddNamedSystem("lcm_interface", LcmInterfaceSystem(lcm))
    station = builder.AddNamedSystem("station", make_simulation_station(scenario))
    subscriber = builder.AddNamedSystem("command_subscriber", LcmSubscriberSystem.Make(
        channel=config.command_channel, lcm_type=lcmt_vfm_command, lcm=lcm))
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
    add_camera_image_publisher(builder, station.GetOutputPort("camera_image"), lcm=lcm,
                               frame_rate_hz=scenario.camera.frame_rate_hz,
                               channel=config.camera_channel)
    return builder.Build(), station


def run_sil(*, scenario, lcm_url: str, duration_s: float | None = None, log_file: str = "",
            ready=None) -> dict:
    """Runs the SIL paced to the wall clock until SIGINT/SIGTERM or ``duration_s``
    [simulated s]; returns the simulated and wall seconds and the final true state."""
    from vfm_drake.hardware.lcm_log import LcmLogRecorder

    scenario = dc.replace(scenario, camera=dc.replace(scenario.camera, mode="rendered"))
    lcm = DrakeLcm(lcm_url)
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
