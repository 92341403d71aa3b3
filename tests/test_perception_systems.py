"""The perception's building blocks alone: ObjectPoseSource, ImageDegradation, the marker
and the object's mesh."""

import math

import cv2
import numpy as np
import pytest
from pydrake.geometry import FramePoseVector, GeometryFrame, SceneGraph
from pydrake.systems.analysis import Simulator
from pydrake.systems.sensors import ImageRgba8U

from vfm_drake.config import ImageDegradationParams, MarkerParams
from vfm_drake.config.objects import OBJECT_CATALOGUE
from vfm_drake.perception.marker import aruco_dictionary, label_fits, marker_geometry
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


def test_marker_texture_is_the_configured_id_with_a_white_margin():
    geometry = marker_geometry(MarkerParams(id=7), OBJECT_CATALOGUE["card"])
    texture = geometry.label_texture_rgb()
    assert texture[0].min() == 255 and texture[:, 0].min() == 255
    detector = cv2.aruco.ArucoDetector(aruco_dictionary("DICT_4X4_50"))
    _, ids, _ = detector.detectMarkers(cv2.cvtColor(texture, cv2.COLOR_RGB2GRAY))
    assert ids.ravel().tolist() == [7]
    assert geometry.label_size_m == pytest.approx(geometry.size_m * 8 / 6)


@pytest.mark.parametrize("name", list(OBJECT_CATALOGUE))
def test_automatic_marker_size_fits_every_catalogue_object(name):
    thin_object = OBJECT_CATALOGUE[name]
    geometry = marker_geometry(MarkerParams(), thin_object)
    assert label_fits(thin_object, geometry)
    assert 0.005 < geometry.size_m <= 0.040


def test_extruded_mesh_is_closed_and_outward():
    """The mesh's volume by the divergence theorem is area x thickness (positive:
    outward normals) for the disk and the card."""
    for name in ("disk", "card"):
        thin_object = OBJECT_CATALOGUE[name]
        lines = extruded_polygon_obj(thin_object.outline_B, thin_object.thickness_m)
        v = np.array([[float(x) for x in ln.split()[1:]] for ln in lines.splitlines()
                      if ln.startswith("v ")])
        faces = [[int(i) - 1 for i in ln.split()[1:]] for ln in lines.splitlines()
                 if ln.startswith("f ")]
        volume = sum(np.dot(v[a], np.cross(v[b], v[c])) for a, b, c in faces) / 6.0
        assert volume == pytest.approx(thin_object.area_m2 * thin_object.thickness_m,
                                       rel=1e-6)
