"""The overhead camera's geometry: pinhole intrinsics, lens distortion and the pose X_OC of
the camera frame C in frame O, with OpenCV calibration files (cv2.FileStorage YAML, the
lab's format) for the estimator.

C follows both OpenCV's and Drake's camera convention: +x right, +y down, +z out of the
lens. Pixel centres are at integer coordinates (Drake's principal point of a W x H image
is ((W - 1) / 2, (H - 1) / 2), the same as OpenCV's).

A calibration file holds the usual output of cv2.calibrateCamera (``image_width``,
``image_height``, ``camera_matrix`` 3x3, ``distortion_coefficients``) plus the extrinsic
``X_OC``, a 4x4 homogeneous transform [m] of the camera in O (e.g. from solvePnP on a
target placed at the contact).
"""

from __future__ import annotations

import dataclasses as dc
import functools
import math
import os

import cv2
import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from vfm_drake.errors import InputError


@dc.dataclass(frozen=True)
class CameraModel:
    """A calibrated camera.

    Attributes:
        width_px, height_px: image size [px].
        camera_matrix: 3x3 intrinsics K [px].
        distortion: OpenCV distortion coefficients (k1, k2, p1, p2[, k3 ...]).
        X_OC: pose of the camera frame C in O [m].
    """

    width_px: int
    height_px: int
    camera_matrix: np.ndarray
    distortion: np.ndarray
    X_OC: RigidTransform

    @property
    def fov_y_rad(self) -> float:
        """Vertical field of view [rad]."""
        return 2.0 * math.atan2(self.height_px / 2.0, self.camera_matrix[1, 1])

    @functools.cached_property
    def X_CO(self) -> RigidTransform:
        """The inverse of X_OC: O's pose in C (computed once)."""
        return self.X_OC.inverse()

    def project_O(self, p_O: np.ndarray) -> np.ndarray:
        """Pixel coordinates (N, 2) of points p_O (N, 3) [m] given in O."""
        X_CO = self.X_CO
        p_C = (X_CO.rotation().matrix() @ np.asarray(p_O, float).T).T + X_CO.translation()
        pixels, _ = cv2.projectPoints(p_C.reshape(-1, 1, 3), np.zeros(3), np.zeros(3),
                                      self.camera_matrix, self.distortion)
        return pixels.reshape(-1, 2)

    def sees_O(self, p_O: np.ndarray) -> bool:
        """Whether all points p_O (N, 3) [m] are in front of the lens and inside the image."""
        X_CO = self.X_CO
        z_C = (X_CO.rotation().matrix() @ np.asarray(p_O, float).T)[2] + X_CO.translation()[2]
        if np.any(z_C <= 0.0):
            return False
        uv = self.project_O(p_O)
        return bool(np.all((uv[:, 0] >= -0.5) & (uv[:, 0] <= self.width_px - 0.5)
                           & (uv[:, 1] >= -0.5) & (uv[:, 1] <= self.height_px - 0.5)))

    def view_disc_O(self, z_m: float) -> tuple[float, float, float]:
        """A disc (x [m], y [m], radius [m]) of the plane z = ``z_m`` of O that the image
        shows whole: the image's outline back-projected onto the plane is a convex
        quadrilateral (a pinhole maps lines to lines); the disc is centred on its vertices'
        mean and touches its nearest edge, shrunk by 1e-9 relative for rounding. Radius 0
        where that does not hold: a lens with distortion, or a plane not wholly in front
        of the lens."""
        if np.any(np.asarray(self.distortion) != 0.0):
            return 0.0, 0.0, 0.0
        w, h = self.width_px - 0.5, self.height_px - 0.5
        pixels = np.array([[-0.5, -0.5, 1.0], [w, -0.5, 1.0], [w, h, 1.0], [-0.5, h, 1.0]])
        rays_O = self.X_OC.rotation().matrix() @ np.linalg.solve(self.camera_matrix,
                                                                 pixels.T)
        origin = self.X_OC.translation()
        reach = (z_m - origin[2]) / rays_O[2]
        if np.any(reach <= 0.0):
            return 0.0, 0.0, 0.0
        quad = origin[:2, None] + reach * rays_O[:2]  # (2, 4) vertices in order
        centre = quad.mean(axis=1)
        edges = np.roll(quad, -1, axis=1) - quad
        normals = np.array([edges[1], -edges[0]]) / np.hypot(*edges)
        distances = np.abs(np.sum(normals * (centre[:, None] - quad), axis=0))
        return float(centre[0]), float(centre[1]), float(distances.min() * (1.0 - 1e-9))


