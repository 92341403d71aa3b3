"""A short spot check of the MultibodyPlant grasp (simulation.fidelity: multibody): the
station's ports, rest with the motor off, the default force drive's momentum balance below
the slip threshold and its drift direction, and the orbit drive against the compliant
cycle law. The full comparison is examples/multibody_validation.py (docs/multibody.md)."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from vfm_drake.config import load_scenario
from vfm_drake.config.objects import thin_object_from_params
from vfm_drake.station import make_simulation_station

# mu_s = mu_k: SAP has no static friction. The coarse SAP step keeps the test short; the
# drift converges as the step shrinks (docs/multibody.md).
COMMON = ("contact: {normal_model: compliant, static_friction: 0.5, kinetic_friction: 0.5}, "
          "simulation: {multibody_time_step_s: 1.0e-4}")


def _run(fidelity, frequency_hz, seconds, shaft_rad=0.0, drive="force", samples=10,
         start_s=0.0):
    """The object_state at ``samples`` equal steps from ``start_s`` to ``seconds``, the
    measured shaft angle, the station and the scenario."""
    scenario = load_scenario(overrides=[
        f"{{{COMMON}}}", f"{{simulation: {{fidelity: {fidelity}, multibody_drive: {drive}}}}}"])
    station = make_simulation_station(scenario)
    simulator = Simulator(station)
    context = simulator.get_mutable_context()
    station.GetInputPort("steering_angle_command").FixValue(context, [shaft_rad])
    station.GetInputPort("motor_command").FixValue(context, [frequency_hz, 1.0, 0.1])
    rows = []
    for t in np.linspace(start_s, seconds, samples + 1)[1:]:
        simulator.AdvanceTo(t)
        rows.append(station.GetOutputPort("object_state").Eval(context).copy())
    measured = station.GetOutputPort("steering_angle_measured").Eval(context)[0]
    return np.array(rows), measured, station, scenario


def _x(rows):
    return rows[:, 0] * np.cos(rows[:, 1])


def test_the_multibody_station_has_the_stations_ports_and_rests_with_the_motor_off():
    """The force drive's mount carries the grasp's preload: at rest it stays at rest."""
    rows, measured, station, _ = _run("multibody", 0.0, 0.05, shaft_rad=0.2)
    ports = {station.get_input_port(i).get_name() for i in range(station.num_input_ports())}
    assert ports == {"steering_angle_command", "motor_command"}
    outputs = {station.get_output_port(i).get_name()
               for i in range(station.num_output_ports())}
    assert outputs == {"steering_angle_measured", "object_state"}
    assert rows.shape == (10, 6)
    assert np.max(rows[:, 0]) < 1e-5  # at rest: under 0.01 mm
    assert measured > 0.1  # the shaft has turned, as the encoder reads it


def test_below_the_slip_threshold_the_disk_rides_with_the_erm_housing():
    """At 100 Hz the rotor's force (0.47 N) stays under mu F_0 (0.63 N): the disk sticks to
    the pad and the two swing along the shaft as one body, with the momentum balance's
    amplitude m l / (M + M_h) (14.6 um), not the orbit drive's m l / M (15.4 um). The
    swing at 100 Hz is fitted under the slow sway of the stack on its soft mount (7 Hz)."""
    rows, _, _, scenario = _run("multibody", 100.0, 0.2, samples=400, start_s=0.16)
    t = np.linspace(0.16, 0.2, 401)[1:]
    w = 2.0 * math.pi * 100.0
    basis = np.column_stack([np.cos(w * t), np.sin(w * t), np.ones_like(t), t - 0.18,
                             (t - 0.18) ** 2])
    fit, *_ = np.linalg.lstsq(basis, _x(rows), rcond=None)
    mass = thin_object_from_params(scenario.object).mass_kg
    moment, housing = scenario.erm.eccentric_moment_kg_m, scenario.erm.housing_mass_kg
    assert math.hypot(fit[0], fit[1]) == pytest.approx(moment / (mass + housing), rel=0.02)


def test_the_force_drive_moves_the_disk_along_the_shaft_direction():
    """theta is the direction the object moves (our rotor's spin sense): at 200 Hz the
    force drive carries the disk along the shaft, +x here and -x with the shaft turned
    by pi, at mm/s."""
    speeds = []
    for shaft in (0.0, math.pi):
        rows, _, _, _ = _run("multibody", 200.0, 0.2, shaft_rad=shaft)
        x = _x(rows)
        speeds.append((x[-1] - x[4]) / (0.2 * 5 / 10))
    assert speeds[0] > 1e-3 and speeds[1] < -1e-3


def test_the_orbit_drive_drifts_like_the_compliant_cycle_law():
    """At 200 Hz the disk rides above its bounce frequency on a pad on the orbit (114 Hz):
    both drift against the shaft direction, at speeds within 20 % of each other over the
    last half."""
    speeds = []
    for fidelity in ("cycle", "multibody"):
        rows, _, _, _ = _run(fidelity, 200.0, 0.2, drive="orbit")
        x = _x(rows)
        speeds.append((x[-1] - x[4]) / (0.2 * 5 / 10))
    assert speeds[0] < -1e-3 and speeds[1] < -1e-3
    assert speeds[1] == pytest.approx(speeds[0], rel=0.2)
