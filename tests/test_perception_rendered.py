"""OverheadCamera and ArucoPoseEstimator on rendered frames: detection, accuracy against
the degradation defaults, a calibration file's X_OC, and what happens when the marker is
lost or a frame is bad."""

import math

import numpy as np
import pytest
from pydrake.math import RigidTransform
from pydrake.systems.analysis import Simulator
from pydrake.systems.sensors import ImageRgba8U

from vfm_drake.config import load_scenario
from vfm_drake.config.objects import thin_object_from_params
from vfm_drake.estimation.factory import make_aruco_pose_estimator, make_marker_solver
from vfm_drake.experiments.perception_check import render_frames, sample_survey_poses
from vfm_drake.perception.camera_model import (
    CameraModel,
    overhead_camera_model,
    write_calibration,
)
from vfm_drake.station import make_overhead_camera


def planar_errors(poses, measurements):
    """Per frame: COM position error [m] (x, y) and orientation error [rad], or None."""
    out = []
    for (r, phi, psi), m in zip(poses, measurements):
        if m is None:
            out.append(None)
            continue
        dpsi = m.psi_rad - psi
        out.append((m.r_m * math.cos(m.phi_rad) - r * math.cos(phi),
                    m.r_m * math.sin(m.phi_rad) - r * math.sin(phi),
                    math.atan2(math.sin(dpsi), math.cos(dpsi))))
    return out


def render_and_measure(scenario, poses):
    camera = make_overhead_camera(scenario, thin_object_from_params(scenario.object))
    solver = make_marker_solver(scenario)
    frames = [frame.copy() for _, frame, _ in
              render_frames(camera, poses, scenario.camera.frame_rate_hz)]
    return frames, [solver.measure(f) for f in frames]


# Poses of the default run: enough that the 99 % requirement separates a camera that
# meets it from one that does not (test_marker_is_detected_in_nearly_every_workspace_pose).
DETECTION_POSES = 600


@pytest.fixture(scope="module")
def default_run():
    scenario = load_scenario()
    poses = sample_survey_poses(scenario, DETECTION_POSES, np.random.default_rng(11))
    frames, measurements = render_and_measure(scenario, poses)
    return scenario, poses, frames, measurements


def test_marker_is_detected_in_nearly_every_workspace_pose(default_run):
    """The marker is found in at least 99 % of survey poses with the default degradation.
    The default camera misses about 0.1-0.2 % of frames (perception-check: 4 and 7 of
    6000, 3000 poses of seeds 1 and 2, before and after the sprite's half-pixel fix), at
    random among poses and noise draws, so the count of misses in n poses is Poisson. With
    150 poses 99 % allows a single miss, and a camera missing 0.2 % fails 4 % of seeds (the
    old seed 11 missed 3 of 150 with the fix and none without, for no real difference); with
    600 it allows 6 misses: a 0.25 % camera fails with probability 1e-3, a 2 % camera (12
    expected) passes with probability 5 % (one at the limit, 1 %, passes 61 %: the test
    catches a clearly poorer camera). 600 poses take about 4.5 s (7.5 ms a frame)."""
    _, poses, _, measurements = default_run
    detected = sum(m is not None for m in measurements)
    assert detected >= 0.99 * len(poses)


def test_errors_match_the_pose_noise_model_of_the_defaults(default_run):
    """The default degradation and the pose_noise mode's default sigmas describe the same
    camera: the rendered frames' mean COM error is sigma sqrt(pi/2) (a 2-D Gaussian's mean
    radius) and their orientation RMS is the orientation sigma, within 30 %; neither is
    above the paper's 1.5 mm and 1 degree."""
    scenario, poses, _, measurements = default_run
    errors = np.array([e for e in planar_errors(poses, measurements) if e is not None])
    position_mm = 1e3 * np.hypot(errors[:, 0], errors[:, 1])
    orientation_deg = np.degrees(errors[:, 2])
    sigma = scenario.camera.pose_noise
    assert position_mm.mean() == pytest.approx(
        1e3 * sigma.position_sigma_m * math.sqrt(math.pi / 2.0), rel=0.3)
    assert np.sqrt(np.mean(orientation_deg ** 2)) == pytest.approx(
        sigma.orientation_sigma_deg, rel=0.3)
    assert position_mm.mean() < 1.5 and np.abs(orientation_deg).mean() < 1.0


def undegraded_scenario():
    scenario = load_scenario()
    d = scenario.camera.degradation
    d.resolution_scale, d.blur_sigma_px, d.noise_sigma_levels, d.exposure_gain = 1, 0, 0, 1
    return scenario


def test_an_undegraded_image_gives_an_unbiased_estimate():
    """With no degradation the only error is the pixel grid: no mean offset (a half-pixel
    slip between Drake's and OpenCV's pixel conventions would be 0.35 mm) and sub-mm,
    sub-degree errors."""
    scenario = undegraded_scenario()
    poses = sample_survey_poses(scenario, 30, np.random.default_rng(3))
    _, measurements = render_and_measure(scenario, poses)
    errors = np.array(planar_errors(poses, measurements))
    assert np.abs(errors[:, :2].mean(axis=0)).max() < 0.1e-3
    assert np.abs(errors[:, 2].mean()) < math.radians(0.1)
    assert np.abs(errors[:, :2]).max() < 1.5e-3
    assert np.abs(errors[:, 2]).max() < math.radians(1.0)


