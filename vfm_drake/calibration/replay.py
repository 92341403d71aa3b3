"""replay_segment: one probe segment re-simulated on the simulation station, from its
recorded start pose with its recorded commands; and the scenario with named fields
replaced (the parameters being identified)."""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from vfm_drake.calibration.probe_log import SegmentData
from vfm_drake.calibration.script import TICK_S
from vfm_drake.config import InitialState, Scenario
from vfm_drake.config.objects import thin_object_from_params
from vfm_drake.station import make_simulation_station
from vfm_drake.trial import RunMonitor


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


def replay_segment(scenario: Scenario, segment: SegmentData) -> np.ndarray:
    """The simulated (x [m], y [m], psi [rad], shaft angle [rad]) at each of
    ``segment.times``: the station started in ``segment.start`` (the shaft at rest) at the time of
    the segment's action (the pulsed drive's phase is the station's clock's), its inputs held
    from each recorded command (applied from half a tick before its time, so that the
    fused block starting on it samples it), its object_state read as the pose estimator
    reads it (the last block's). After a drop the state holds; psi is unwrapped from the
    start's."""
    r, phi, psi, shaft, vx, vy, psidot = segment.start
    radius = max(r, 1e-9)
    scenario = dc.replace(scenario, initial_state=InitialState(
        r_m=r, phi_rad=phi, psi_rad=psi, shaft_angle_rad=shaft,
        rdot_m_s=(math.cos(phi) * vx + math.sin(phi) * vy),
        phidot_rad_s=(math.cos(phi) * vy - math.sin(phi) * vx) / radius,
        psidot_rad_s=psidot),
        camera=dc.replace(scenario.camera, mode="pose_noise"))
    builder = DiagramBuilder()
    station = builder.AddNamedSystem("station", make_simulation_station(scenario))
    t0 = segment.action_time_s
    times = t0 + np.concatenate([segment.command_times - TICK_S / 2,
                                 [segment.duration_s + TICK_S]])
    values = np.vstack([segment.commands, segment.commands[-1:]]).T
    for name, rows in (("steering_angle_command", values[:1]), ("motor_command", values[1:])):
        source = builder.AddNamedSystem(name, TrajectorySource(
            PiecewisePolynomial.ZeroOrderHold(times, rows)))
        builder.Connect(source.get_output_port(), station.GetInputPort(name))
    state = LogVectorOutput(station.GetOutputPort("object_state"), builder, TICK_S)
    shaft_log = LogVectorOutput(station.GetOutputPort("steering_angle_measured"), builder,
                                TICK_S)
    simulator = Simulator(builder.Build())
    RunMonitor(simulator, station=station,
               thin_object=thin_object_from_params(scenario.object))
    context = simulator.get_mutable_context()
    context.SetTime(t0)
    simulator.AdvanceTo(t0 + segment.duration_s)
    log = state.FindLog(context)
    t, s = log.sample_times() - t0, log.data()
    shaft_angles = shaft_log.FindLog(context).data()[0]
    k = np.clip(np.searchsorted(t, segment.times + 1e-9, side="right") - 1, 0, len(t) - 1)
    x, y = s[0, k] * np.cos(s[1, k]), s[0, k] * np.sin(s[1, k])
    psi_sim = np.unwrap(np.concatenate([[psi], s[2]]))[1:][k]
    return np.column_stack([x, y, psi_sim, shaft_angles[k]])


def wrap(angle):
    """``angle`` [rad] wrapped to [-pi, pi)."""
    return (np.asarray(angle) + math.pi) % (2 * math.pi) - math.pi
