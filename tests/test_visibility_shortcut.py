"""The pose-noise camera's fast visibility test: inside the view disc the marker is seen
without projecting, and the answer is the projection's everywhere."""

import dataclasses as dc
import math

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix

from vfm_drake.config import load_scenario
from vfm_drake.config.objects import OBJECT_CATALOGUE
from vfm_drake.perception.camera_model import overhead_camera_model
from vfm_drake.perception.marker import marker_geometry, marker_plane_height_m
from vfm_drake.perception.marker_pose import marker_visibility


def _projected(camera, marker, height):
    """The reference: all four corners projected by the camera model."""
    corners_B = np.array([marker.X_BM.multiply(p) for p in marker.corners_M()])

    def visible(x, y, psi):
        c, s = math.cos(psi), math.sin(psi)
        p_O = np.column_stack([x + c * corners_B[:, 0] - s * corners_B[:, 1],
                               y + s * corners_B[:, 0] + c * corners_B[:, 1],
                               np.full(4, height)])
        return camera.sees_O(p_O)

    return visible


def test_the_view_disc_of_the_default_camera_is_its_half_height_at_the_marker():
    """The default camera, 0.40 m above O with a 45 degree vertical field of view, looks
    straight down: at the marker's height its view is a 4:3 rectangle centred under it,
    and the inscribed disc's radius is half the shorter side, (0.40 - z) tan 22.5 deg (the
    image's edge is half a pixel past the outer pixel centres, 240 px from the principal
    point)."""
    scenario = load_scenario()
    camera = overhead_camera_model(scenario.camera)
    z = marker_plane_height_m(OBJECT_CATALOGUE["disk"])
    x, y, radius = camera.view_disc_O(z)
    half = (scenario.camera.position_m[2] - z) * math.tan(math.radians(22.5))
    assert (x, y) == pytest.approx((0.0, 0.0), abs=1e-12)
    assert radius == pytest.approx(half, rel=2e-9)


@pytest.mark.parametrize("tilt_deg", [0.0, 12.0])
def test_the_shortcut_answers_as_the_projection_at_random_poses(tilt_deg):
    """2000 poses over and past the image's edge, the camera straight down and tilted."""
    scenario = load_scenario()
    camera = overhead_camera_model(scenario.camera)
    if tilt_deg:
        X_OC = RigidTransform(RotationMatrix.MakeXRotation(math.pi + math.radians(tilt_deg)),
                              camera.X_OC.translation())
        camera = dc.replace(camera, X_OC=X_OC)
    disk = OBJECT_CATALOGUE["disk"]
    marker = marker_geometry(scenario.camera.marker, disk)
    height = marker_plane_height_m(disk)
    fast, reference = marker_visibility(camera, marker, height), _projected(camera, marker,
                                                                            height)
    rng = np.random.default_rng(5)
    poses = np.column_stack([rng.uniform(-0.25, 0.25, (2000, 2)),
                             rng.uniform(-math.pi, math.pi, 2000)])
    answers = [fast(*pose) for pose in poses]
    assert answers == [reference(*pose) for pose in poses]
    assert 0 < sum(answers) < len(answers)


def test_a_lens_with_distortion_has_no_view_disc():
    camera = overhead_camera_model(load_scenario().camera)
    distorted = dc.replace(camera, distortion=np.array([0.1, 0.0, 0.0, 0.0, 0.0]))
    assert distorted.view_disc_O(0.002)[2] == 0.0
