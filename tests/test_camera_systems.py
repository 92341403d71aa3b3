"""The camera's systems alone: ObjectPoseSource, ImageDegradation and the scene's object
mesh."""

import math

import numpy as np
import pytest
from pydrake.geometry import FramePoseVector, GeometryFrame, SceneGraph
from pydrake.systems.analysis import Simulator
from pydrake.systems.sensors import ImageRgba8U

from vfm_drake.config import ImageDegradationParams
from vfm_drake.config.objects import OBJECT_CATALOGUE
from vfm_drake.physics.thin_object import prism_mesh
from vfm_drake.systems.camera_scene import extruded_polygon_obj
from vfm_drake.systems.image_degradation import ImageDegradation
from vfm_drake.systems.object_pose_source import ObjectPoseSource


def test_object_pose_source_holds_the_pose_between_exposures():
    scene_graph = SceneGraph()
    source_id = scene_graph.RegisterSource("test")
    frame_id = scene_graph.RegisterFrame(source_id, GeometryFrame("object"))
    poser = ObjectPoseSource(frame_id=frame_id, period_s=0.1)
    simulator = Simulator(poser)
    context = simulator.get_mutable_context()
    port = poser.GetInputPort("object_state")
    port.FixValue(context, [0.02, math.pi / 2, 0.3, 0, 0, 0])
    simulator.AdvanceTo(0.01)  # initialisation and the exposure at t = 0

    def pose():
        value = poser.GetOutputPort("geometry_pose").Eval(context)
        assert isinstance(value, FramePoseVector)
        return value.value(frame_id)

    assert pose().translation() == pytest.approx([0.0, 0.02, 0.0], abs=1e-12)
    port.FixValue(context, [0.05, 0.0, -0.2, 0, 0, 0])
    simulator.AdvanceTo(0.05)  # between exposures: still the first pose
    assert pose().translation() == pytest.approx([0.0, 0.02, 0.0], abs=1e-12)
    simulator.AdvanceTo(0.15)  # the exposure at 0.1 s took the new pose
    assert pose().translation() == pytest.approx([0.05, 0.0, 0.0], abs=1e-12)
    assert pose().rotation().ToRollPitchYaw().yaw_angle() == pytest.approx(-0.2)


def degraded(params, image_value=100, t=0.0):
    system = ImageDegradation(params, frame_rate_hz=60.0, seed=4, width_px=64, height_px=48)
    context = system.CreateDefaultContext()
    image = ImageRgba8U(64, 48)
    image.mutable_data[:, :, :3] = image_value
    image.mutable_data[:, :, 3] = 255
    system.GetInputPort("rendered_image").FixValue(context, image)
    context.SetTime(t)
    return system.GetOutputPort("camera_image").Eval(context).data.copy()


def test_degradation_applies_exposure_and_noise_of_the_given_size():
    params = ImageDegradationParams(resolution_scale=1.0, blur_sigma_px=0.0,
                                    noise_sigma_levels=6.0, exposure_gain=0.5)
    out = degraded(params)
    assert out[:, :, 3].min() == 255
    assert out[:, :, 0].mean() == pytest.approx(50.0, abs=1.0)
    assert out[:, :, 0].astype(float).std() == pytest.approx(6.0, rel=0.15)
    # The same frame is the same image; the next frame has fresh noise.
    assert np.array_equal(degraded(params, t=0.001), out)
    assert not np.array_equal(degraded(params, t=1 / 60), out)


def test_degradation_saturates_and_leaves_a_flat_image_flat_without_noise():
    params = ImageDegradationParams(resolution_scale=0.5, blur_sigma_px=2.0,
                                    noise_sigma_levels=0.0, exposure_gain=3.0)
    assert np.all(degraded(params, image_value=200)[:, :, :3] == 255)
    params.exposure_gain = 1.0
    assert np.all(degraded(params, image_value=80)[:, :, :3] == 80)


def test_the_scene_obj_is_the_objects_prism_mesh():
    """The camera's object is the very mesh the kernel builds (Wavefront OBJ, 1-based)."""
    for name in ("disk", "card"):
        thin_object = OBJECT_CATALOGUE[name]
        lines = extruded_polygon_obj(thin_object).splitlines()
        v = np.array([[float(x) for x in ln.split()[1:]] for ln in lines if ln.startswith("v ")])
        f = np.array([[int(i) - 1 for i in ln.split()[1:]] for ln in lines
                      if ln.startswith("f ")])
        vertices, triangles = prism_mesh(thin_object.outline_B, thin_object.thickness_m)
        np.testing.assert_allclose(v, vertices, rtol=1e-8, atol=1e-12)
        np.testing.assert_array_equal(f, triangles)
