"""run_hardware_manipulation: Algorithm 1 on the hardware station (``vfm-drake manipulate
--hardware``), the sibling of vfm_drake.trial.run_manipulation.

The same controller (make_controller) and the ArUco estimator on the station's
``camera_image``; the simulator is paced to the wall clock. There is no ground truth on
hardware: the result's ``final_state`` and ``states`` are the estimates (velocities 0), a
drop is not detected (``dropped`` is False), and the JSON says so (``state_source``).
At the end, whatever the reason, a motor-off command is published.
"""

from __future__ import annotations

import time

import numpy as np
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus
from pydrake.systems.primitives import LogVectorOutput

from vfm_drake.config import Scenario
from vfm_drake.config.objects import thin_object_from_params
from vfm_drake.control.controller import make_controller
from vfm_drake.control.phases import Failure, Phase
from vfm_drake.estimation.factory import make_aruco_pose_estimator
from vfm_drake.hardware.lcm_log import LcmLogRecorder
from vfm_drake.lcmtypes import lcmt_vfm_command
from vfm_drake.physics.workspace import check_pose
from vfm_drake.station.hardware import HardwareConfig, make_hardware_station
from vfm_drake.trial import ManipulationResult


def run_hardware_manipulation(*, scenario: Scenario, goal, config: HardwareConfig,
                              log_file: str = "", log_period_s: float = 0.02,
                              progress=None) -> ManipulationResult:
    """Runs Algorithm 1 against the hardware station until the supervisor is DONE or
    FAILED or ``scenario.controller.timeout_s`` passes (wall clock)."""
    check_pose(tuple(goal), "--goal", scenario, thin_object_from_params(scenario.object))
    lcm = DrakeLcm(config.lcm_url)
    recorder = LcmLogRecorder(config.lcm_url, log_file) if log_file else None
    builder = DiagramBuilder()
    station = builder.AddNamedSystem("station", make_hardware_station(config, lcm=lcm))
    estimator = builder.AddNamedSystem("aruco_pose_estimator",
                                       make_aruco_pose_estimator(scenario))
    builder.Connect(station.GetOutputPort("camera_image"),
                    estimator.GetInputPort("camera_image"))
    controller = make_controller(builder, station=station, estimator=estimator,
                                 params=scenario.controller, goal=goal)
    supervisor = controller.supervisor
    estimate_log = LogVectorOutput(estimator.GetOutputPort("estimated_state"), builder,
                                   log_period_s)
    phase_log = LogVectorOutput(supervisor.GetOutputPort("phase"), builder, log_period_s)
    simulator = Simulator(builder.Build())
    simulator.set_target_realtime_rate(1.0)
    root = simulator.get_mutable_context()
    supervisor_context = supervisor.GetMyContextFromRoot(root)

    def monitor(context):
        phase = supervisor.GetOutputPort("phase").Eval(supervisor_context)[0]
        if phase >= Phase.DONE:
            return EventStatus.ReachedTermination(supervisor, Phase(int(phase)).name)
        return EventStatus.Succeeded()

    simulator.set_monitor(monitor)
    timeout = scenario.controller.timeout_s
    wall_start = time.perf_counter()
    try:
        simulator.Initialize()
        while root.get_time() < timeout + scenario.controller.period_s:
            status = simulator.AdvanceTo(min(root.get_time() + 0.5,
                                             timeout + 2 * scenario.controller.period_s))
            if progress:
                progress(min(1.0, root.get_time() / timeout))
            if status.reason() != status.ReturnReason.kReachedBoundaryTime:
                break
    finally:
        off = lcmt_vfm_command()
        off.utime = int(1e6 * root.get_time()) + 1
        off.steering_angle_rad = float(station.GetOutputPort(
            "steering_angle_measured").Eval(station.GetMyContextFromRoot(root))[0])
        off.pulse_period_s = scenario.controller.pulse_period_s
        lcm.Publish(config.command_channel, off.encode())
        if recorder is not None:
            recorder.close()
    wall = time.perf_counter() - wall_start
    phase = Phase(int(supervisor.GetOutputPort("phase").Eval(supervisor_context)[0]))
    failure = Failure(int(supervisor.GetOutputPort("failure").Eval(supervisor_context)[0]))
    if phase == Phase.DONE:
        reason = "reached the goal"
    elif failure == Failure.ESTIMATE_LOST:
        reason = "marker lost"
    else:
        reason = "timeout"
    estimates = estimate_log.FindLog(root).data().T.copy()
    phases = phase_log.FindLog(root).data()[0].copy()
    times = estimate_log.FindLog(root).sample_times().copy()
    durations = {p.name.lower(): float(np.sum(phases[:-1] == p) * log_period_s)
                 for p in Phase if p < Phase.DONE}
    final = estimator.GetOutputPort("estimated_state").Eval(
        estimator.GetMyContextFromRoot(root)).copy()
    return ManipulationResult(
        goal=tuple(float(g) for g in goal), final_state=final, final_estimate=final,
        success=phase == Phase.DONE, dropped=False, reason=reason,
        phase_durations_s=durations, sim_seconds=root.get_time(), wall_seconds=wall,
        times=times, states=np.hstack([estimates, np.zeros_like(estimates)]),
        estimates=estimates, phases=phases)
