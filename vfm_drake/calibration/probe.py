"""run_probe: the probe protocol on the simulated or the hardware station, recorded as
an LCM log (``vfm-drake probe``).

The diagram: ProbeScript -> the station's inputs; the pose estimates -> the script's
recentring and VFM_POSE: in simulation add_pose_estimator on the station (the pose_noise
model or the rendered camera) and PoseMessageEncoder, on hardware FramePoseEstimator
(every frame on the camera channel, ArUco). The log holds the same channels whatever the
station:

- VFM_COMMAND (lcmt_vfm_command, every 10 ms) and VFM_STATUS (lcmt_vfm_status): on
  hardware the station's and the driver's (or the SIL's) own traffic, in simulation the
  same messages made in the diagram (VfmCommandEncoder, StatusMessageEncoder);
- VFM_POSE (lcmt_vfm_pose), one per camera frame, and VFM_PROBE_SEGMENT
  (lcmt_vfm_probe_segment) at 10 Hz, published by the probe itself.

On hardware the simulator is paced to the wall clock, LcmLogRecorder records the udpm
URL's traffic on those channels (not the camera's images, megabytes a second) stamped
with the wall clock, and a motor-off command is published when the run ends, however it
ends (trial's fail-safe). In simulation the messages go through a private memq:// LCM
into DrakeLcmLogRecorder, stamped with the simulated time.

The protocol runs on the station's own clock (StationClock: the simulated time, or the
driver's or the SIL's status utime), so each rest and action lasts its scheduled time
where the object is, whatever the station's pace against the probe's wall clock; the
segment markers carry those times, and each pose its frame's own timestamp (on hardware
the camera message's header utime: the exposure on the SIL's clock). The other times
inside the messages are the probe's (its context time); identification takes the
commands as applied on the station's clock from the statuses' last_command_utime. On a
rig the driver's statuses and the camera's frames must be stamped on one clock (the
SIL's are).
"""

from __future__ import annotations

import dataclasses as dc
import os
import tempfile
import time

from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.lcm import LcmInterfaceSystem, LcmPublisherSystem

from vfm_drake.calibration.frame_poses import FramePoseEstimator
from vfm_drake.calibration.messages import (
    PoseMessageEncoder,
    SegmentMarkerEncoder,
    StationClock,
    StatusMessageEncoder,
)
from vfm_drake.calibration.protocol import MAX_PROTOCOL_S, probe_protocol
from vfm_drake.calibration.script import TICK_S, ProbeScript
from vfm_drake.config import Scenario
from vfm_drake.config.objects import thin_object_from_params
from vfm_drake.errors import InputError, raise_if_signalled
from vfm_drake.estimation import add_pose_estimator
from vfm_drake.estimation.factory import make_marker_solver
from vfm_drake.hardware.lcm_log import DrakeLcmLogRecorder, LcmLogRecorder
from vfm_drake.io import write_bytes
from vfm_drake.lcmtypes import (
    lcmt_vfm_command,
    lcmt_vfm_pose,
    lcmt_vfm_probe_segment,
    lcmt_vfm_status,
)
from vfm_drake.lcmtypes.channels import POSE_CHANNEL, SEGMENT_CHANNEL, with_receive_buffer
from vfm_drake.station import HardwareConfig, make_station
from vfm_drake.station.hardware import VfmCommandEncoder
from vfm_drake.trial import RunMonitor, publish_motor_off

MARKER_PERIOD_S = 0.1
# Simulated status rate [s]: the SIL's.
_STATUS_PERIOD_S = 0.01
# How often the run returns to report progress and check the station's clock [s of the
# probe's clock].
_CHUNK_S = 0.5
# The longest the station's clock may stand still before the probe gives up [s of the
# probe's clock] (a driver's or the SIL's status comes every 10 ms).
STALL_S = 2.0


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
    url = with_receive_buffer(config.lcm_url)  # the camera's frames reach every socket
    lcm = DrakeLcm(url if hardware else "memq://")
    builder = DiagramBuilder()
    station = builder.AddNamedSystem("station", make_station(
        scenario, hardware=hardware, lcm=lcm, hardware_config=config))
    script = builder.AddNamedSystem("probe_script", ProbeScript(segments))
    if script.duration_s > MAX_PROTOCOL_S:
        raise ValueError(f"protocol {protocol} lasts {script.duration_s} s, more than "
                         f"{MAX_PROTOCOL_S} s")
    clock = builder.AddNamedSystem("station_clock", StationClock(from_status=hardware))
    if hardware:
        builder.Connect(station.GetOutputPort("vfm_status"), clock.GetInputPort("vfm_status"))
    builder.Connect(clock.get_output_port(), script.GetInputPort("station_time"))
    for name in ("steering_angle_command", "motor_command"):
        builder.Connect(script.GetOutputPort(name), station.GetInputPort(name))
    _add_probe_publishers(builder, lcm, script, station, scenario, protocol, config)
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
    try:
        if hardware:
            recorder = LcmLogRecorder(url, temporary, channels="|".join((
                config.command_channel, config.status_channel, POSE_CHANNEL,
                SEGMENT_CHANNEL)))
            simulator.set_target_realtime_rate(1.0)
        else:
            recorder = DrakeLcmLogRecorder(lcm, temporary, clock=root.get_time)
        try:
            wall = _advance_on_the_stations_clock(simulator, script, progress)
        finally:
            if hardware:
                publish_motor_off(lcm, config, station, root, scenario)
            recorder.close()
        with open(temporary, "rb") as f:
            write_bytes(log_path, f.read())
    finally:
        os.remove(temporary)
    elapsed = _elapsed(simulator, script)
    return ProbeResult(protocol=protocol, segments=len(segments), seconds=elapsed,
                       messages=recorder.count, wall_seconds=wall, dropped=monitor.dropped,
                       completed=elapsed >= script.duration_s - 1e-9)


