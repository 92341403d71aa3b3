"""The camera channel's JPEG encoding: rendered frames published as JPEG and decoded by the
hardware station's LcmImageArrayToImages give the marker's pose as the lossless frames
do."""

import math

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantValueSource, ConstantVectorSource
from pydrake.systems.sensors import ImageRgba8U

from vfm_drake.config import load_scenario
from vfm_drake.config.objects import thin_object_from_params
from vfm_drake.estimation.factory import make_marker_solver
from vfm_drake.experiments.perception_check import render_frames, sample_survey_poses
from vfm_drake.hardware.camera_publisher import add_camera_image_publisher
from vfm_drake.station import make_overhead_camera
from vfm_drake.station.hardware import HardwareConfig, make_hardware_station


def _received(frame: np.ndarray, compression: str) -> np.ndarray:
    """``frame`` published on memq:// with ``compression`` and decoded by the hardware
    station's camera port."""
    lcm = DrakeLcm("memq://")
    builder = DiagramBuilder()
    station = builder.AddNamedSystem("station", make_hardware_station(HardwareConfig(),
                                                                      lcm=lcm))
    for name, value in (("steering_angle_command", [0.0]), ("motor_command", [0, 0, 0.1])):
        source = builder.AddSystem(ConstantVectorSource(value))
        builder.Connect(source.get_output_port(), station.GetInputPort(name))
    image = ImageRgba8U(frame.shape[1], frame.shape[0])
    image.mutable_data[:] = frame
    source = builder.AddSystem(ConstantValueSource(AbstractValue.Make(image)))
    add_camera_image_publisher(builder, source.get_output_port(), lcm=lcm,
                               frame_rate_hz=60.0, compression=compression)
    simulator = Simulator(builder.Build())
    simulator.AdvanceTo(0.02)
    context = station.GetMyContextFromRoot(simulator.get_context())
    return station.GetOutputPort("camera_image").Eval(context).data.copy()


@pytest.fixture(scope="module")
def rendered():
    scenario = load_scenario()
    camera = make_overhead_camera(scenario, thin_object_from_params(scenario.object))
    poses = sample_survey_poses(scenario, 6, np.random.default_rng(2))
    return scenario, [frame.copy() for _, frame, _ in
                      render_frames(camera, poses, scenario.camera.frame_rate_hz)]


def test_zlib_is_lossless_and_jpeg_changes_less_than_the_sensor_noise(rendered):
    """JPEG smooths the frame by less than the simulated sensor's own noise adds (its mean
    absolute value: noise_sigma_levels sqrt(2 / pi))."""
    scenario, frames = rendered
    frame = frames[0]
    np.testing.assert_array_equal(_received(frame, "zlib"), frame)
    jpeg = _received(frame, "jpeg")
    assert jpeg.shape == frame.shape and (jpeg[..., 3] == 255).all()
    difference = np.abs(jpeg[..., :3].astype(int) - frame[..., :3])
    noise = scenario.camera.degradation.noise_sigma_levels * math.sqrt(2.0 / math.pi)
    assert difference.mean() < noise


def test_jpeg_frames_give_the_lossless_frames_estimates(rendered):
    """The estimator on the JPEG frames against the same frames lossless: RMS differences
    below a fifth of the camera's own noise (pose_noise's sigmas), so the channel adds
    under 4 % to the estimate's variance."""
    scenario, frames = rendered
    solver = make_marker_solver(scenario)
    position, orientation = [], []
    for frame in frames:
        lossless, jpeg = solver.measure(frame), solver.measure(_received(frame, "jpeg"))
        assert lossless is not None and jpeg is not None
        position.append(math.hypot(
            jpeg.r_m * math.cos(jpeg.phi_rad) - lossless.r_m * math.cos(lossless.phi_rad),
            jpeg.r_m * math.sin(jpeg.phi_rad) - lossless.r_m * math.sin(lossless.phi_rad)))
        orientation.append(math.remainder(jpeg.psi_rad - lossless.psi_rad, math.tau))
    sigma = scenario.camera.pose_noise
    assert math.sqrt(np.mean(np.square(position))) < sigma.position_sigma_m / 5.0
    assert math.sqrt(np.mean(np.square(orientation))) < math.radians(
        sigma.orientation_sigma_deg) / 5.0


def test_an_unknown_compression_is_refused():
    with pytest.raises(ValueError, match="compression = 'png'"):
        add_camera_image_publisher(DiagramBuilder(), None, lcm=DrakeLcm("memq://"),
                                   frame_rate_hz=60.0, compression="png")
