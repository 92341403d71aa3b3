"""From one camera frame to the object's (r, phi, psi) in O: detect the configured ArUco
id (cv2.aruco.ArucoDetector with corner refinement), solve its pose X_CM with
cv2.solvePnP(SOLVEPNP_IPPE_SQUARE) (OpenCV 5 has no estimatePoseSingleMarkers), then
X_OB = X_OC X_CM X_MB and the COM's polar coordinates; and the other way, whether the
camera sees the whole marker at a given pose (marker_visibility).

The marker lies on the object's top face, ``marker_height_m`` above O's plane; B's origin is
the COM in O's plane, so the offset X_MB undoes both the printed offset X_BM and that
height. Only the in-plane part of X_OB is kept: x, y of the COM and the rotation about O's
z (psi, from the rotated x axis projected onto the plane).
"""

from __future__ import annotations

import dataclasses as dc
import math

import cv2
import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from vfm_drake.perception.camera_model import CameraModel
from vfm_drake.perception.marker import MarkerGeometry, aruco_dictionary

# The marker is found in a median-filtered (3 x 3 px) copy of the grey frame, so that sensor
# noise does not break the adaptive threshold into speckle contours (docs/design.md,
# "Perception"). The median rounds the square's corners, so "subpix" refines them with
# cv2.cornerSubPix in the unfiltered frame; "apriltag" is cv2.aruco's refinement in the
# filtered frame. The cornerSubPix half-window is 0.4 of a module in the image, clipped to
# 2-5 px, so that it never reaches the marker's inner bit corners.
DENOISE_KERNEL_PX = 3
SUBPIX_WINDOW_PER_MODULE = 0.4
SUBPIX_HALF_WINDOW_PX = (2, 5)
SUBPIX_CRITERIA = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 30, 0.01)

CORNER_REFINEMENT = {"subpix": cv2.aruco.CORNER_REFINE_NONE,
                     "apriltag": cv2.aruco.CORNER_REFINE_APRILTAG}


@dc.dataclass(frozen=True)
class MarkerMeasurement:
    """One frame's estimate: r [m], phi [rad], psi [rad] of the COM in O, the marker
    pose X_OM, and its four detected corners [px]."""

    r_m: float
    phi_rad: float
    psi_rad: float
    X_OM: RigidTransform
    corners_px: np.ndarray

    @property
    def state(self) -> np.ndarray:
        """(r, phi, psi)."""
        return np.array([self.r_m, self.phi_rad, self.psi_rad])


