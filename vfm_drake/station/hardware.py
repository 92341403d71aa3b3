"""make_hardware_station: the VFM behind LCM, with the simulation station's ports (less
the ground-truth ``object_state``), so make_controller drives it unchanged (docs/design.md,
"Station boundary" and "Hardware").

- input ``steering_angle_command`` (1) [rad] and ``motor_command`` (3: frequency_hz,
  duty_cycle, pulse_period_s) -> VfmCommandEncoder -> LcmPublisherSystem on VFM_COMMAND
  every ``command_period_s`` (10 ms);
- LcmSubscriberSystem on VFM_STATUS -> VfmStatusDecoder -> output
  ``steering_angle_measured`` (1) [rad] and ``vfm_status`` (the lcmt_vfm_status itself:
  homed, running, fault flags);
- LcmSubscriberSystem on the camera channel (Drake's lcmt_image_array, zlib-compressed
  colour images, as ImageToLcmImageArrayT publishes them) -> LcmImageArrayToImages ->
  output ``camera_image`` (ImageRgba8U).

An LcmInterfaceSystem in the diagram pumps the LCM subscriptions as the simulator
advances; run it with ``Simulator.set_target_realtime_rate(1)``.
"""

from __future__ import annotations

import dataclasses as dc

from drake import lcmt_image_array
from pydrake.common.value import AbstractValue
from pydrake.lcm import DrakeLcm
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.lcm import LcmInterfaceSystem, LcmPublisherSystem, LcmSubscriberSystem
from pydrake.systems.sensors import LcmImageArrayToImages

from vfm_drake.lcmtypes import lcmt_vfm_command, lcmt_vfm_status
from vfm_drake.lcmtypes.channels import (
    CAMERA_CHANNEL,
    COMMAND_CHANNEL,
    STATUS_CHANNEL,
    with_receive_buffer,
)


@dc.dataclass
class HardwareConfig:
    """Where the hardware station talks: the LCM URL (udpm://...?ttl=0 between processes
    on one host, memq:// in one process), the channels and the command period [s]."""

    lcm_url: str = "udpm://239.255.76.67:7667?ttl=0"
    command_channel: str = COMMAND_CHANNEL
    status_channel: str = STATUS_CHANNEL
    camera_channel: str = CAMERA_CHANNEL
    command_period_s: float = 0.01


class VfmCommandEncoder(LeafSystem):
    """The station's command inputs as an lcmt_vfm_command.

    .. pydrake_system::

        name: VfmCommandEncoder
        input_ports:
        - steering_angle_command
        - motor_command
        output_ports:
        - vfm_command

    ``utime`` is the context time [us]."""

    def __init__(self):
        LeafSystem.__init__(self)
        self._steering_port = self.DeclareVectorInputPort("steering_angle_command", 1)
        self._motor_port = self.DeclareVectorInputPort("motor_command", 3)
        self._command_port = self.DeclareAbstractOutputPort(
            "vfm_command", lambda: AbstractValue.Make(lcmt_vfm_command()), self._calc)

    def _calc(self, context, output):
        message = lcmt_vfm_command()
        message.utime = int(1e6 * context.get_time())
        message.steering_angle_rad = float(self._steering_port.Eval(context)[0])
        frequency, duty, period = (float(v) for v in self._motor_port.Eval(context))
        message.motor_frequency_hz, message.duty_cycle, message.pulse_period_s = (
            frequency, duty, period)
        output.set_value(message)


class VfmStatusDecoder(LeafSystem):
    """The measured steering angle out of an lcmt_vfm_status.

    .. pydrake_system::

        name: VfmStatusDecoder
        input_ports:
        - vfm_status
        output_ports:
        - steering_angle_measured
    """

    def __init__(self):
        LeafSystem.__init__(self)
        self._status_port = self.DeclareAbstractInputPort(
            "vfm_status", AbstractValue.Make(lcmt_vfm_status()))
        self._angle_port = self.DeclareVectorOutputPort("steering_angle_measured", 1,
                                                        self._calc)

    def _calc(self, context, output):
        output.SetAtIndex(0, self._status_port.Eval(context).steering_angle_measured_rad)


def make_hardware_station(config: HardwareConfig, *, lcm: DrakeLcm | None = None) -> Diagram:
    """The hardware station for ``config``; ``lcm`` (optional) is used instead of a new
    DrakeLcm(config.lcm_url) (with the receive buffer the camera's frames need), e.g. a
    memq:// instance shared with a test."""
    lcm = lcm if lcm is not None else DrakeLcm(with_receive_buffer(config.lcm_url))
    builder = DiagramBuilder()
    builder.AddNamedSystem("lcm_interface", LcmInterfaceSystem(lcm))
    encoder = builder.AddNamedSystem("command_encoder", VfmCommandEncoder())
    publisher = builder.AddNamedSystem("command_publisher", LcmPublisherSystem.Make(
        channel=config.command_channel, lcm_type=lcmt_vfm_command, lcm=lcm,
        publish_period=config.command_period_s))
    builder.Connect(encoder.GetOutputPort("vfm_command"), publisher.get_input_port())
    subscriber = builder.AddNamedSystem("status_subscriber", LcmSubscriberSystem.Make(
        channel=config.status_channel, lcm_type=lcmt_vfm_status, lcm=lcm))
    decoder = builder.AddNamedSystem("status_decoder", VfmStatusDecoder())
    builder.Connect(subscriber.get_output_port(), decoder.GetInputPort("vfm_status"))
    images = builder.AddNamedSystem("camera_subscriber", LcmSubscriberSystem.Make(
        channel=config.camera_channel, lcm_type=lcmt_image_array, lcm=lcm,
        use_cpp_serializer=True))
    to_images = builder.AddNamedSystem("camera_decoder", LcmImageArrayToImages())
    builder.Connect(images.get_output_port(), to_images.image_array_t_input_port())
    builder.ExportInput(encoder.GetInputPort("steering_angle_command"),
                        "steering_angle_command")
    builder.ExportInput(encoder.GetInputPort("motor_command"), "motor_command")
    builder.ExportOutput(decoder.GetOutputPort("steering_angle_measured"),
                         "steering_angle_measured")
    builder.ExportOutput(subscriber.get_output_port(), "vfm_status")
    builder.ExportOutput(to_images.color_image_output_port(), "camera_image")
    diagram = builder.Build()
    diagram.set_name("vfm_hardware_station")
    return diagram
