"""run_manipulation: one closed-loop trial of Algorithm 1 on the simulation station, the
library function behind ``vfm-drake manipulate`` and the experiments.

The diagram is the one of DESIGN.md section 2: station -> pose estimator (rendered ArUco
camera or the pose_noise model) -> make_controller -> station. The true object_state is
read only to report the result and to detect a drop.
"""

from __future__ import annotations

import dataclasses as dc
import math
import time

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus
from pydrake.systems.primitives import LogVectorOutput

from vfm_drake.config import Scenario
from vfm_drake.config.objects import thin_object_from_params
from vfm_drake.control.controller import make_controller
from vfm_drake.control.phases import Failure, Phase
from vfm_drake.estimation.factory import add_pose_estimator
from vfm_drake.physics.angles import wrap_to_pi
from vfm_drake.physics.workspace import check_pose, object_has_contact
from vfm_drake.station import make_simulation_station


@dc.dataclass
class ManipulationResult:
    """One trial. Angles in radians, lengths in metres; ``times``/``states``/``estimates``/
    ``phases`` are the logs (object_state rows, estimated_state rows, Phase indices)."""

    goal: tuple
    final_state: np.ndarray
    final_estimate: np.ndarray
    success: bool
    dropped: bool
    reason: str
    phase_durations_s: dict
    sim_seconds: float
    wall_seconds: float
    times: np.ndarray
    states: np.ndarray
    estimates: np.ndarray
    phases: np.ndarray

    @property
    def position_error_m(self) -> float:
        r, phi = self.final_state[0], self.final_state[1]
        r_g, phi_g = self.goal[0], self.goal[1]
        return math.hypot(r * math.cos(phi) - r_g * math.cos(phi_g),
                          r * math.sin(phi) - r_g * math.sin(phi_g))

    @property
    def orientation_error_rad(self) -> float:
        return abs(wrap_to_pi(self.final_state[2] - self.goal[2]))

    def summary(self) -> dict:
        """The JSON fields of ``vfm-drake manipulate`` (lengths in mm, angles in degrees)."""
        def pose(s):
            return {"r_mm": 1e3 * float(s[0]), "phi_deg": math.degrees(wrap_to_pi(s[1])),
                    "psi_deg": math.degrees(wrap_to_pi(s[2]))}
        return {
            "goal": pose(self.goal),
            "final_state": pose(self.final_state),
            "final_estimate": pose(self.final_estimate),
            "position_error_mm": 1e3 * self.position_error_m,
            "orientation_error_deg": math.degrees(self.orientation_error_rad),
            "success": self.success,
            "dropped": self.dropped,
            "reason": self.reason,
            "phase_durations_s": self.phase_durations_s,
            "sim_seconds": self.sim_seconds,
            "wall_seconds": self.wall_seconds,
        }


def run_manipulation(*, scenario: Scenario, goal, log_period_s: float = 0.02,
                     progress=None, meshcat=None) -> ManipulationResult:
    """Runs Algorithm 1 from ``scenario.initial_state`` to ``goal`` = (r_g [m], phi_g [rad],
    psi_g [rad]) until the supervisor is DONE or FAILED, the object drops, or
    ``scenario.controller.timeout_s`` passes; the motor is off at the end in every case.

    The shaft starts aligned with the first phase's steering (towards O). ``progress``, if
    given, gets the fraction of the timeout done; ``meshcat`` draws and records the run.
    """
    thin_object = thin_object_from_params(scenario.object)
    start = scenario.initial_state
    check_pose((start.r_m, start.phi_rad, start.psi_rad), "--start", scenario, thin_object)
    check_pose(tuple(goal), "--goal", scenario, thin_object)
    scenario = dc.replace(scenario, initial_state=dc.replace(
        start, shaft_angle_rad=start.phi_rad + math.pi))
    builder = DiagramBuilder()
    station = builder.AddNamedSystem("station", make_simulation_station(scenario))
    estimator = add_pose_estimator(builder, station, scenario)
    controller = make_controller(builder, station=station, estimator=estimator,
                                 params=scenario.controller, goal=goal)
    supervisor = controller.supervisor
    state_log = LogVectorOutput(station.GetOutputPort("object_state"), builder, log_period_s)
    estimate_log = LogVectorOutput(estimator.GetOutputPort("estimated_state"), builder,
                                   log_period_s)
    phase_log = LogVectorOutput(supervisor.GetOutputPort("phase"), builder, log_period_s)
    if meshcat is not None:
        from vfm_drake.visualization.meshcat_visualizer import add_vfm_visualizer

        add_vfm_visualizer(builder, meshcat, thin_object,
                           pose_output_port=station.GetOutputPort("object_state"),
                           steering_output_port=station.GetOutputPort(
                               "steering_angle_measured"),
                           contact=scenario.contact, marker=scenario.camera.marker, goal=goal)
        meshcat.StartRecording(frames_per_second=30.0)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    root = simulator.get_mutable_context()
    station_context = station.GetMyContextFromRoot(root)
    supervisor_context = supervisor.GetMyContextFromRoot(root)
    dropped = [False]

    def monitor(context):
        if not object_has_contact(thin_object,
                                  station.GetOutputPort("object_state").Eval(station_context)):
            dropped[0] = True
            return EventStatus.ReachedTermination(station, "object dropped")
        phase = supervisor.GetOutputPort("phase").Eval(supervisor_context)[0]
        if phase >= Phase.DONE:
            return EventStatus.ReachedTermination(supervisor, Phase(int(phase)).name)
        return EventStatus.Succeeded()

    simulator.set_monitor(monitor)
    timeout = scenario.controller.timeout_s
    wall_start = time.perf_counter()
    simulator.Initialize()
    chunk = 1.0
    while root.get_time() < timeout + scenario.controller.period_s:
        status = simulator.AdvanceTo(min(root.get_time() + chunk,
                                         timeout + 2 * scenario.controller.period_s))
        if progress:
            progress(min(1.0, root.get_time() / timeout))
        if status.reason() != status.ReturnReason.kReachedBoundaryTime:
            break
    wall = time.perf_counter() - wall_start
    if meshcat is not None:
        meshcat.StopRecording()
        meshcat.PublishRecording()
    phase = Phase(int(supervisor.GetOutputPort("phase").Eval(supervisor_context)[0]))
    failure = Failure(int(supervisor.GetOutputPort("failure").Eval(supervisor_context)[0]))
    if dropped[0]:
        reason = "dropped"
    elif phase == Phase.DONE:
        reason = "reached the goal"
    elif failure != Failure.NONE:
        reason = {Failure.TIMEOUT: "timeout", Failure.ESTIMATE_LOST: "marker lost"}[failure]
    else:
        reason = "timeout"
    states = state_log.FindLog(root).data().T.copy()
    estimates = estimate_log.FindLog(root).data().T.copy()
    phases = phase_log.FindLog(root).data()[0].copy()
    times = state_log.FindLog(root).sample_times().copy()
    durations = {p.name.lower(): float(np.sum(phases[:-1] == p) * log_period_s)
                 for p in Phase if p < Phase.DONE}
    return ManipulationResult(
        goal=tuple(float(g) for g in goal),
        final_state=station.GetOutputPort("object_state").Eval(station_context).copy(),
        final_estimate=estimator.GetOutputPort("estimated_state").Eval(
            estimator.GetMyContextFromRoot(root)).copy(),
        success=(phase == Phase.DONE and not dropped[0]), dropped=dropped[0], reason=reason,
        phase_durations_s=durations, sim_seconds=root.get_time(), wall_seconds=wall,
        times=times, states=states, estimates=estimates, phases=phases)
