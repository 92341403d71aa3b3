"""run_trial: one closed-loop trial of Algorithm 1 on the simulated or the hardware
station, the library function behind ``vfm-drake manipulate [--hardware]`` and the
experiments; and the pieces every run shares: the shaft-start policy, the monitor and the
advance loop.

The diagram (docs/design.md, "Station boundary"): make_station -> add_pose_estimator
(rendered ArUco camera, or the pose_noise model on the simulated station) ->
make_controller -> the station. The simulated station's true ``object_state`` is read only
to report the result and to detect a drop. The hardware station has none: there the
result's states are the estimates, a drop is never detected, and ``summary()`` says so
(``state_source``).
"""

from __future__ import annotations

import dataclasses as dc
import functools
import math
import time

import numpy as np
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus
from pydrake.systems.primitives import LogVectorOutput, Multiplexer

from vfm_drake.config import InitialState, Scenario
from vfm_drake.config.cyclic_radius import resolve_cyclic_radius, shaft_drift_speed
from vfm_drake.config.objects import thin_object_from_params
from vfm_drake.control.controller import make_controller
from vfm_drake.control.phases import Failure, Phase
from vfm_drake.errors import raise_if_signalled
from vfm_drake.estimation import add_pose_estimator
from vfm_drake.lcmtypes import lcmt_vfm_command
from vfm_drake.lcmtypes.channels import with_receive_buffer
from vfm_drake.physics.angles import wrap_to_pi
from vfm_drake.physics.workspace import check_pose, object_has_contact
from vfm_drake.station import HardwareConfig, make_station
from vfm_drake.systems.fused_dynamics import FusedVfmDynamics
from vfm_drake.visualization.outputs import publish_recording, start_recording

GROUND_TRUTH = "object_state (simulation: ground truth)"
ESTIMATE_ONLY = ("estimate (hardware: no ground truth; errors are estimated and a drop is "
                 "not detected)")
# How often a trial's loop returns to report progress [s of simulated time]; on hardware
# (paced to the wall clock) more often.
_CHUNK_S = 1.0
_HARDWARE_CHUNK_S = 0.5
_FAILURE_REASONS = {Failure.TIMEOUT: "timeout", Failure.ESTIMATE_LOST: "marker lost"}
# Phase.DONE as a float, for the monitor's test at every step (an enum's attribute lookup
# costs more than the port's Eval).
_DONE = float(Phase.DONE)


@dc.dataclass
class ManipulationResult:
    """One trial. Angles in radians, lengths in metres; ``times``/``states``/``estimates``/
    ``phases`` are the logs (object_state rows, estimated_state rows, Phase indices).
    Without ground truth (hardware) ``final_state`` and ``states`` are the estimates with
    zero velocities and ``dropped`` is False."""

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
    state_source: str  # GROUND_TRUTH or ESTIMATE_ONLY

    @property
    def position_error_m(self) -> float:
        r, phi = self.final_state[0], self.final_state[1]
        r_g, phi_g = self.goal[0], self.goal[1]
        return math.hypot(r * math.cos(phi) - r_g * math.cos(phi_g),
                          r * math.sin(phi) - r_g * math.sin(phi_g))

    @property
    def orientation_error_rad(self) -> float:
        return abs(wrap_to_pi(self.final_state[2] - self.goal[2]))

    @property
    def orientation_change_by_phase_rad(self) -> dict:
        """The signed change of psi [rad] in each phase (by lower-case Phase name), from the
        log: each log step's change counts to the phase logged at its start, a phase's
        pause included (so a rotation's coast, motor off, counts to RETURN_TO_COM)."""
        steps = np.diff(np.unwrap(self.states[:, 2]))
        return {p.name.lower(): float(steps[self.phases[:-1] == p].sum())
                for p in Phase if p < Phase.DONE}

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
            "state_source": self.state_source,
        }


def shaft_towards_contact(initial_state: InitialState) -> InitialState:
    """The shaft-start policy of a trial: ``initial_state`` with the shaft along -r-hat
    (phi + pi), the steering of Algorithm 1's first phase (MOVE_TO_COM, theta = pi)."""
    return dc.replace(initial_state, shaft_angle_rad=initial_state.phi_rad + math.pi)


