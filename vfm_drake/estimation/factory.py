"""add_pose_estimator: the controller side's eyes, for either camera mode.

- ``camera.mode: rendered``: the station has a ``camera_image`` port (OverheadCamera); an
  ArucoPoseEstimator reads it.
- ``camera.mode: pose_noise``: the station renders nothing and has no ``camera_image``
  port (a fake image would be worse than none); a PoseNoiseEstimator reads the station's
  ground truth ``object_state`` instead, with the noise, latency and dropouts of the
  scenario. Simulation only: a hardware station has no object_state.

Either way the returned system's output ports are ``estimated_state`` (3: r [m], phi [rad],
psi [rad] in O), ``measurement_valid`` (1: 0/1) and ``measurement_time`` (1: capture time
[s] of the frame the estimate comes from).
"""

from __future__ import annotations

import math

from vfm_drake.config.objects import thin_object_from_params
from vfm_drake.estimation.aruco_pose_estimator import ArucoPoseEstimator
from vfm_drake.estimation.pose_noise_estimator import PoseNoiseEstimator
from vfm_drake.perception.camera_model import CameraModel, overhead_camera_model, read_calibration
from vfm_drake.perception.marker import marker_geometry, marker_plane_height_m
from vfm_drake.perception.marker_pose import MarkerPoseSolver, marker_visibility


def _estimator_camera_model(camera_params) -> CameraModel:
    """The estimator's calibration: ``camera.calibration_file`` if given, else exactly the
    simulated camera."""
    if camera_params.calibration_file:
        return read_calibration(camera_params.calibration_file)
    return overhead_camera_model(camera_params)


def make_marker_solver(scenario) -> MarkerPoseSolver:
    """The detection and PnP of the scenario's marker with the estimator's calibration."""
    thin_object = thin_object_from_params(scenario.object)
    return MarkerPoseSolver(camera=_estimator_camera_model(scenario.camera),
                            marker=marker_geometry(scenario.camera.marker, thin_object),
                            marker_height_m=marker_plane_height_m(thin_object),
                            corner_refinement=scenario.camera.corner_refinement)


def make_aruco_pose_estimator(scenario) -> ArucoPoseEstimator:
    """An ArucoPoseEstimator for the scenario's marker, camera rate, latency and dropouts."""
    cam = scenario.camera
    return ArucoPoseEstimator(solver=make_marker_solver(scenario),
                              frame_rate_hz=cam.frame_rate_hz,
                              latency_frames=cam.latency_frames,
                              dropout_probability=cam.dropout_probability, seed=cam.seed)


def make_pose_noise_estimator(scenario) -> PoseNoiseEstimator:
    """A PoseNoiseEstimator with the scenario's sigmas, camera rate, latency, dropouts and
    the simulated camera's field of view."""
    cam = scenario.camera
    thin_object = thin_object_from_params(scenario.object)
    visible = marker_visibility(overhead_camera_model(cam),
                                marker_geometry(cam.marker, thin_object),
                                marker_plane_height_m(thin_object))
    return PoseNoiseEstimator(
        position_sigma_m=cam.pose_noise.position_sigma_m,
        orientation_sigma_rad=math.radians(cam.pose_noise.orientation_sigma_deg),
        frame_rate_hz=cam.frame_rate_hz, latency_frames=cam.latency_frames,
        dropout_probability=cam.dropout_probability, seed=cam.seed, visible=visible,
        kernels=scenario.simulation.kernels)


def add_pose_estimator(builder, station, scenario):
    """Adds the pose estimator for ``station`` to ``builder`` (which holds it), connects it
    and returns it: the ArUco estimator on ``camera_image`` where the station has one (the
    hardware station; the simulation station with ``camera.mode: rendered``), else the
    pose-noise model on ``object_state``. Its output ports are ``estimated_state``,
    ``measurement_valid`` and ``measurement_time``."""
    if station.HasOutputPort("camera_image"):
        estimator = builder.AddNamedSystem("aruco_pose_estimator",
                                           make_aruco_pose_estimator(scenario))
        builder.Connect(station.GetOutputPort("camera_image"),
                        estimator.GetInputPort("camera_image"))
    else:
        estimator = builder.AddNamedSystem("pose_noise_estimator",
                                           make_pose_noise_estimator(scenario))
        builder.Connect(station.GetOutputPort("object_state"),
                        estimator.GetInputPort("object_state"))
    return estimator