def overhead_camera_model(camera_params) -> CameraModel:
    """The simulated camera of a scenario's ``camera`` (vfm_drake.config.CameraParams):
    an ideal pinhole (no distortion) at ``position_m`` in O looking straight down (-z of O),
    image x along O's x, image y along O's -y."""
    w, h = camera_params.width_px, camera_params.height_px
    f = (h / 2.0) / math.tan(math.radians(camera_params.vertical_fov_deg) / 2.0)
    K = np.array([[f, 0.0, (w - 1) / 2.0], [0.0, f, (h - 1) / 2.0], [0.0, 0.0, 1.0]])
    R_OC = RotationMatrix.MakeXRotation(math.pi)
    return CameraModel(w, h, K, np.zeros(5),
                       RigidTransform(R_OC, np.asarray(camera_params.position_m, float)))


def write_calibration(path: str, model: CameraModel) -> None:
    """Writes ``model`` as an OpenCV calibration YAML with the extrinsic X_OC."""
    fs = cv2.FileStorage(path, cv2.FILE_STORAGE_WRITE)
    try:
        fs.write("image_width", int(model.width_px))
        fs.write("image_height", int(model.height_px))
        fs.write("camera_matrix", np.asarray(model.camera_matrix, float))
        fs.write("distortion_coefficients", np.asarray(model.distortion, float).reshape(1, -1))
        fs.write("X_OC", model.X_OC.GetAsMatrix4())
    finally:
        fs.release()


def read_calibration(path: str, field: str = "camera.calibration_file") -> CameraModel:
    """Reads an OpenCV calibration YAML (see the module docstring); raises InputError
    naming ``field`` when the file is missing or a node is absent or malformed."""
    if not os.path.isfile(path):
        raise InputError(f"{field} = {path!r} is not allowed: must be an existing OpenCV "
                         "calibration YAML file")
    try:
        fs = cv2.FileStorage(path, cv2.FILE_STORAGE_READ)
    except cv2.error as e:
        raise InputError(f"{field} = {path!r}: not an OpenCV FileStorage file "
                         f"({' '.join(str(e).split())[:120]})") from None
    try:
        def node(name, shape):
            value = fs.getNode(name)
            if value.empty():
                raise InputError(f"{field} = {path!r}: node '{name}' is missing")
            if shape is None:
                return int(value.real())
            mat = value.mat()
            if mat is None or (shape != "row" and mat.shape != shape):
                raise InputError(f"{field} = {path!r}: node '{name}' must be a "
                                 f"{'x'.join(map(str, shape)) if shape != 'row' else 'row'}"
                                 " matrix")
            return np.asarray(mat, float)

        width, height = node("image_width", None), node("image_height", None)
        K = node("camera_matrix", (3, 3))
        dist = node("distortion_coefficients", "row").reshape(-1)
        X = node("X_OC", (4, 4))
    finally:
        fs.release()
    if width < 1 or height < 1:
        raise InputError(f"{field} = {path!r}: image_width and image_height must be >= 1")
    if dist.size not in (4, 5, 8, 12, 14):
        raise InputError(f"{field} = {path!r}: distortion_coefficients must have 4, 5, 8, "
                         "12 or 14 entries")
    R = X[:3, :3]
    if not np.allclose(R.T @ R, np.eye(3), atol=1e-6) or np.linalg.det(R) < 0:
        raise InputError(f"{field} = {path!r}: X_OC's rotation block is not a rotation")
    return CameraModel(width, height, K, dist,
                       RigidTransform(RotationMatrix(R), X[:3, 3]))
