"""The perception kernels alone: the printed marker (its image, its automatic size) and the
camera's OpenCV calibration file."""

import cv2
import numpy as np
import pytest

from vfm_drake.config import MarkerParams, load_scenario
from vfm_drake.config.objects import OBJECT_CATALOGUE
from vfm_drake.errors import InputError
from vfm_drake.perception.camera_model import (
    overhead_camera_model,
    read_calibration,
    write_calibration,
)
from vfm_drake.perception.marker import (
    TEXTURE_PX_PER_MODULE,
    aruco_dictionary,
    label_fits,
    marker_geometry,
    marker_plane_height_m,
)
from vfm_drake.perception.marker_pose import marker_visibility


def test_marker_texture_is_the_configured_id_with_a_white_margin():
    geometry = marker_geometry(MarkerParams(id=7), OBJECT_CATALOGUE["card"])
    texture = geometry.label_texture_rgb()
    assert texture[0].min() == 255 and texture[:, 0].min() == 255
    detector = cv2.aruco.ArucoDetector(aruco_dictionary("DICT_4X4_50"))
    _, ids, _ = detector.detectMarkers(cv2.cvtColor(texture, cv2.COLOR_RGB2GRAY))
    assert ids.ravel().tolist() == [7]
    assert geometry.label_size_m == pytest.approx(geometry.size_m * 8 / 6)


@pytest.mark.parametrize("dictionary, marker_id", [("DICT_4X4_50", 0), ("DICT_5X5_100", 42),
                                                   ("DICT_APRILTAG_36h11", 3)])
def test_module_image_is_cv2_arucos_marker_one_pixel_a_module(dictionary, marker_id):
    """The one grid both the camera's texture and the Meshcat drawing are made from is
    OpenCV's marker: scaled up, it is exactly the image cv2.aruco generates at that size,
    and the texture is it with one white module around."""
    geometry = marker_geometry(MarkerParams(dictionary=dictionary, id=marker_id, size_m=0.03),
                               OBJECT_CATALOGUE["disk"])
    cells = geometry.module_image()
    assert cells.shape == (geometry.modules, geometry.modules)
    px = TEXTURE_PX_PER_MODULE
    generated = cv2.aruco.generateImageMarker(aruco_dictionary(dictionary), marker_id,
                                              geometry.modules * px, borderBits=1)
    np.testing.assert_array_equal(np.repeat(np.repeat(cells, px, 0), px, 1), generated)
    texture = geometry.label_texture_rgb()[:, :, 0]
    np.testing.assert_array_equal(texture[px:-px, px:-px], generated)


@pytest.mark.parametrize("name", list(OBJECT_CATALOGUE))
def test_automatic_marker_size_fits_every_catalogue_object(name):
    thin_object = OBJECT_CATALOGUE[name]
    geometry = marker_geometry(MarkerParams(), thin_object)
    assert label_fits(thin_object, geometry)
    assert 0.005 < geometry.size_m <= 0.040


def test_marker_visibility_is_the_whole_square_in_the_image():
    """The default camera, 0.40 m up with a 45 degree vertical field of view, sees
    +-0.165 m along O's y at the marker's height: the 40 mm marker on the disk is seen with
    its COM at the contact and 0.14 m out, not at 0.15 m (a corner outside the image), nor
    at 0.3 m."""
    scenario = load_scenario()
    disk = OBJECT_CATALOGUE["disk"]
    visible = marker_visibility(overhead_camera_model(scenario.camera),
                                marker_geometry(scenario.camera.marker, disk),
                                marker_plane_height_m(disk))
    assert visible(0.0, 0.0, 0.0) and visible(0.0, 0.14, 0.0)
    assert not visible(0.0, 0.15, 0.0) and not visible(0.3, 0.0, 1.0)


def test_calibration_file_round_trips(tmp_path):
    model = overhead_camera_model(load_scenario().camera)
    path = str(tmp_path / "camera.yaml")
    write_calibration(path, model)
    read = read_calibration(path)
    assert (read.width_px, read.height_px) == (640, 480)
    assert read.camera_matrix == pytest.approx(model.camera_matrix)
    assert read.distortion == pytest.approx(model.distortion)
    assert read.X_OC.GetAsMatrix4() == pytest.approx(model.X_OC.GetAsMatrix4())


def test_bad_calibration_file_names_the_field(tmp_path):
    with pytest.raises(InputError, match="camera.calibration_file"):
        read_calibration(str(tmp_path / "missing.yaml"))
    bad = tmp_path / "bad.yaml"
    bad.write_text("%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n")
    with pytest.raises(InputError, match="camera_matrix"):
        read_calibration(str(bad))