class RunMonitor:
    """The end of every run: when the object has dropped (the contact has left its outline;
    only with ``thin_object``, which needs the station's ground-truth ``object_state``) or
    when ``supervisor`` (if given) is DONE or FAILED. ``dropped`` tells afterwards.

    A simulator monitor is called after every step, which costs as much as a fused block's
    physics. So without a supervisor, on a fused station (FusedVfmDynamics, the default)
    from a pose in contact, the dynamics' own block update tests the drop
    (``end_on_drop``: the run ends where and when the monitor would end it), and no
    monitor is installed. With a supervisor the monitor is installed by the update that
    makes the end: the supervisor's entering DONE or FAILED (``call_on_stop``), the fused
    dynamics' block that leaves the outline (``call_on_drop``); Drake calls a monitor at
    the end of every step, so it is first called at the end of that step, where one
    called after every step finds the end (not the dynamics' own end at its next block:
    the supervisor's decisions at that tick would be applied first). Else (a station of
    separate systems, a start out of contact) it tests the drop and the phase after
    every step.

    Why the supervisor's own update does not end the run at DONE or FAILED (returning
    EventStatus.ReachedTermination): Drake's simulator then stops at that update's time,
    with every update of that time applied, while the monitor stops at the end of the
    next step, before that step's updates: the same states, but an end time up to a block
    earlier, the final estimate predicted to that time and a log sample fewer. Ending
    where the monitor does needs a test at the end of every step, which is what a monitor
    is."""

    def __init__(self, simulator: Simulator, *, station, thin_object=None, supervisor=None):
        root = simulator.get_mutable_context()
        self._station = station
        self._supervisor = supervisor
        self._dropped, self._thin_object = False, thin_object
        state = station_context = phase = supervisor_context = dynamics = None
        every_step, arm = False, functools.partial(simulator.set_monitor, self)
        if thin_object is not None:
            station_context = station.GetMyContextFromRoot(root)
            self._final_state = station.GetOutputPort("object_state"), station_context
            dynamics = (station.GetSubsystemByName("vfm_dynamics")
                        if station.HasSubsystemNamed("vfm_dynamics") else None)
            if isinstance(dynamics, FusedVfmDynamics) and object_has_contact(
                    thin_object, self._final_state[0].Eval(station_context)):
                if supervisor is None:
                    dynamics.end_on_drop(dynamics.GetMyMutableContextFromRoot(root))
                else:
                    dynamics.call_on_drop(arm)
                    state = self._final_state[0]
            else:  # tested after every step, from the start
                state, every_step = self._final_state[0], True
        if supervisor is not None:
            supervisor.call_on_stop(arm)
            supervisor_context = supervisor.GetMyContextFromRoot(root)
            phase = supervisor.GetOutputPort("phase")
            self._failure_port = supervisor.GetOutputPort("failure")
        self._phase_port, self._supervisor_context = phase, supervisor_context
        # Called at every step: the readers and the status bound once here, into one tuple
        # (attribute lookups and a new EventStatus at every step cost as much as reading
        # the two values); the values read from the states behind the ports where the
        # systems give them (a port's evaluation from Python costs ten times more).
        self._bound = (thin_object, _reader(state, station_context, dynamics, root, "object_state"),
                       _reader(phase, supervisor_context, supervisor, root, "phase"),
                       EventStatus.Succeeded())
        if every_step:
            simulator.set_monitor(self)

    @property
    def dropped(self) -> bool:
        """Whether the run ended by a drop: the object's last state has no contact (a run
        ends at the first state without one)."""
        if self._dropped:
            return True
        return self._thin_object is not None and not object_has_contact(
            self._thin_object, self._final_state[0].Eval(self._final_state[1]))

    def phase(self) -> Phase:
        return Phase(int(self._phase_port.Eval(self._supervisor_context)[0]))

    def failure(self) -> Failure:
        return Failure(int(self._failure_port.Eval(self._supervisor_context)[0]))

    def __call__(self, root_context):
        thin_object, state, phase, succeeded = self._bound
        if state is not None and not object_has_contact(thin_object, state()):
            self._dropped = True
            return EventStatus.ReachedTermination(self._station, "object dropped")
        if phase is not None and phase()[0] >= _DONE:
            return EventStatus.ReachedTermination(self._supervisor, self.phase().name)
        return succeeded


