"""The printed ArUco marker on the object's top face.

The marker's frame M is at the centre of its black square, x to the right and y up in the
printed image (cv2.aruco.generateImageMarker), z out of the face towards the camera. It sits
at ``offset_m`` in the object's body frame B (origin at the COM, in the object's plane),
turned by ``yaw_deg`` about B's z. ``size_m`` is the side of the black square, the length
solvePnP needs; the printed label adds a white quiet zone of one module on every side, so
the marker is found on dark objects too.
"""

from __future__ import annotations

import dataclasses as dc
import math

import cv2
import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

# Thickness of the printed label on the object's top face [m]: a sticker.
LABEL_THICKNESS_M = 1e-4
# Largest marker the automatic size picks [m]: 40 mm prints clearly on every catalogue
# object but the ruler, and is about 60 px wide in the default 640x480 view.
AUTO_MARKER_MAX_M = 0.040
# Texture resolution [px per module] of the printed label.
TEXTURE_PX_PER_MODULE = 16


def aruco_dictionary(name: str):
    """The predefined cv2.aruco dictionary called ``name`` (e.g. 'DICT_4X4_50')."""
    return cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, name))


def dictionary_names() -> list[str]:
    """The predefined ArUco dictionaries OpenCV knows."""
    return sorted(n for n in dir(cv2.aruco) if n.startswith("DICT_")
                  and isinstance(getattr(cv2.aruco, n), int))


@dc.dataclass(frozen=True)
class MarkerGeometry:
    """A marker as printed on an object.

    Attributes:
        dictionary_name: cv2.aruco predefined dictionary.
        marker_id: the id printed (the only one the estimator uses).
        size_m: side of the black square [m].
        X_BM: pose of the marker frame M in the body frame B, in the object's plane [m].
        modules: modules across the black square (dictionary bits + 2 border modules).
    """

    dictionary_name: str
    marker_id: int
    size_m: float
    X_BM: RigidTransform
    modules: int

    @property
    def label_size_m(self) -> float:
        """Side of the printed label, black square plus white margin [m]."""
        return self.size_m * (self.modules + 2) / self.modules

    def corners_M(self) -> np.ndarray:
        """The black square's corners (4, 3) [m] in M, in cv2.aruco's detection order
        (top-left, top-right, bottom-right, bottom-left of the printed image), as
        SOLVEPNP_IPPE_SQUARE wants them."""
        s = self.size_m / 2.0
        return np.array([[-s, s, 0.0], [s, s, 0.0], [s, -s, 0.0], [-s, -s, 0.0]])

    def label_corners_B(self) -> np.ndarray:
        """The label's corners (4, 2) [m] in B, in the object's plane."""
        s = self.label_size_m / 2.0
        p_M = np.array([[-s, s, 0.0], [s, s, 0.0], [s, -s, 0.0], [-s, -s, 0.0]])
        return np.array([self.X_BM.multiply(p)[:2] for p in p_M])

    def module_image(self) -> np.ndarray:
        """The black square at one pixel per module: (modules, modules) uint8, 0 black and
        255 white, the border and the id's bits, rows running down the printed image
        (M's -y), columns along M's +x."""
        return cv2.aruco.generateImageMarker(aruco_dictionary(self.dictionary_name),
                                             self.marker_id, self.modules, borderBits=1)

    def label_texture_rgb(self) -> np.ndarray:
        """The printed label as an RGB image (uint8), black square and white margin of one
        module, TEXTURE_PX_PER_MODULE pixels per module."""
        px = TEXTURE_PX_PER_MODULE
        marker = np.repeat(np.repeat(self.module_image(), px, axis=0), px, axis=1)
        label = cv2.copyMakeBorder(marker, px, px, px, px, cv2.BORDER_CONSTANT, value=255)
        return cv2.cvtColor(label, cv2.COLOR_GRAY2RGB)


def marker_geometry(marker_params, thin_object) -> MarkerGeometry:
    """The MarkerGeometry of a scenario's ``camera.marker`` on ``thin_object``. Size 0 picks
    the largest black square up to AUTO_MARKER_MAX_M whose label fits on the object's face
    in steps of 5 % (40 mm on the disk, rectangle, card and phone, 13 mm on the 20 mm
    ruler)."""
    dictionary = aruco_dictionary(marker_params.dictionary)
    modules = dictionary.markerSize + 2
    X_BM = RigidTransform(RotationMatrix.MakeZRotation(math.radians(marker_params.yaw_deg)),
                          [marker_params.offset_m[0], marker_params.offset_m[1], 0.0])
    if marker_params.size_m > 0.0:
        return MarkerGeometry(marker_params.dictionary, marker_params.id,
                              marker_params.size_m, X_BM, modules)
    size = AUTO_MARKER_MAX_M
    while True:
        geometry = MarkerGeometry(marker_params.dictionary, marker_params.id, size, X_BM,
                                  modules)
        if label_fits(thin_object, geometry) or size < 1e-3:
            return geometry
        size *= 0.95


def label_fits(thin_object, geometry: MarkerGeometry) -> bool:
    """Whether the whole printed label lies on the object's face."""
    return all(thin_object.contains_B(x, y) for x, y in geometry.label_corners_B())


def marker_plane_height_m(thin_object) -> float:
    """Height of the printed marker's face above the object's underside [m]."""
    return thin_object.thickness_m + LABEL_THICKNESS_M