def test_marker_offset_and_yaw_are_undone():
    """A marker printed 20 mm off the COM and turned 30 degrees still gives the COM."""
    scenario = undegraded_scenario()
    scenario.object.name = "rectangle"
    scenario.camera.marker.offset_m = [0.02, -0.01]
    scenario.camera.marker.yaw_deg = 30.0
    poses = np.array([[0.03, 0.4, -1.0], [0.05, 2.5, 2.0], [0.0, 0.0, 0.7]])
    _, measurements = render_and_measure(scenario, poses)
    for e in planar_errors(poses, measurements):
        assert math.hypot(e[0], e[1]) < 1.5e-3 and abs(e[2]) < math.radians(1.0)


def test_another_id_in_view_is_ignored():
    scenario = load_scenario()
    poses = np.array([[0.02, 1.0, 0.3]])
    scenario.camera.marker.id = 3
    frames, _ = render_and_measure(scenario, poses)
    scenario.camera.marker.id = 0
    assert make_marker_solver(scenario).measure(frames[0]) is None


def test_the_estimator_uses_the_calibration_files_X_OC(tmp_path):
    """A calibration that puts the camera 10 mm further along O's x moves the estimate of a
    rendered frame 10 mm along x."""
    scenario = load_scenario()
    model = overhead_camera_model(scenario.camera)
    shifted = model.X_OC.GetAsMatrix4()
    shifted[0, 3] += 0.010
    path = str(tmp_path / "shifted.yaml")
    write_calibration(path, CameraModel(model.width_px, model.height_px, model.camera_matrix,
                                        model.distortion, RigidTransform(shifted)))
    frames, (exact,) = render_and_measure(scenario, np.array([[0.02, 0.0, 0.0]]))
    scenario.camera.calibration_file = path
    moved = make_marker_solver(scenario).measure(frames[0])
    assert moved.X_OM.translation() - exact.X_OM.translation() == pytest.approx(
        [0.010, 0.0, 0.0], abs=1e-9)


def run_estimator(estimator, context, simulator, image, frame):
    """Feeds ``image`` and runs until just after tick ``frame``."""
    estimator.GetInputPort("camera_image").FixValue(context, image)
    simulator.AdvanceTo((frame + 0.5) / estimator.frame_rate_hz)
    return (estimator.GetOutputPort("estimated_state").Eval(context).copy(),
            estimator.GetOutputPort("measurement_valid").Eval(context)[0],
            estimator.GetOutputPort("measurement_time").Eval(context)[0])


def as_image(rgba):
    image = ImageRgba8U(rgba.shape[1], rgba.shape[0])
    image.mutable_data[:] = rgba
    return image


def test_lost_marker_and_bad_frames_hold_the_last_estimate(default_run):
    """Marker outside the image, occluded, and corrupted frames (all black, wrong size):
    measurement_valid drops to 0, the estimate and its capture time are held, nothing
    raises; a good frame brings it back."""
    scenario, poses, frames, measurements = default_run
    scenario.camera.latency_frames = 0
    estimator = make_aruco_pose_estimator(scenario)
    simulator = Simulator(estimator)
    context = simulator.get_mutable_context()
    good = as_image(frames[0])
    state, valid, t_capture = run_estimator(estimator, context, simulator, good, 3)
    assert valid == 1.0 and t_capture == pytest.approx(3 / 60)
    assert state == pytest.approx(measurements[0].state)

    outside, _ = render_and_measure(scenario, np.array([[0.3, 0.0, 0.0]]))
    occluded = frames[0].copy()
    corners = measurements[0].corners_px
    u0, v0 = np.floor(corners.min(axis=0)).astype(int)
    u1, v1 = np.ceil(corners.max(axis=0)).astype(int)
    occluded[v0 - 2:v1 + 3, u0 - 2:u1 + 3, :3] = (200, 160, 140)  # a fingertip over it
    black = np.zeros_like(frames[0])
    black[:, :, 3] = 255
    small = frames[0][::2, ::2].copy()
    frame = 3
    for bad in (outside[0], occluded, black, small):
        frame += 2
        held, valid, held_time = run_estimator(estimator, context, simulator, as_image(bad),
                                               frame)
        assert valid == 0.0
        assert held == pytest.approx(state) and held_time == pytest.approx(3 / 60)
    _, valid, t_capture = run_estimator(estimator, context, simulator, good, frame + 2)
    assert valid == 1.0 and t_capture == pytest.approx((frame + 2) / 60)


def test_solver_rejects_frames_of_the_wrong_type(default_run):
    scenario, _, frames, _ = default_run
    solver = make_marker_solver(scenario)
    assert solver.measure(frames[0].astype(np.float32)) is None
    assert solver.measure(frames[0][:, :, :3].copy()) is None
    assert solver.measure(np.zeros((480, 640, 4), np.uint8)) is None
