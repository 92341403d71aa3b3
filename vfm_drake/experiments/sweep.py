"""The frequency sweep: rotation speed against motor frequency (the paper's FEM figure of
section III-A) and translation drift against frequency and duty cycle.

- Drift: the ``drift`` job (the object from rest with its COM at the contact, the shaft
  along +x) with a constant drive and with the pulsed drive Omega(t); the mean velocity
  along +x over the second half of the run.
- Rotation, on the circle of the swept frequency: the COM at rest at that frequency's r_c
  (``controller.cyclic_radius_m``; auto's for the frequency, where the circle holds from
  the drift field), the shaft along r-hat (where INITIATE_CIRCLE leaves it), the kick at
  theta_dt for Delta_t and then theta = pi relative to the true r-hat (SteeringFrame at
  the controller's command period and lead limit), the motor at the swept frequency
  throughout; the mean psidot after the first half second.
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from vfm_drake.config import InitialState, Scenario
from vfm_drake.config.cyclic_radius import resolve_cyclic_radius
from vfm_drake.experiments.engine import Engine, run_ordered
from vfm_drake.experiments.open_loop import (
    connect_true_relative_steering,
    drift_velocity_m_s,
    simulate_open_loop,
)
from vfm_drake.station import make_simulation_station

CSV_FIELDS = ("frequency_hz", "drift_mm_s", "drift_duty_mm_s", "rotation_deg_s", "mean_r_mm",
              "r_c_mm")
SETTLE_S = 0.5  # rotation measured after this long past the kick [s]


def rotation_speed(*, scenario: Scenario, frequency_hz: float, seconds: float) -> tuple:
    """(mean psidot [rad/s], mean r [m], r_c [m]) of the kick-then-theta=pi run described
    in the module docstring at ``frequency_hz``, ``seconds`` [s] long in all."""
    scenario = resolve_cyclic_radius(dc.replace(scenario, controller=dc.replace(
        scenario.controller, rotation_frequency_hz=frequency_hz)))
    c = scenario.controller
    scenario = dc.replace(scenario, initial_state=InitialState(r_m=c.cyclic_radius_m))
    builder = DiagramBuilder()
    station = builder.AddNamedSystem("station", make_simulation_station(scenario))
    motor = builder.AddNamedSystem("motor", ConstantVectorSource([frequency_hz, 1.0, 0.1]))
    builder.Connect(motor.get_output_port(), station.GetInputPort("motor_command"))
    schedule = PiecewisePolynomial.ZeroOrderHold(
        [0.0, c.kick_duration_s, seconds + 1.0],
        np.array([[c.kick_angle_rad, math.pi, math.pi]]))
    theta = builder.AddNamedSystem("theta", TrajectorySource(schedule))
    connect_true_relative_steering(builder, station, theta.get_output_port(),
                                   c.steering_period_s, c.steering_max_lead_rad)
    logger = LogVectorOutput(station.GetOutputPort("object_state"), builder, 0.01)
    simulator = Simulator(builder.Build())
    simulator.AdvanceTo(seconds)
    log = logger.FindLog(simulator.get_context())
    t, states = log.sample_times(), log.data().T
    after = t >= c.kick_duration_s + SETTLE_S
    psi = states[after, 2]
    return ((psi[-1] - psi[0]) / (t[after][-1] - t[after][0]), float(states[after, 0].mean()),
            c.cyclic_radius_m)


def _frequency_row(job) -> dict:
    """The sweep's row at one frequency: (scenario, frequency [Hz], duty cycle, pulse
    period [s], drift and rotation run lengths [s])."""
    scenario, frequency, duty_cycle, pulse_period_s, drift_seconds, rotation_seconds = job
    drift = {}
    for duty in (1.0, duty_cycle):
        at_rest = dc.replace(scenario, initial_state=InitialState())
        result = simulate_open_loop(scenario=at_rest, frequency_hz=frequency, duty_cycle=duty,
                                    pulse_period_s=pulse_period_s, seconds=drift_seconds,
                                    alpha_rad=0.0)
        drift[duty] = 1e3 * drift_velocity_m_s(result)
    psidot, mean_r, r_c = rotation_speed(scenario=scenario, frequency_hz=frequency,
                                         seconds=rotation_seconds)
    return {"frequency_hz": float(frequency), "drift_mm_s": drift[1.0],
            "drift_duty_mm_s": drift[duty_cycle], "rotation_deg_s": math.degrees(psidot),
            "mean_r_mm": 1e3 * mean_r, "r_c_mm": 1e3 * r_c}


def sweep_frequency(*, scenario: Scenario, frequencies_hz, duty_cycle: float,
                    pulse_period_s: float, drift_seconds: float, rotation_seconds: float,
                    engine: Engine = Engine(), progress=None) -> list:
    """One row (CSV_FIELDS, mm, mm/s, deg/s) per frequency, the frequencies on
    ``engine``."""
    return run_ordered(engine, _frequency_row, [
        (scenario, frequency, duty_cycle, pulse_period_s, drift_seconds, rotation_seconds)
        for frequency in frequencies_hz], progress=progress)


def plot_sweep(rows: list, *, title: str):
    """Rotation speed and drift speeds against frequency, as a matplotlib Figure."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 4), constrained_layout=True)
    FigureCanvasAgg(fig)
    f = [row["frequency_hz"] for row in rows]
    rotation, drift = fig.subplots(1, 2)
    rotation.plot(f, [row["rotation_deg_s"] for row in rows], "o-")
    rotation.set_xlabel("frequency [Hz]")
    rotation.set_ylabel("rotation speed psidot [deg/s]")
    rotation.set_title("kick, then theta = pi on the circle at r_c(f)")
    drift.plot(f, [row["drift_mm_s"] for row in rows], "o-", label="constant")
    drift.plot(f, [row["drift_duty_mm_s"] for row in rows], "s--", label="duty cycle")
    drift.set_xlabel("frequency [Hz]")
    drift.set_ylabel("drift speed [mm/s]")
    drift.set_title("translation from the contact")
    drift.legend()
    for axis in (rotation, drift):
        axis.grid(alpha=0.3)
    fig.suptitle(title)
    return fig
