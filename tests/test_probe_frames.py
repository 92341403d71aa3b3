"""Issue 16: the hardware probe measures every camera frame it receives, once, stamped
with the frame's own time, however many arrive between two of its ticks (a SIL catching
up, a probe starved of CPU); and its sockets hold the frames that reach them."""

import math
import zlib

import cv2
import numpy as np
import pytest
from drake import lcmt_image, lcmt_image_array
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.lcm import LcmInterfaceSystem
from pydrake.systems.primitives import ConstantVectorSource

from vfm_drake.calibration.frame_poses import FramePoseEstimator, decode_rgba
from vfm_drake.config import load_scenario
from vfm_drake.estimation.factory import make_marker_solver
from vfm_drake.hardware.lcm_url import check_lcm_url
from vfm_drake.lcmtypes import lcmt_vfm_pose
from vfm_drake.lcmtypes.channels import with_receive_buffer
from vfm_drake.station import make_simulation_station

SCENARIO = ["{camera: {mode: rendered, frame_rate_hz: 30.0, width_px: 320, height_px: 240, "
            "degradation: {resolution_scale: 1.0, blur_sigma_px: 0.5}}}",
            "{initial_state: {r_m: 0.003, phi_rad: 0.5, psi_rad: 0.3}}"]


@pytest.fixture(scope="module")
def frame():
    """The rendered camera's first frame of the object at (3 mm, 0.5 rad), psi 0.3 rad:
    (the scenario, the RGBA frame)."""
    scenario = load_scenario(overrides=SCENARIO)
    station = make_simulation_station(scenario)
    context = station.CreateDefaultContext()
    station.GetInputPort("motor_command").FixValue(context, [0.0, 0.0, 0.1])
    station.GetInputPort("steering_angle_command").FixValue(context, [0.0])
    simulator = Simulator(station, context)
    simulator.Initialize()
    return scenario, station.GetOutputPort("camera_image").Eval(context).data.copy()


def _message(rgba, utime, compression):
    image = lcmt_image()
    image.header.utime = utime
    image.width, image.height = rgba.shape[1], rgba.shape[0]
    image.channel_type = lcmt_image.CHANNEL_TYPE_UINT8
    if compression == "jpeg":
        ok, data = cv2.imencode(".jpg", cv2.cvtColor(rgba, cv2.COLOR_RGBA2BGR))
        image.pixel_format, image.row_stride = lcmt_image.PIXEL_FORMAT_RGB, 3 * image.width
        image.compression_method, image.data = lcmt_image.COMPRESSION_METHOD_JPEG, data.tobytes()
    else:
        image.pixel_format, image.row_stride = lcmt_image.PIXEL_FORMAT_RGBA, 4 * image.width
        image.compression_method = lcmt_image.COMPRESSION_METHOD_ZLIB
        image.data = zlib.compress(rgba.tobytes())
    image.size = len(image.data)
    message = lcmt_image_array()
    message.header.utime, message.num_images, message.images = utime, 1, [image]
    return message


def test_zlib_is_the_frame_and_jpeg_close_to_it(frame):
    _, rgba = frame
    assert np.array_equal(decode_rgba(_message(rgba, 1, "zlib").images[0]), rgba)
    jpeg = decode_rgba(_message(rgba, 1, "jpeg").images[0])
    assert jpeg.shape == rgba.shape and np.mean(np.abs(jpeg.astype(int) - rgba)) < 3.0
    broken = _message(rgba, 1, "zlib").images[0]
    broken.data = broken.data[:100]
    assert decode_rgba(broken) is None  # an invalid frame, not an exception


def test_every_frame_of_a_burst_is_measured_once_with_its_own_stamp(frame):
    scenario, rgba = frame
    lcm = DrakeLcm("memq://")
    builder = DiagramBuilder()
    builder.AddSystem(LcmInterfaceSystem(lcm))
    estimator = builder.AddSystem(FramePoseEstimator(
        lcm=lcm, channel="CAMERA", pose_channel="POSE", solver=make_marker_solver(scenario),
        period_s=0.01))
    shaft = builder.AddSystem(ConstantVectorSource([0.25]))
    builder.Connect(shaft.get_output_port(), estimator.GetInputPort("steering_angle_measured"))
    poses = []
    lcm.Subscribe("POSE", lambda data: poses.append(lcmt_vfm_pose.decode(data)))
    simulator = Simulator(builder.Build())
    simulator.Initialize()
    stamps = [1_000_000, 1_033_333, 1_066_667, 1_100_000]  # four frames in one tick
    for k, utime in enumerate(stamps):
        lcm.Publish("CAMERA", _message(rgba, utime, ("jpeg", "zlib")[k % 2]).encode())
    simulator.AdvanceTo(0.035)
    lcm.HandleSubscriptions(0)
    assert [p.capture_utime for p in poses] == stamps
    for p in poses:
        assert p.valid and p.steering_angle_measured_rad == 0.25
        assert p.r_m == pytest.approx(0.003, abs=5e-4)
        assert p.phi_rad == pytest.approx(0.5, abs=0.2)
        assert math.remainder(p.psi_rad - 0.3, 2 * math.pi) == pytest.approx(0.0, abs=0.03)
    context = estimator.GetMyContextFromRoot(simulator.get_context())
    assert estimator.GetOutputPort("estimated_state").Eval(context)[0] == pytest.approx(
        poses[-1].r_m)


def test_a_camera_url_gets_a_socket_buffer_for_its_frames():
    # Every socket of the group receives the camera's frames (140 KiB at 640x480).
    assert with_receive_buffer("udpm://239.255.76.67:7667?ttl=0", 4096) == \
        "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4096"
    assert with_receive_buffer("udpm://239.255.76.67:7667", 4096) == \
        "udpm://239.255.76.67:7667?recv_buf_size=4096"
    assert with_receive_buffer("udpm://239.255.76.67:7667?recv_buf_size=9", 4096) == \
        "udpm://239.255.76.67:7667?recv_buf_size=9"
    assert with_receive_buffer("memq://") == "memq://"
    assert check_lcm_url(with_receive_buffer("udpm://239.255.76.67:7667?ttl=0"))
