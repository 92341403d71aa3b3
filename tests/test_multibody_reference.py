"""A short spot check of the MultibodyPlant grasp (simulation.fidelity: multibody) against
the compliant cycle law: the station's ports, rest with the motor off, and the drift at
200 Hz. The full comparison is examples/multibody_validation.py (docs/multibody.md)."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from vfm_drake.config import load_scenario
from vfm_drake.station import make_simulation_station

# mu_s = mu_k: SAP has no static friction. The coarse SAP step keeps the test short; the
# drift converges from above as the step shrinks (docs/multibody.md).
COMMON = ("contact: {normal_model: compliant, static_friction: 0.5, kinetic_friction: 0.5}, "
          "simulation: {multibody_time_step_s: 1.0e-4}")


def _run(fidelity, frequency_hz, seconds, shaft_rad=0.0):
    scenario = load_scenario(overrides=[f"{{{COMMON}}}",
                                        f"{{simulation: {{fidelity: {fidelity}}}}}"])
    station = make_simulation_station(scenario)
    simulator = Simulator(station)
    context = simulator.get_mutable_context()
    station.GetInputPort("steering_angle_command").FixValue(context, [shaft_rad])
    station.GetInputPort("motor_command").FixValue(context, [frequency_hz, 1.0, 0.1])
    rows = []
    for t in np.linspace(0.0, seconds, 11)[1:]:
        simulator.AdvanceTo(t)
        rows.append(station.GetOutputPort("object_state").Eval(context).copy())
    measured = station.GetOutputPort("steering_angle_measured").Eval(context)[0]
    return np.array(rows), measured, station


def test_the_multibody_station_has_the_stations_ports_and_rests_with_the_motor_off():
    rows, measured, station = _run("multibody", 0.0, 0.05, shaft_rad=0.2)
    ports = {station.get_input_port(i).get_name() for i in range(station.num_input_ports())}
    assert ports == {"steering_angle_command", "motor_command"}
    outputs = {station.get_output_port(i).get_name()
               for i in range(station.num_output_ports())}
    assert outputs == {"steering_angle_measured", "object_state"}
    assert rows.shape == (10, 6)
    assert np.max(rows[:, 0]) < 1e-5  # at rest: under 0.01 mm
    assert measured > 0.1  # the shaft has turned, as the encoder reads it


def test_the_multibody_grasp_drifts_like_the_compliant_cycle_law():
    """At 200 Hz the disk rides above its bounce frequency (114 Hz): both drift against
    the shaft direction, at speeds within 20 % of each other over the last half."""
    speeds = []
    for fidelity in ("cycle", "multibody"):
        rows, _, _ = _run(fidelity, 200.0, 0.2)
        x = rows[:, 0] * np.cos(rows[:, 1])
        speeds.append((x[-1] - x[4]) / (0.2 * 5 / 10))
    assert speeds[0] < -1e-3 and speeds[1] < -1e-3
    assert speeds[1] == pytest.approx(speeds[0], rel=0.2)
    assert math.isfinite(speeds[1])
