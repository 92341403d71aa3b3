"""Open-loop runs of the station (``vfm-drake drift`` and ``simulate``, the sweep, the
benchmark): the motor at a constant command, the shaft at a fixed angle or at a constant
angle to the true r-hat, logged, ending early if the object drops."""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Adder, ConstantVectorSource, Demultiplexer, LogVectorOutput

from vfm_drake.config import Scenario
from vfm_drake.config.objects import thin_object_from_params
from vfm_drake.control.steering_frame import SteeringFrame
from vfm_drake.physics.planar_body import cartesian_state
from vfm_drake.station import make_simulation_station
from vfm_drake.trial import RunMonitor, advance
from vfm_drake.visualization.outputs import publish_recording, start_recording

_PROGRESS_CHUNKS = 50  # progress reports per run


@dc.dataclass
class RunResult:
    """A logged run. ``states`` rows are object_state (r, phi, psi, rdot, phidot, psidot)."""

    times: np.ndarray
    states: np.ndarray
    dropped: bool
    sim_seconds: float
    wall_seconds: float

    def cartesian(self) -> np.ndarray:
        """(x, y, psi, vx, vy, psidot) rows."""
        return np.array([cartesian_state(*s) for s in self.states])


def simulate_open_loop(*, scenario: Scenario, frequency_hz: float, duty_cycle: float = 1.0,
                       pulse_period_s: float = 0.1, seconds: float,
                       theta_rad: float | None = None, alpha_rad: float | None = None,
                       log_period_s: float = 0.01, progress=None,
                       meshcat=None) -> RunResult:
    """Runs the station open loop: the motor at a constant command, and the shaft either at
    a fixed absolute angle ``alpha_rad`` or at a constant angle ``theta_rad`` relative to
    the true r-hat (through SteeringFrame, sampled once per fused block: 10 ms by default).

    Stops early when the object drops (the contact leaves its outline). ``progress``, if
    given, is called with the fraction done. ``meshcat`` (a pydrake Meshcat), if given,
    draws the run live and records it: the recording is published to it at the end,
    ready for Meshcat.StaticHtml.
    """
    if (theta_rad is None) == (alpha_rad is None):
        raise ValueError("give exactly one of theta_rad and alpha_rad")
    builder = DiagramBuilder()
    station = builder.AddNamedSystem("station", make_simulation_station(scenario))
    motor = builder.AddNamedSystem("motor_command", ConstantVectorSource(
        [frequency_hz, duty_cycle, pulse_period_s]))
    builder.Connect(motor.get_output_port(), station.GetInputPort("motor_command"))
    if alpha_rad is not None:
        steering = builder.AddNamedSystem("steering", ConstantVectorSource([alpha_rad]))
        builder.Connect(steering.get_output_port(),
                        station.GetInputPort("steering_angle_command"))
    else:
        theta = builder.AddNamedSystem("theta", ConstantVectorSource([theta_rad]))
        connect_true_relative_steering(builder, station, theta.get_output_port(),
                                       scenario.simulation.fused_block_period_s)
    logger = LogVectorOutput(station.GetOutputPort("object_state"), builder, log_period_s)
    if meshcat is not None:
        start_recording(builder, meshcat, scenario=scenario, station=station)
    simulator = Simulator(builder.Build())
    monitor = RunMonitor(simulator, station=station,
                         thin_object=thin_object_from_params(scenario.object))
    wall = advance(simulator, seconds, chunk_s=seconds / _PROGRESS_CHUNKS, progress=progress)
    if meshcat is not None:
        publish_recording(meshcat)
    log = logger.FindLog(simulator.get_context())
    return RunResult(times=log.sample_times().copy(), states=log.data().T.copy(),
                     dropped=monitor.dropped, sim_seconds=simulator.get_context().get_time(),
                     wall_seconds=wall)


def connect_true_relative_steering(builder, station, theta_port, period_s: float,
                                   max_lead_rad: float = math.inf):
    """Steers ``station`` at the angle ``theta_port`` gives [rad] relative to the TRUE
    r-hat (open-loop experiments; a controller uses an estimate): a SteeringFrame sampled
    every ``period_s`` aimed at alpha = phi + theta, phi from object_state, its command
    at most ``max_lead_rad`` ahead of the measured shaft (the controller's lead limit)."""
    frame = builder.AddNamedSystem("steering_frame", SteeringFrame(period_s, max_lead_rad))
    connect_relative_steering(builder, station, frame, theta_port=theta_port,
                              pose_port=station.GetOutputPort("object_state"))


def connect_relative_steering(builder, station, frame, *, theta_port, pose_port):
    """Aims ``frame`` (a SteeringFrame in ``builder``) at alpha = phi + theta [rad], phi
    the second element of ``pose_port`` (object_state or an estimated_state, r first),
    theta from ``theta_port``; and connects it to ``station``'s shaft."""
    size = pose_port.size()
    pose = builder.AddNamedSystem("pose", Demultiplexer([1, 1, size - 2]))  # r, phi, rest
    aim = builder.AddNamedSystem("aim", Adder(2, 1))
    builder.Connect(pose_port, pose.get_input_port())
    builder.Connect(pose.get_output_port(1), aim.get_input_port(0))
    builder.Connect(theta_port, aim.get_input_port(1))
    builder.Connect(aim.get_output_port(), frame.GetInputPort("steering_aim"))
    builder.Connect(station.GetOutputPort("steering_angle_measured"),
                    frame.GetInputPort("steering_angle_measured"))
    builder.Connect(frame.GetOutputPort("steering_angle_command"),
                    station.GetInputPort("steering_angle_command"))


def drift_velocity_m_s(result: RunResult) -> float:
    """Mean velocity along +x [m/s] over the second half of a run."""
    x = result.cartesian()[:, 0]
    t = result.times
    half = np.searchsorted(t, t[-1] / 2.0)
    return float((x[-1] - x[half]) / (t[-1] - t[half]))