def _reader(port, context, system, root, name: str):
    """None without ``port``; else a function of no arguments giving the value of ``port``
    (``system``'s output ``name``, or the station's exporting it) in ``context``: a view of
    the state behind it where ``system`` gives one (``<name>_view``: FusedVfmDynamics,
    Algorithm1Supervisor; ``root`` the root context), else the port's Eval."""
    if port is None:
        return None
    view = getattr(system, f"{name}_view", None)
    if view is None:
        return functools.partial(port.Eval, context)
    return view(system.GetMyContextFromRoot(root)).view  # a new view of the same memory


def advance(simulator: Simulator, end_s: float, *, chunk_s: float, progress=None,
            progress_span_s: float | None = None) -> float:
    """Initializes ``simulator`` and advances it to ``end_s`` [s] in chunks of ``chunk_s``,
    calling ``progress`` after each with the fraction done (time / ``progress_span_s``,
    default ``end_s``, at most 1); stops early at a termination (the monitor's), and with
    the signal's exception after a chunk in which a signal's was swallowed
    (errors.raise_if_signalled). Returns the wall seconds it took."""
    context = simulator.get_context()
    span = progress_span_s or end_s
    wall_start = time.perf_counter()
    simulator.Initialize()
    while context.get_time() < end_s:
        status = simulator.AdvanceTo(min(context.get_time() + chunk_s, end_s))
        raise_if_signalled()
        if progress:
            progress(min(1.0, context.get_time() / span))
        if status.reason() != status.ReturnReason.kReachedBoundaryTime:
            break
    return time.perf_counter() - wall_start


def trial_reason(*, dropped: bool, phase: Phase, failure: Failure) -> str:
    """The result's ``reason``: dropped, reached the goal, marker lost or timeout."""
    if dropped:
        return "dropped"
    if phase == Phase.DONE:
        return "reached the goal"
    return _FAILURE_REASONS.get(failure, "timeout")