class MarkerPoseSolver:
    """Detects one marker id and turns it into the object's planar state in O.

    Args:
        camera: the estimator's calibration (intrinsics, distortion, X_OC).
        marker: the printed marker (dictionary, id, size, X_BM).
        marker_height_m: height of the marker's face above O's plane [m].
        corner_refinement: "subpix" or "apriltag".
    """

    def __init__(self, *, camera: CameraModel, marker: MarkerGeometry,
                 marker_height_m: float, corner_refinement: str = "subpix"):
        self._camera = camera
        self._marker = marker
        params = cv2.aruco.DetectorParameters()
        params.cornerRefinementMethod = CORNER_REFINEMENT[corner_refinement]
        self._detector = cv2.aruco.ArucoDetector(aruco_dictionary(marker.dictionary_name),
                                                 params)
        self._subpix = corner_refinement == "subpix"
        self._corners_M = marker.corners_M()
        X_BM_lifted = RigidTransform([0.0, 0.0, marker_height_m]).multiply(marker.X_BM)
        self._X_MB = X_BM_lifted.inverse()

    @property
    def expected_shape(self) -> tuple[int, int, int]:
        """(height, width, 4): the RGBA frame size the calibration is for."""
        return (self._camera.height_px, self._camera.width_px, 4)

    def measure(self, rgba: np.ndarray) -> MarkerMeasurement | None:
        """The estimate from an (H, W, 4) uint8 RGBA frame, or None when the frame is not
        the calibrated size or type, or the configured marker is not found (or found more
        than once), or its pose cannot be solved."""
        if (not isinstance(rgba, np.ndarray) or rgba.dtype != np.uint8
                or rgba.shape != self.expected_shape):
            return None
        grey = cv2.cvtColor(rgba, cv2.COLOR_RGBA2GRAY)
        corners, ids, _ = self._detector.detectMarkers(cv2.medianBlur(grey, DENOISE_KERNEL_PX))
        if ids is None:
            return None
        hits = [c for c, i in zip(corners, ids.reshape(-1)) if i == self._marker.marker_id]
        if len(hits) != 1:
            return None
        image_points = hits[0].reshape(4, 1, 2).astype(np.float32)
        if self._subpix:
            corners = image_points[:, 0]
            side_px = np.linalg.norm(corners - np.roll(corners, 1, axis=0), axis=1).mean()
            w = int(np.clip(round(SUBPIX_WINDOW_PER_MODULE * side_px / self._marker.modules),
                            *SUBPIX_HALF_WINDOW_PX))
            cv2.cornerSubPix(grey, image_points, (w, w), (-1, -1), SUBPIX_CRITERIA)
        image_points = image_points.reshape(4, 2).astype(np.float64)
        ok, rvec, tvec = cv2.solvePnP(self._corners_M, image_points,
                                      self._camera.camera_matrix, self._camera.distortion,
                                      flags=cv2.SOLVEPNP_IPPE_SQUARE)
        if not ok or not np.all(np.isfinite(tvec)) or tvec[2, 0] <= 0.0:
            return None
        R_CM, _ = cv2.Rodrigues(rvec)
        X_CM = RigidTransform(RotationMatrix(R_CM), tvec.reshape(3))
        X_OM = self._camera.X_OC.multiply(X_CM)
        return measurement_from_marker_pose(X_OM, self._X_MB, image_points)


def measurement_from_marker_pose(X_OM: RigidTransform, X_MB: RigidTransform,
                                 corners_px: np.ndarray) -> MarkerMeasurement:
    """(r, phi, psi) of the COM in O from the marker's pose X_OM and the offset X_MB."""
    X_OB = X_OM.multiply(X_MB)
    x, y = X_OB.translation()[:2]
    axis = X_OB.rotation().matrix()[:, 0]
    return MarkerMeasurement(math.hypot(x, y), math.atan2(y, x),
                             math.atan2(axis[1], axis[0]), X_OM, corners_px)


def marker_visibility(camera_model: CameraModel, marker: MarkerGeometry,
                      marker_height_m: float):
    """A function (x [m], y [m], psi [rad]) -> whether all four corners of the marker's
    black square, on an object with its COM at (x, y) in O turned by psi, are in the
    image. A COM whose every possible corner lies in the camera's view disc at the
    marker's height (CameraModel.view_disc_O) is seen without projecting (about 1 us
    instead of 30-65): that disc of COMs, (centre x [m], centre y [m], radius [m]) in O,
    is the function's ``safe_disc`` (a COM strictly inside it is visible)."""
    corners_B = np.array([marker.X_BM.multiply(p) for p in marker.corners_M()])
    corners_B[:, 2] = marker_height_m
    reach = float(np.max(np.hypot(corners_B[:, 0], corners_B[:, 1])))
    centre_x, centre_y, radius = camera_model.view_disc_O(marker_height_m)
    safe_radius = radius - reach

    def visible(x, y, psi):
        if math.hypot(x - centre_x, y - centre_y) < safe_radius:
            return True
        c, s = math.cos(psi), math.sin(psi)
        p_O = corners_B.copy()
        p_O[:, 0] = x + c * corners_B[:, 0] - s * corners_B[:, 1]
        p_O[:, 1] = y + s * corners_B[:, 0] + c * corners_B[:, 1]
        return camera_model.sees_O(p_O)

    visible.safe_disc = (centre_x, centre_y, safe_radius)
    return visible
