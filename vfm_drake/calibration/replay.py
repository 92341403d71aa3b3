"""replay_log: a probe log re-simulated on the simulation station with its recorded
commands, each fitted segment from its recorded start pose; and the scenario with named
fields replaced (the parameters being identified)."""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from vfm_drake.calibration.probe_log import ProbeLog
from vfm_drake.calibration.script import TICK_S
from vfm_drake.config import InitialState, Scenario
from vfm_drake.physics.planar_body import cartesian_state
from vfm_drake.station import make_simulation_station


def with_fields(scenario: Scenario, values: dict) -> Scenario:
    """``scenario`` with each dotted field of ``values`` (e.g. "contact.grip_force_n")
    replaced; not validated (identification keeps to the fields' ranges itself)."""
    sections = {}
    for field, value in values.items():
        section, name = field.split(".", 1)
        sections.setdefault(section, {})[name] = value
    return dc.replace(scenario, **{
        section: _replaced(getattr(scenario, section), fields)
        for section, fields in sections.items()})


def _replaced(params, fields: dict):
    nested = {}
    flat = {}
    for name, value in fields.items():
        head, _, rest = name.partition(".")
        if rest:
            nested.setdefault(head, {})[rest] = value
        else:
            flat[name] = value
    for head, inner in nested.items():
        flat[head] = _replaced(getattr(params, head), inner)
    return dc.replace(params, **flat)


def replay_log(scenario: Scenario, log: ProbeLog, delay_s: float = 0.0,
               start_errors=None) -> list[np.ndarray]:
    """The simulated (x [m], y [m], psi [rad]) at each fitted segment's frame times less
    ``delay_s`` [s] (how late a frame's estimate is stamped), one array per segment of
    ``log.segments``; ``start_errors`` (one (x [m], y [m], psi [rad]) row per segment,
    or None) is added to each segment's recorded start.

    The simulation station (fused; the camera not simulated) runs the whole probe on the
    station's clock with its recorded commands, each held from half a tick before its time
    (so that the fused block starting on it samples it); the shaft starts still at its
    first measured angle. The shaft's position loop and the ERM's rotor thus go through
    the whole history, as they did (both are independent of the object); the object is
    placed at each segment's recorded start (SegmentData.start) when the segment begins.
    The object's state at each fused block's end is interpolated linearly in time (held
    at the segment's start before it)."""
    scenario = dc.replace(
        scenario, initial_state=InitialState(shaft_angle_rad=log.initial_shaft_rad),
        camera=dc.replace(scenario.camera, mode="pose_noise"),
        simulation=dc.replace(scenario.simulation, fused=True))
    builder = DiagramBuilder()
    station = builder.AddNamedSystem("station", make_simulation_station(scenario))
    end = log.command_times[-1] + TICK_S
    times = np.concatenate([log.command_times - TICK_S / 2, [end + TICK_S]])
    values = np.vstack([log.commands, log.commands[-1:]]).T
    for name, rows in (("steering_angle_command", values[:1]), ("motor_command", values[1:])):
        source = builder.AddNamedSystem(name, TrajectorySource(
            PiecewisePolynomial.ZeroOrderHold(times, rows)))
        builder.Connect(source.get_output_port(), station.GetInputPort(name))
    simulator = Simulator(builder.Build())
    root = simulator.get_mutable_context()
    dynamics = station.GetSubsystemByName("vfm_dynamics")
    context = dynamics.GetMyMutableContextFromRoot(root)
    state_port = station.GetOutputPort("object_state")
    station_context = station.GetMyContextFromRoot(root)
    simulator.Initialize()
    block = scenario.simulation.fused_block_period_s
    early = 1e-3 * block  # stops short of a block's event, whatever the rounding
    predictions = []
    errors = np.zeros((len(log.segments), 3)) if start_errors is None else start_errors
    for segment, error in zip(log.segments, errors):
        t0 = segment.start_time_s
        start = np.asarray(segment.start, dtype=float)
        start[:3] += error
        simulator.AdvanceTo(max(t0 - early, root.get_time()))
        dynamics.set_object_state(context, start)
        ends = np.arange(0.0, segment.duration_s + block, block)
        rows = []
        for t in ends:  # short of the block at t0 + t: the state is the one at t0 + t
            simulator.AdvanceTo(t0 + t - early)
            rows.append(cartesian_state(*state_port.Eval(station_context))[:3])
        states = np.array(rows)
        states[:, 2] = np.unwrap(np.concatenate([[start[2]], states[:, 2]]))[1:]
        at = np.clip(segment.times - delay_s, 0.0, ends[-1])
        predictions.append(np.column_stack([np.interp(at, ends, states[:, k])
                                            for k in range(3)]))
    return predictions


def wrap(angle):
    """``angle`` [rad] wrapped to [-pi, pi)."""
    return (np.asarray(angle) + math.pi) % (2 * math.pi) - math.pi
