"""The pose estimators' shared frame clock (latency, dropouts, holding), the pose-noise
model, and add_pose_estimator on the simulation station in both camera modes."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from vfm_drake.estimation.factory import add_pose_estimator, make_pose_noise_estimator
from vfm_drake.station import make_simulation_station

RATE = 60.0


def sample(estimator, true_state, frames):
    """Runs the estimator alone on a fixed object_state; per frame (estimate, valid,
    time), read just after each tick."""
    simulator = Simulator(estimator)
    context = simulator.get_mutable_context()
    estimator.GetInputPort("object_state").FixValue(context, true_state)
    rows = []
    for k in range(frames):
        simulator.AdvanceTo((k + 0.5) / RATE)
        rows.append((*estimator.GetOutputPort("estimated_state").Eval(context),
                     estimator.GetOutputPort("measurement_valid").Eval(context)[0],
                     estimator.GetOutputPort("measurement_time").Eval(context)[0]))
    return np.array(rows)


def test_pose_noise_statistics_match_the_configured_sigmas(scenario):
    """1000 frames of a still object: the errors in x, y (in O) and psi have zero mean
    and the configured standard deviations, within 20 %."""
    scenario.camera.latency_frames = 0
    truth = (0.03, 0.6, 0.4)
    rows = sample(make_pose_noise_estimator(scenario), [*truth, 0, 0, 0], 1000)
    assert rows[:, 3].all()
    x = rows[:, 0] * np.cos(rows[:, 1]) - truth[0] * math.cos(truth[1])
    y = rows[:, 0] * np.sin(rows[:, 1]) - truth[0] * math.sin(truth[1])
    psi = rows[:, 2] - truth[2]
    sigma = scenario.camera.pose_noise
    for error, expected in ((x, sigma.position_sigma_m), (y, sigma.position_sigma_m),
                            (psi, math.radians(sigma.orientation_sigma_deg))):
        assert error.std() == pytest.approx(expected, rel=0.2)
        assert abs(error.mean()) < 4 * expected / math.sqrt(1000)


def test_latency_releases_each_frame_whole_frames_later(scenario):
    """With latency_frames = 2, nothing is valid during the first two ticks, then each
    tick releases the frame captured two ticks earlier."""
    scenario.camera.latency_frames = 2
    rows = sample(make_pose_noise_estimator(scenario), [0.02, 0.0, 0.0, 0, 0, 0], 6)
    assert list(rows[:, 3]) == [0, 0, 1, 1, 1, 1]
    assert rows[:2, 4] == pytest.approx([-math.inf, -math.inf])
    assert rows[2:, 4] == pytest.approx(np.arange(4) / RATE)


def test_dropouts_are_lost_frames_that_hold_the_estimate(scenario):
    scenario.camera.latency_frames = 0
    scenario.camera.dropout_probability = 0.3
    rows = sample(make_pose_noise_estimator(scenario), [0.02, 1.0, 0.0, 0, 0, 0], 1000)
    valid = rows[:, 3].astype(bool)
    assert (~valid).mean() == pytest.approx(0.3, abs=0.05)
    lost = np.flatnonzero(~valid[1:]) + 1
    assert rows[lost, :3] == pytest.approx(rows[lost - 1, :3])  # held
    assert rows[lost, 4] == pytest.approx(rows[lost - 1, 4])
    again = sample(make_pose_noise_estimator(scenario), [0.02, 1.0, 0.0, 0, 0, 0], 1000)
    assert again == pytest.approx(rows)  # reproducible from the seed


def test_pose_noise_flags_a_marker_outside_the_image(scenario):
    """As in the rendered mode, a marker the camera cannot see gives no estimate: 0.3 m
    from the contact is outside the 0.44 x 0.33 m view."""
    scenario.camera.latency_frames = 0
    rows = sample(make_pose_noise_estimator(scenario), [0.3, 0.0, 0.0, 0, 0, 0], 3)
    assert not rows[:, 3].any()


@pytest.mark.parametrize("mode", ["pose_noise", "rendered"])
def test_add_pose_estimator_tracks_the_station_in_both_modes(scenario, mode):
    """Closed diagram: the station (averaged model, the card sliding outward at 240 Hz)
    and the factory's estimator; the released estimates follow the true state at their
    capture times, and the port names are the controller's."""
    scenario.camera.mode = mode
    scenario.object.name = "card"
    scenario.simulation.fidelity = "averaged"
    scenario.initial_state.r_m = 0.01
    scenario.initial_state.phi_rad = 0.5
    scenario.initial_state.psi_rad = 0.2
    scenario.initial_state.shaft_angle_rad = 0.5
    builder = DiagramBuilder()
    station = builder.AddNamedSystem("station", make_simulation_station(scenario))
    motor = builder.AddSystem(ConstantVectorSource([240.0, 1.0, 0.1]))
    builder.Connect(motor.get_output_port(), station.GetInputPort("motor_command"))
    shaft = builder.AddSystem(ConstantVectorSource([0.5]))
    builder.Connect(shaft.get_output_port(), station.GetInputPort("steering_angle_command"))
    estimator = add_pose_estimator(builder, station, scenario)
    names = {estimator.get_output_port(i).get_name(): estimator.get_output_port(i).size()
             for i in range(estimator.num_output_ports())}
    assert names == {"estimated_state": 3, "measurement_valid": 1, "measurement_time": 1}
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    truth_by_tick = {}
    station_context = station.GetMyContextFromRoot(context)
    estimator_context = estimator.GetMyContextFromRoot(context)
    r_first = None
    for k in range(1, 16):
        simulator.AdvanceTo(k / RATE)
        truth_by_tick[k] = station.GetOutputPort("object_state").Eval(station_context)[:3]
        simulator.AdvanceTo((k + 0.5) / RATE)
        assert estimator.GetOutputPort("measurement_valid").Eval(estimator_context)[0] == 1
        t = estimator.GetOutputPort("measurement_time").Eval(estimator_context)[0]
        captured = int(round(t * RATE))
        assert captured == k - scenario.camera.latency_frames
        r, phi, psi = estimator.GetOutputPort("estimated_state").Eval(estimator_context)
        if captured in truth_by_tick:
            r_true, phi_true, psi_true = truth_by_tick[captured]
            assert math.hypot(r * math.cos(phi) - r_true * math.cos(phi_true),
                              r * math.sin(phi) - r_true * math.sin(phi_true)) < 4e-3
            assert abs(psi - psi_true) < math.radians(4.0)
            r_first = r_true if r_first is None else r_first
    assert truth_by_tick[15][0] - r_first > 2e-3  # the card really moved
