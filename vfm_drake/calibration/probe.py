"""run_probe: the probe protocol on the simulated or the hardware station, recorded as
an LCM log (``vfm-drake probe``).

The diagram: ProbeScript -> the station's inputs; add_pose_estimator on the station (the
pose_noise model or the rendered camera in simulation, the ArUco estimator on the camera
channel on hardware) -> the script's recentring and PoseMessageEncoder. The log holds the
same channels whatever the station:

- VFM_COMMAND (lcmt_vfm_command, every 10 ms) and VFM_STATUS (lcmt_vfm_status): on
  hardware the station's and the driver's (or the SIL's) own traffic, in simulation the
  same messages made in the diagram (VfmCommandEncoder, StatusMessageEncoder);
- VFM_POSE (lcmt_vfm_pose) at the camera's frame rate and VFM_PROBE_SEGMENT
  (lcmt_vfm_probe_segment) at 10 Hz, published by the probe itself.

On hardware the simulator is paced to the wall clock, LcmLogRecorder records the udpm
URL's traffic on those channels (not the camera's images, megabytes a second) stamped
with the wall clock, and a motor-off command is published when the run ends, however it
ends (trial's fail-safe). In simulation the messages go through a private memq:// LCM
into DrakeLcmLogRecorder, stamped with the simulated time. Every time inside the messages
is the probe's clock (its context time); identification maps it to the station's
(through the statuses' last_command_utime on hardware).
"""

from __future__ import annotations

import dataclasses as dc
import os
import tempfile

from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.lcm import LcmInterfaceSystem, LcmPublisherSystem

from vfm_drake.calibration.messages import (
    PoseMessageEncoder,
    SegmentMarkerEncoder,
    StatusMessageEncoder,
)
from vfm_drake.calibration.protocol import MAX_PROTOCOL_S, probe_protocol
from vfm_drake.calibration.script import TICK_S, ProbeScript
from vfm_drake.config import Scenario
from vfm_drake.config.objects import thin_object_from_params
from vfm_drake.errors import InputError
from vfm_drake.estimation import add_pose_estimator
from vfm_drake.hardware.lcm_log import DrakeLcmLogRecorder, LcmLogRecorder
from vfm_drake.io import write_bytes
from vfm_drake.lcmtypes import (
    lcmt_vfm_command,
    lcmt_vfm_pose,
    lcmt_vfm_probe_segment,
    lcmt_vfm_status,
)
from vfm_drake.lcmtypes.channels import POSE_CHANNEL, SEGMENT_CHANNEL
from vfm_drake.station import HardwareConfig, make_station
from vfm_drake.station.hardware import VfmCommandEncoder
from vfm_drake.trial import RunMonitor, _publish_motor_off, advance

MARKER_PERIOD_S = 0.1
# Simulated status rate [s]: the SIL's.
_STATUS_PERIOD_S = 0.01
# How often the run returns to report progress [s of the probe's clock].
_CHUNK_S = 0.5


@dc.dataclass
class ProbeResult:
    """What a probe run did: the protocol, its duration [s], the messages logged, the wall
    time [s] and whether the object dropped (simulation only) or the run stopped early."""

    protocol: str
    segments: int
    seconds: float
    messages: int
    wall_seconds: float
    dropped: bool
    completed: bool


