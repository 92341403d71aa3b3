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
from vfm_drake.physics.fused_block import STATE_SIZE
from vfm_drake.physics.planar_body import polar_state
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


def replay_log(scenario: Scenario, log: ProbeLog) -> list[np.ndarray]:
    """The simulated (x [m], y [m], psi [rad]) at each fitted segment's frame times, one
    array per segment of ``log.segments``.

    The simulation station (fused; the camera not simulated) runs the whole probe on the
    probe's clock with its recorded commands, each held from half a tick before its time
    (so that the fused block starting on it samples it); the shaft starts still at its
    first measured angle. The shaft's position loop and the ERM's rotor thus go through
    the whole history, as they did (both are independent of the object); the object is
    placed at each segment's recorded start (SegmentData.start) when the segment begins.
    The station's object_state is read at each capture time as the pose estimator reads
    it (the state of the last block begun before that time)."""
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
    predictions = []
    for segment in log.segments:
        simulator.AdvanceTo(max(segment.start_time_s, root.get_time()))
        _place_object(context, segment.start)
        rows = []
        for t in segment.start_time_s + segment.times:
            simulator.AdvanceTo(t)
            r, phi, psi = state_port.Eval(station_context)[:3]
            rows.append((r * math.cos(phi), r * math.sin(phi), psi))
        predicted = np.array(rows)
        predicted[:, 2] = np.unwrap(np.concatenate([[segment.start[2]],
                                                    predicted[:, 2]]))[1:]
        predictions.append(predicted)
    return predictions


def _place_object(context, start) -> None:
    """Sets FusedVfmDynamics' object to ``start`` (x, y, psi, vx, vy, psidot in O): the
    first six of its block state (vfm_drake.physics.fused_block: x, y, psi, vx, vy,
    psidot, rotor speed and phase, shaft angle, rate and integral term; discrete state
    group 0) and its object_state output (group 1), leaving the rotor and the shaft."""
    block = context.get_mutable_discrete_state(0)
    if block.size() != STATE_SIZE:
        raise RuntimeError(f"FusedVfmDynamics' block state has {block.size()} values, "
                           f"not {STATE_SIZE}: _place_object needs updating")
    value = block.get_value().copy()
    value[:6] = start
    block.SetFromVector(value)
    context.get_mutable_discrete_state(1).SetFromVector(polar_state(*start))


def wrap(angle):
    """``angle`` [rad] wrapped to [-pi, pi)."""
    return (np.asarray(angle) + math.pi) % (2 * math.pi) - math.pi