def _elapsed(simulator, script) -> float:
    """The station's time since the script's start [s]."""
    root = simulator.get_context()
    return float(script.GetOutputPort("clock").Eval(script.GetMyContextFromRoot(root))[0])


def _advance_on_the_stations_clock(simulator, script, progress) -> float:
    """Initializes ``simulator`` and advances it in chunks of _CHUNK_S until the station's
    clock is the protocol's duration past the script's start, then two marker periods more
    (the "end" marker published twice), calling ``progress`` with the fraction done;
    stops early at a termination (the monitor's: a drop). Raises RuntimeError when the
    station's clock stands still for STALL_S (the driver or the SIL gone). Returns the
    wall seconds it took."""
    root = simulator.get_context()
    wall_start = time.perf_counter()
    simulator.Initialize()
    end_s = script.duration_s
    last, since = _elapsed(simulator, script), root.get_time()
    while last < end_s:
        status = simulator.AdvanceTo(root.get_time() + _CHUNK_S)
        raise_if_signalled()
        elapsed = _elapsed(simulator, script)
        if progress:
            progress(min(1.0, elapsed / end_s))
        if status.reason() != status.ReturnReason.kReachedBoundaryTime:
            return time.perf_counter() - wall_start
        if elapsed > last:
            last, since = elapsed, root.get_time()
        elif root.get_time() - since >= STALL_S:
            raise RuntimeError(f"the station's clock (its status utime) has not advanced "
                               f"for {STALL_S:g} s: the probe stops, the motor off")
    # The end marker twice, after the markers of any segment the clock jumped over.
    markers = simulator.get_system().GetSubsystemByName("segment_markers")
    context = markers.GetMyContextFromRoot(root)
    for _ in range(len(script.segments) + 1):
        if markers.shown(context) >= len(script.segments):
            break
        simulator.AdvanceTo(root.get_time() + MARKER_PERIOD_S)
    simulator.AdvanceTo(root.get_time() + 2 * MARKER_PERIOD_S + 1e-3)
    return time.perf_counter() - wall_start


def _publisher(builder, name, port, lcm_type, channel, lcm, period_s):
    publisher = builder.AddNamedSystem(name, LcmPublisherSystem.Make(
        channel=channel, lcm_type=lcm_type, lcm=lcm, publish_period=period_s))
    builder.Connect(port, publisher.get_input_port())


def _add_probe_publishers(builder, lcm, script, station, scenario, protocol, config):
    """The probe's own channels: the segment markers, and the pose estimates, which the
    script's recentring reads too. In simulation the station's pose estimator at the
    camera's frame rate, each estimate stamped with the time of the state its frame
    shows; on hardware FramePoseEstimator, every frame received on the camera channel
    stamped with its own header utime (the time the camera or the SIL gave it)."""
    markers = builder.AddNamedSystem("segment_markers",
                                     SegmentMarkerEncoder(script, protocol, MARKER_PERIOD_S))
    builder.Connect(script.GetOutputPort("clock"), markers.GetInputPort("clock"))
    _publisher(builder, "segment_publisher", markers.GetOutputPort("segment_marker"),
               lcmt_vfm_probe_segment, SEGMENT_CHANNEL, lcm, MARKER_PERIOD_S)
    if not station.HasOutputPort("object_state"):
        estimator = builder.AddNamedSystem("frame_pose_estimator", FramePoseEstimator(
            lcm=lcm, channel=config.camera_channel, pose_channel=POSE_CHANNEL,
            solver=make_marker_solver(scenario), period_s=TICK_S))
        builder.Connect(station.GetOutputPort("steering_angle_measured"),
                        estimator.GetInputPort("steering_angle_measured"))
        builder.Connect(estimator.GetOutputPort("estimated_state"),
                        script.GetInputPort("estimated_state"))
        return
    estimator = add_pose_estimator(builder, station, scenario)
    builder.Connect(estimator.GetOutputPort("estimated_state"),
                    script.GetInputPort("estimated_state"))
    poses = builder.AddNamedSystem("pose_messages", PoseMessageEncoder(
        scenario.simulation.fused_block_period_s))
    for name in ("estimated_state", "measurement_valid"):
        builder.Connect(estimator.GetOutputPort(name), poses.GetInputPort(name))
    builder.Connect(estimator.GetOutputPort("measurement_time"),
                    poses.GetInputPort("capture_time"))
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