def run_probe(*, scenario: Scenario, log_path: str, protocol: str = "full",
              hardware: bool = False, hardware_config: HardwareConfig | None = None,
              progress=None) -> ProbeResult:
    """Runs the probe protocol ``protocol`` on the station and records it to
    ``log_path``, written atomically when the run ends by itself (whole, or cut short by
    a drop: identify then calls it truncated); an exception (Ctrl+C) leaves no log.
    Simulated: from
    ``scenario.initial_state``. Hardware: LCM on ``hardware_config.lcm_url`` (a udpm://
    URL, so that it can be recorded), paced to the wall clock, the motor off at the end
    whatever happens. ``progress`` gets the fraction done."""
    segments = probe_protocol(protocol)
    config = hardware_config or HardwareConfig()
    if hardware and not config.lcm_url.startswith("udpm://"):
        raise InputError(f"--lcm-url {config.lcm_url} is not allowed with probe "
                         "--hardware: recording needs a udpm:// URL")
    lcm = DrakeLcm(config.lcm_url if hardware else "memq://")
    builder = DiagramBuilder()
    station = builder.AddNamedSystem("station", make_station(
        scenario, hardware=hardware, lcm=lcm, hardware_config=config))
    estimator = add_pose_estimator(builder, station, scenario)
    script = builder.AddNamedSystem("probe_script", ProbeScript(segments))
    if script.duration_s > MAX_PROTOCOL_S:
        raise ValueError(f"protocol {protocol} lasts {script.duration_s} s, more than "
                         f"{MAX_PROTOCOL_S} s")
    builder.Connect(estimator.GetOutputPort("estimated_state"),
                    script.GetInputPort("estimated_state"))
    for name in ("steering_angle_command", "motor_command"):
        builder.Connect(script.GetOutputPort(name), station.GetInputPort(name))
    _add_probe_publishers(builder, lcm, script, station, estimator, scenario, protocol)
    if not hardware:
        builder.AddNamedSystem("lcm_interface", LcmInterfaceSystem(lcm))
        _add_simulated_driver_messages(builder, lcm, script, station, config)
    simulator = Simulator(builder.Build())
    root = simulator.get_mutable_context()
    monitor = RunMonitor(simulator, station=station, thin_object=None if hardware else
                         thin_object_from_params(scenario.object))
    directory = os.path.dirname(os.path.abspath(log_path))
    handle, temporary = tempfile.mkstemp(prefix=".probe-", suffix=".lcmlog", dir=directory)
    os.close(handle)
    end = script.duration_s + 2 * MARKER_PERIOD_S  # the "end" marker published twice
    try:
        if hardware:
            recorder = LcmLogRecorder(config.lcm_url, temporary, channels="|".join((
                config.command_channel, config.status_channel, POSE_CHANNEL,
                SEGMENT_CHANNEL)))
            simulator.set_target_realtime_rate(1.0)
        else:
            recorder = DrakeLcmLogRecorder(lcm, temporary, clock=root.get_time)
        try:
            wall = advance(simulator, end, chunk_s=_CHUNK_S, progress=progress)
        finally:
            if hardware:
                _publish_motor_off(lcm, config, station, root, scenario)
            recorder.close()
        with open(temporary, "rb") as f:
            write_bytes(log_path, f.read())
    finally:
        os.remove(temporary)
    return ProbeResult(protocol=protocol, segments=len(segments), seconds=root.get_time(),
                       messages=recorder.count, wall_seconds=wall, dropped=monitor.dropped,
                       completed=root.get_time() >= end - 1e-9)


def _publisher(builder, name, port, lcm_type, channel, lcm, period_s):
    publisher = builder.AddNamedSystem(name, LcmPublisherSystem.Make(
        channel=channel, lcm_type=lcm_type, lcm=lcm, publish_period=period_s))
    builder.Connect(port, publisher.get_input_port())


def _add_probe_publishers(builder, lcm, script, station, estimator, scenario, protocol):
    """The probe's own channels: the segment markers and the pose estimates."""
    markers = builder.AddNamedSystem("segment_markers",
                                     SegmentMarkerEncoder(script, protocol))
    _publisher(builder, "segment_publisher", markers.GetOutputPort("segment_marker"),
               lcmt_vfm_probe_segment, SEGMENT_CHANNEL, lcm, MARKER_PERIOD_S)
    simulated = station.HasOutputPort("object_state")
    poses = builder.AddNamedSystem("pose_messages", PoseMessageEncoder(
        scenario.simulation.fused_block_period_s if simulated else None))
    for name in ("estimated_state", "measurement_valid", "measurement_time"):
        builder.Connect(estimator.GetOutputPort(name), poses.GetInputPort(name))
    builder.Connect(station.GetOutputPort("steering_angle_measured"),
                    poses.GetInputPort("steering_angle_measured"))
    _publisher(builder, "pose_publisher", poses.GetOutputPort("pose"), lcmt_vfm_pose,
               POSE_CHANNEL, lcm, 1.0 / scenario.camera.frame_rate_hz)


def _add_simulated_driver_messages(builder, lcm, script, station, config):
    """What the hardware station and its driver would put on LCM: the commands every
    10 ms and the status."""
    commands = builder.AddNamedSystem("command_encoder", VfmCommandEncoder())
    for name in ("steering_angle_command", "motor_command"):
        builder.Connect(script.GetOutputPort(name), commands.GetInputPort(name))
    _publisher(builder, "command_publisher", commands.GetOutputPort("vfm_command"),
               lcmt_vfm_command, config.command_channel, lcm, TICK_S)
    status = builder.AddNamedSystem("status_encoder", StatusMessageEncoder())
    builder.Connect(station.GetOutputPort("steering_angle_measured"),
                    status.GetInputPort("steering_angle_measured"))
    builder.Connect(script.GetOutputPort("motor_command"),
                    status.GetInputPort("motor_command"))
    _publisher(builder, "status_publisher", status.GetOutputPort("vfm_status"),
               lcmt_vfm_status, config.status_channel, lcm, _STATUS_PERIOD_S)