def run_trial(*, scenario: Scenario, goal, hardware: bool = False,
              hardware_config: HardwareConfig | None = None, lcm: DrakeLcm | None = None,
              log_period_s: float = 0.02, progress=None, meshcat=None) -> ManipulationResult:
    """Runs Algorithm 1 to ``goal`` = (r_g [m], phi_g [rad], psi_g [rad]) until the
    supervisor is DONE or FAILED, the object drops, or ``scenario.controller.timeout_s``
    passes.

    Simulated (``hardware=False``): from ``scenario.initial_state`` with the shaft by
    shaft_towards_contact. Hardware: the station talks LCM by ``hardware_config`` (through
    ``lcm`` if given), the simulator is paced to the wall clock, and a motor-off command is
    published at the end whatever happens (an exception included); record the traffic
    with hardware.lcm_log around the call. ``progress`` gets the fraction of the timeout
    done; ``meshcat`` draws and records the run (on hardware, the estimate).
    """
    scenario = resolve_cyclic_radius(scenario)
    thin_object = thin_object_from_params(scenario.object)
    check_pose(tuple(goal), "--goal", scenario, thin_object)
    config = hardware_config or HardwareConfig()
    if hardware:
        lcm = lcm or DrakeLcm(with_receive_buffer(config.lcm_url))  # the camera's frames
    else:
        start = scenario.initial_state
        check_pose((start.r_m, start.phi_rad, start.psi_rad), "--start", scenario,
                   thin_object)
        scenario = dc.replace(scenario, initial_state=shaft_towards_contact(start))
    builder = DiagramBuilder()
    station = builder.AddNamedSystem("station", make_station(
        scenario, hardware=hardware, lcm=lcm, hardware_config=config))
    estimator = add_pose_estimator(builder, station, scenario)
    supervisor = make_controller(builder, station=station, estimator=estimator,
                                 params=scenario.controller, goal=goal,
                                 camera=scenario.camera, erm=scenario.erm,
                                 drift_speed=shaft_drift_speed(scenario),
                                 kernels=scenario.simulation.kernels).supervisor
    truth = station.HasOutputPort("object_state")
    pose_port = station.GetOutputPort("object_state") if truth else estimator.GetOutputPort(
        "estimated_state")
    log = _log_together(builder, log_period_s, pose_port,
                        estimator.GetOutputPort("estimated_state"),
                        supervisor.GetOutputPort("phase"))
    if meshcat is not None:
        start_recording(builder, meshcat, scenario=scenario, station=station,
                        pose_port=pose_port, goal=goal)
    simulator = Simulator(builder.Build())
    root = simulator.get_mutable_context()
    monitor = RunMonitor(simulator, station=station, supervisor=supervisor,
                         thin_object=thin_object if truth else None)
    timeout, period = scenario.controller.timeout_s, scenario.controller.period_s
    if hardware:
        simulator.set_target_realtime_rate(1.0)
    try:
        wall = advance(simulator, timeout + 2 * period,
                       chunk_s=_HARDWARE_CHUNK_S if hardware else _CHUNK_S,
                       progress=progress, progress_span_s=timeout)
    finally:
        if hardware:
            publish_motor_off(lcm, config, station, root, scenario)
    if meshcat is not None:
        publish_recording(meshcat)
    states, estimates, phases = _split_log(log.FindLog(root).data(), pose_port.size(), 3)
    phases = phases[0].copy()
    phase, failure = monitor.phase(), monitor.failure()
    final_estimate = estimator.GetOutputPort("estimated_state").Eval(
        estimator.GetMyContextFromRoot(root)).copy()
    final_state = pose_port.Eval(station.GetMyContextFromRoot(root)).copy() if truth else (
        np.concatenate([final_estimate, np.zeros(3)]))
    states = states.T.copy()
    return ManipulationResult(
        goal=tuple(float(g) for g in goal), final_state=final_state,
        final_estimate=final_estimate, success=phase == Phase.DONE and not monitor.dropped,
        dropped=monitor.dropped,
        reason=trial_reason(dropped=monitor.dropped, phase=phase, failure=failure),
        phase_durations_s={p.name.lower(): float(np.sum(phases[:-1] == p) * log_period_s)
                           for p in Phase if p < Phase.DONE},
        sim_seconds=root.get_time(), wall_seconds=wall,
        times=log.FindLog(root).sample_times().copy(),
        states=states if truth else np.hstack([states, np.zeros_like(states)]),
        estimates=estimates.T.copy(), phases=phases,
        state_source=GROUND_TRUTH if truth else ESTIMATE_ONLY)


def _log_together(builder: DiagramBuilder, period_s: float, *ports):
    """One logger of ``ports`` (vector output ports) side by side, every ``period_s`` [s]:
    the values and times separate loggers would record, for one publish each time instead
    of one per port (a logger's publish costs about a microsecond)."""
    mux = builder.AddSystem(Multiplexer([port.size() for port in ports]))
    for k, port in enumerate(ports):
        builder.Connect(port, mux.get_input_port(k))
    return LogVectorOutput(mux.get_output_port(), builder, period_s)


def _split_log(data: np.ndarray, *sizes: int) -> list:
    """The rows of ``data`` (a _log_together log's) of each port: the first ``sizes``, then
    the rest."""
    return np.split(data, np.cumsum(sizes))


def publish_motor_off(lcm: DrakeLcm, config: HardwareConfig, station, root, scenario):
    """The hardware fail-safe: the motor off, the shaft held where it was last measured."""
    off = lcmt_vfm_command()
    off.utime = int(1e6 * root.get_time()) + 1
    off.steering_angle_rad = float(station.GetOutputPort("steering_angle_measured").Eval(
        station.GetMyContextFromRoot(root))[0])
    off.pulse_period_s = scenario.controller.pulse_period_s
    lcm.Publish(config.command_channel, off.encode())
