"""PoseNoiseEstimator, the estimators' shared frame clock (latency, dropouts, holding),
add_pose_estimator in both camera modes, the calibration file and the camera
parameters."""

import math

import numpy as np
import pytest
from pydrake.math import RigidTransform
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from vfm_drake.config import validate_scenario
from vfm_drake.config.objects import thin_object_from_params
from vfm_drake.errors import InputError
from vfm_drake.estimation.factory import (
    add_pose_estimator,
    make_marker_solver,
    make_pose_noise_estimator,
)
from vfm_drake.experiments.perception_check import render_frames
from vfm_drake.perception.camera_model import (
    CameraModel,
    overhead_camera_model,
    read_calibration,
    write_calibration,
)
from vfm_drake.station import make_overhead_camera, make_simulation_station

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


def test_station_has_no_camera_port_in_pose_noise_mode(scenario):
    station = make_simulation_station(scenario)
    outputs = {station.get_output_port(i).get_name()
               for i in range(station.num_output_ports())}
    assert outputs == {"steering_angle_measured", "object_state"}


def test_calibration_file_round_trips_and_drives_the_estimator(scenario, tmp_path):
    model = overhead_camera_model(scenario.camera)
    path = str(tmp_path / "camera.yaml")
    write_calibration(path, model)
    read = read_calibration(path)
    assert (read.width_px, read.height_px) == (640, 480)
    assert read.camera_matrix == pytest.approx(model.camera_matrix)
    assert read.X_OC.GetAsMatrix4() == pytest.approx(model.X_OC.GetAsMatrix4())
    # A calibration that puts the camera 10 mm further along O's x moves the estimate of a
    # rendered frame 10 mm along x: the estimator really uses the file's X_OC.
    shifted = model.X_OC.GetAsMatrix4()
    shifted[0, 3] += 0.010
    shifted_path = str(tmp_path / "shifted.yaml")
    write_calibration(shifted_path, CameraModel(model.width_px, model.height_px,
                                                model.camera_matrix, model.distortion,
                                                RigidTransform(shifted)))
    camera = make_overhead_camera(scenario, thin_object_from_params(scenario.object))
    (_, frame, _), = render_frames(camera, [(0.02, 0.0, 0.0)], RATE)
    exact = make_marker_solver(scenario).measure(frame)
    scenario.camera.calibration_file = shifted_path
    moved = make_marker_solver(scenario).measure(frame)
    assert moved.X_OM.translation() - exact.X_OM.translation() == pytest.approx(
        [0.010, 0.0, 0.0], abs=1e-9)


def test_bad_calibration_file_names_the_field(scenario, tmp_path):
    with pytest.raises(InputError, match="camera.calibration_file"):
        read_calibration(str(tmp_path / "missing.yaml"))
    bad = tmp_path / "bad.yaml"
    bad.write_text("%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n")
    with pytest.raises(InputError, match="camera_matrix"):
        read_calibration(str(bad))


@pytest.mark.parametrize("field, value, message", [
    ("mode", "stereo", "camera.mode"),
    ("frame_rate_hz", 0.0, "camera.frame_rate_hz"),
    ("width_px", 8, "camera.width_px"),
    ("latency_frames", -1, "camera.latency_frames"),
    ("dropout_probability", 1.0, "camera.dropout_probability"),
    ("corner_refinement", "none", "camera.corner_refinement"),
    ("position_m", [0.0, 0.0, -0.1], "camera.position_m"),
])
def test_bad_camera_parameters_name_the_field(scenario, field, value, message):
    setattr(scenario.camera, field, value)
    with pytest.raises(InputError, match=message.replace(".", r"\.")):
        validate_scenario(scenario)


@pytest.mark.parametrize("field, value, message", [
    ("id", 50, r"camera\.marker\.id.*\[0, 49\]"),
    ("dictionary", "DICT_9X9", r"camera\.marker\.dictionary"),
    ("size_m", 0.3, r"camera\.marker\.size_m.*label"),
    ("offset_m", [0.099, 0.0], r"camera\.marker\.size_m.*label"),
])
def test_bad_marker_parameters_name_the_field(scenario, field, value, message):
    scenario.camera.marker.size_m = 0.04
    setattr(scenario.camera.marker, field, value)
    with pytest.raises(InputError, match=message):
        validate_scenario(scenario)


def test_bad_degradation_and_noise_name_the_field(scenario):
    scenario.camera.degradation.resolution_scale = 0.0
    with pytest.raises(InputError, match=r"camera\.degradation\.resolution_scale"):
        validate_scenario(scenario)
    scenario.camera.degradation.resolution_scale = 1.0
    scenario.camera.pose_noise.position_sigma_m = -1e-3
    with pytest.raises(InputError, match=r"camera\.pose_noise\.position_sigma_m"):
        validate_scenario(scenario)


def test_missing_calibration_file_is_caught_by_validation(scenario, tmp_path):
    scenario.camera.calibration_file = str(tmp_path / "nope.yaml")
    with pytest.raises(InputError, match=r"camera\.calibration_file"):
        validate_scenario(scenario)
