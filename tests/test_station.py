"""make_simulation_station: the ports of the station boundary (docs/design.md, "Station
boundary"), and the fused fast path against the separate LeafSystems."""

import math

import numpy as np
import pytest
from pydrake.systems.sensors import ImageRgba8U

from vfm_drake.experiments.open_loop import simulate_open_loop
from vfm_drake.station import make_simulation_station


@pytest.mark.parametrize("fidelity", ["cycle", "averaged"])
@pytest.mark.parametrize("fused", [True, False])
def test_ports_are_exactly_the_station_boundary(scenario, fidelity, fused):
    scenario.simulation.fidelity = fidelity
    scenario.simulation.fused = fused
    scenario.camera.mode = "rendered"
    station = make_simulation_station(scenario)
    inputs = {station.get_input_port(i).get_name(): station.get_input_port(i).size()
              for i in range(station.num_input_ports())}
    outputs = {station.get_output_port(i).get_name(): station.get_output_port(i).size()
               for i in range(station.num_output_ports())}
    assert inputs == {"steering_angle_command": 1, "motor_command": 3}
    assert outputs == {"steering_angle_measured": 1, "object_state": 6, "camera_image": 0}
    image = station.GetOutputPort("camera_image").Eval(station.CreateDefaultContext())
    assert isinstance(image, ImageRgba8U)
    assert (image.width(), image.height()) == (640, 480)


def test_station_has_no_camera_port_in_pose_noise_mode(scenario):
    station = make_simulation_station(scenario)
    outputs = {station.get_output_port(i).get_name()
               for i in range(station.num_output_ports())}
    assert outputs == {"steering_angle_measured", "object_state"}


@pytest.mark.parametrize("fidelity, seconds", [("cycle", 0.3), ("averaged", 1.0)])
def test_fused_and_separate_systems_give_the_same_trajectory(scenario, fidelity, seconds):
    """The fused system runs the same kernels in the same order as the separate systems'
    simultaneous discrete updates: the trajectories agree to rounding. The run steers the
    shaft through a quarter turn while the card slides, spins and pulses."""
    scenario.object.name = "card"
    scenario.simulation.fidelity = fidelity
    scenario.initial_state.r_m = 0.005
    scenario.initial_state.psidot_rad_s = 0.5
    runs = []
    for fused in (True, False):
        scenario.simulation.fused = fused
        runs.append(simulate_open_loop(scenario=scenario, frequency_hz=220.0, duty_cycle=0.5,
                                       pulse_period_s=0.1, seconds=seconds,
                                       alpha_rad=math.pi / 2))
    fused_run, separate_run = runs
    assert fused_run.times == pytest.approx(separate_run.times)
    moved = np.ptp(fused_run.cartesian()[:, :2], axis=0).max()
    assert moved > 1e-3
    assert fused_run.cartesian() == pytest.approx(separate_run.cartesian(), rel=1e-9,
                                                  abs=1e-12)


@pytest.mark.parametrize("kernels", ["compiled", "python"])
def test_a_motor_command_out_of_range_stops_the_fused_station_naming_the_field(scenario,
                                                                             kernels):
    """The firmware rejects a duty cycle above 1; so does the fused block, before it steps."""
    scenario.simulation.fidelity = "averaged"
    scenario.simulation.kernels = kernels
    with pytest.raises(ValueError, match=r"motor_command duty_cycle = 1.5 is not allowed"):
        simulate_open_loop(scenario=scenario, frequency_hz=200.0, duty_cycle=1.5,
                           seconds=0.05, alpha_rad=0.0)
