"""VideoCaptureCameraSource: a video of rendered frames, written with cv2.VideoWriter,
replayed through ArucoPoseEstimator gives the rendered poses back."""

import math

import cv2
import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from vfm_drake.config.objects import thin_object_from_params
from vfm_drake.errors import InputError
from vfm_drake.estimation.factory import make_aruco_pose_estimator
from vfm_drake.experiments.perception_check import render_frames, sample_survey_poses
from vfm_drake.hardware.camera_source import VideoCaptureCameraSource
from vfm_drake.station import make_overhead_camera


def test_replayed_video_gives_the_rendered_poses(scenario, tmp_path):
    scenario.camera.latency_frames = 0
    rate = scenario.camera.frame_rate_hz
    poses = sample_survey_poses(scenario, 8, np.random.default_rng(5))
    camera = make_overhead_camera(scenario, thin_object_from_params(scenario.object))
    video = str(tmp_path / "replay.avi")
    writer = cv2.VideoWriter(video, cv2.VideoWriter_fourcc(*"FFV1"), rate, (640, 480))
    assert writer.isOpened()
    for _, frame, _ in render_frames(camera, poses, rate):
        writer.write(cv2.cvtColor(frame, cv2.COLOR_RGBA2BGR))
    writer.release()

    builder = DiagramBuilder()
    source = builder.AddSystem(VideoCaptureCameraSource(
        video, frame_rate_hz=rate, width_px=640, height_px=480))
    estimator = builder.AddSystem(make_aruco_pose_estimator(scenario))
    builder.Connect(source.GetOutputPort("camera_image"),
                    estimator.GetInputPort("camera_image"))
    simulator = Simulator(builder.Build())
    context = estimator.GetMyContextFromRoot(simulator.get_context())
    # Frame k is read at tick k, and the estimator's update at tick k sees it.
    for k, (r, phi, psi) in enumerate(poses):
        simulator.AdvanceTo((k + 0.5) / rate)
        assert estimator.GetOutputPort("measurement_valid").Eval(context)[0] == 1.0
        assert estimator.GetOutputPort("measurement_time").Eval(context)[0] == \
            pytest.approx(k / rate)
        r_hat, phi_hat, psi_hat = estimator.GetOutputPort("estimated_state").Eval(context)
        assert math.hypot(r_hat * math.cos(phi_hat) - r * math.cos(phi),
                          r_hat * math.sin(phi_hat) - r * math.sin(phi)) < 3e-3
        assert abs(math.remainder(psi_hat - psi, 2 * math.pi)) < math.radians(4.0)
    # Past the end of the file: black frames, invalid, the last estimate held.
    held = estimator.GetOutputPort("estimated_state").Eval(context).copy()
    simulator.AdvanceTo((len(poses) + 1.5) / rate)
    assert estimator.GetOutputPort("measurement_valid").Eval(context)[0] == 0.0
    assert estimator.GetOutputPort("estimated_state").Eval(context) == pytest.approx(held)
    source.release()


def test_missing_video_file_is_an_input_error(tmp_path):
    with pytest.raises(InputError, match="must be a device index or an existing video"):
        VideoCaptureCameraSource(str(tmp_path / "none.avi"), frame_rate_hz=60.0,
                                 width_px=640, height_px=480)


def test_a_device_is_asked_for_its_newest_frame_only(monkeypatch):
    """A camera device's driver queue (V4L2: four frames) would hand a reader that fell
    behind once a stale frame at every tick after: the source asks for a queue of one."""
    import vfm_drake.hardware.camera_source as camera_source

    class Device:
        def __init__(self, source):
            self.source, self.settings = source, {}

        def isOpened(self):
            return True

        def set(self, prop, value):
            self.settings[prop] = value
            return True

    monkeypatch.setattr(camera_source.cv2, "VideoCapture", Device)
    source = VideoCaptureCameraSource("0", frame_rate_hz=60.0, width_px=640, height_px=480)
    assert source._capture.source == 0
    assert source._capture.settings[cv2.CAP_PROP_BUFFERSIZE] == 1
    assert source._capture.settings[cv2.CAP_PROP_FPS] == 60.0
