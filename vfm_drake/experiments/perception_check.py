"""perception_check: how well the rendered camera and the ArUco estimator track the
object, and how fast, over random poses across the camera's survey disc (``vfm-drake
perception-check``)."""

from __future__ import annotations

import math
import time

import cv2
import numpy as np

from vfm_drake.config import Scenario
from vfm_drake.config.objects import thin_object_from_params
from vfm_drake.estimation.factory import make_marker_solver
from vfm_drake.io import write_bytes
from vfm_drake.perception.camera_model import overhead_camera_model
from vfm_drake.perception.marker import marker_geometry, marker_plane_height_m
from vfm_drake.perception.marker_pose import marker_visibility
from vfm_drake.physics.workspace import object_has_contact
from vfm_drake.station import make_overhead_camera

# The survey disc of the perception check: COM positions within 75 mm of the contact (the
# largest r_c of the paper's Table II, the phone's), wider than any object's workspace
# (vfm_drake.physics.workspace, 2.9-40 mm): the camera must also see the object where a
# drift or the cyclic motion takes it, anywhere the contact is still on the object.
SURVEY_RADIUS_M = 0.075


def sample_survey_poses(scenario: Scenario, count: int, rng: np.random.Generator):
    """``count`` (r, phi, psi) uniform over the survey disc (SURVEY_RADIUS_M) and in
    orientation, each holding the object at the contact and showing the whole marker to
    the camera."""
    thin_object = thin_object_from_params(scenario.object)
    visible = marker_visibility(overhead_camera_model(scenario.camera),
                                marker_geometry(scenario.camera.marker, thin_object),
                                marker_plane_height_m(thin_object))
    poses = []
    while len(poses) < count:
        r = SURVEY_RADIUS_M * math.sqrt(rng.uniform())
        phi, psi = rng.uniform(-math.pi, math.pi, 2)
        x, y = r * math.cos(phi), r * math.sin(phi)
        if object_has_contact(thin_object, (r, phi, psi, 0.0, 0.0, 0.0)) and visible(x, y, psi):
            poses.append((r, phi, psi))
    return np.array(poses)


def render_frames(camera, poses, frame_rate_hz: float):
    """Yields (pose, RGBA frame, render seconds) for each pose, frame k at k / rate."""
    context = camera.CreateDefaultContext()
    state_port = camera.GetInputPort("object_state")
    image_port = camera.GetOutputPort("camera_image")
    if len(poses):  # warm up the renderer (VTK's first frame builds its pipeline)
        state_port.FixValue(context, [*poses[0], 0.0, 0.0, 0.0])
        camera.ExecuteInitializationEvents(context)
        image_port.Eval(context)
    for k, (r, phi, psi) in enumerate(poses):
        context.SetTime(k / frame_rate_hz)
        state_port.FixValue(context, [r, phi, psi, 0.0, 0.0, 0.0])
        camera.ExecuteInitializationEvents(context)  # expose the frame at this pose
        start = time.perf_counter()
        frame = image_port.Eval(context).data
        yield (r, phi, psi), frame, time.perf_counter() - start


def _stats(values) -> dict:
    v = np.asarray(values, float)
    if v.size == 0:
        return {"mean": None, "std": None, "max": None}
    return {"mean": float(v.mean()), "std": float(v.std()), "max": float(v.max())}


def perception_check(*, scenario: Scenario, frames: int, seed: int = 0,
                     save_frame: str | None = None, progress=None) -> dict:
    """Renders ``frames`` random survey poses of the scenario's object (always rendered,
    whatever ``camera.mode``), estimates each, and returns the detection count, the
    position error of the COM in O's plane [mm], the orientation error [deg] and the
    milliseconds per frame of rendering (with degradation) and of estimation.
    ``save_frame`` writes the first frame as a PNG."""
    thin_object = thin_object_from_params(scenario.object)
    camera = make_overhead_camera(scenario, thin_object)
    solver = make_marker_solver(scenario)
    poses = sample_survey_poses(scenario, frames, np.random.default_rng(seed))
    position_mm, orientation_deg, render_s, estimate_s = [], [], [], []
    for k, (truth, frame, seconds) in enumerate(
            render_frames(camera, poses, scenario.camera.frame_rate_hz)):
        if k == 0 and save_frame:
            write_bytes(save_frame, cv2.imencode(
                ".png", cv2.cvtColor(frame, cv2.COLOR_RGBA2BGR))[1].tobytes())
        render_s.append(seconds)
        start = time.perf_counter()
        measured = solver.measure(frame)
        estimate_s.append(time.perf_counter() - start)
        if measured is not None:
            r, phi, psi = truth
            position_mm.append(1e3 * math.hypot(
                measured.r_m * math.cos(measured.phi_rad) - r * math.cos(phi),
                measured.r_m * math.sin(measured.phi_rad) - r * math.sin(phi)))
            error = measured.psi_rad - psi
            orientation_deg.append(abs(math.degrees(math.atan2(math.sin(error),
                                                                math.cos(error)))))
        if progress:
            progress((k + 1) / frames)
    return {"frames": frames, "detected": len(position_mm),
            "position_error_mm": _stats(position_mm),
            "orientation_error_deg": _stats(orientation_deg),
            "ms_per_frame": {"render": 1e3 * float(np.mean(render_s)),
                             "estimate": 1e3 * float(np.mean(estimate_s))}}
