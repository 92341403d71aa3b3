"""SpriteRenderer: the overhead camera's clean frame composed from two renderings made
once, instead of a RenderEngineVtk rendering per frame (25 ms at 640x480 on this
machine's software OpenGL; the composition about 2 ms).

What the camera sees changes only by the object's planar motion: the background and the
finger stand still, and the object is a thin prism whose top face carries the marker. So
the scene is rendered twice at construction by the same RenderEngineVtk and the same
scene (camera_scene.register_scene): the background with the object out of view, and the
object alone from straight above its COM at O (psi = 0), wide enough to hold all of it.
Each frame then warps that sprite by the homography of the marker's plane from the
reference pose to the exposed one and lays it over the background.

For the marker's plane the homography is exact (a pinhole maps a plane to the image by a
homography, whatever the camera's pose); the object's top face lies 0.1 mm lower (the
label's thickness: under 0.05 px of parallax at the default camera) and its 2 mm side
walls, seen only off the optical axis, are drawn as seen from above the COM (under a pixel
at the image's edge). The sprite is rendered finer than the image and each image pixel
averages its area (SUPERSAMPLE), so the marker's edges are smoother than a direct
rendering's point samples (tests/test_sprite_renderer.py compares the frames and the
estimates). Lens distortion is not rendered by either renderer.
"""

from __future__ import annotations

import math

import cv2
import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import (
    ClippingRange,
    ColorRenderCamera,
    FramePoseVector,
    MakeRenderEngineVtk,
    RenderCameraCore,
    RenderEngineVtkParams,
    SceneGraph,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import LeafSystem
from pydrake.systems.sensors import ImageRgba8U

from vfm_drake.perception.camera_model import CameraModel
from vfm_drake.perception.marker import marker_plane_height_m
from vfm_drake.systems.camera_scene import OBJECT_LABELS, register_scene, render_camera_info

RENDERER_NAME = "vfm_sprite_vtk"
# Where the object is put to render the background without it [m]: far below the
# background plane.
_OUT_OF_VIEW_M = -10.0
# Margin around the object's outline in the sprite [sprite px], and the sprite's
# resolution against the image's: rendered 4x finer and box-filtered over 4x4 sprite
# pixels before the bilinear warp, each image pixel averages its own area, as a sensor's
# does (RenderEngineVtk point-samples pixel centres: aliased edges). On undegraded frames
# of the disk the estimate's mean COM error is 0.22 mm against 0.34 mm rendered directly;
# with the default degradation 0.60 against 0.70 mm, the orientation's mean 0.34 against
# 0.35 deg (vfm-drake perception-check --frames 500; 0.24 and 0.61 mm before the box
# filter's half-pixel shift was undone: _box_filter_unshift).
_MARGIN_PX = 8
SUPERSAMPLE = 4
# The largest sprite side [px]: a 4096^2 RGBA sprite is 64 MB. A camera that would need a
# larger one even at the image's resolution (the object over 4096 px across: a narrow
# view) cannot use a sprite (sprite_fits).
MAX_SPRITE_PX = 4096


def _sprite_half_width_px(thin_object, camera_model: CameraModel, scale: float) -> int:
    """Half the side of the square sprite holding the whole object from straight above
    its COM at the camera's height, at ``scale`` times the image's resolution [px]."""
    K = camera_model.camera_matrix
    z = marker_plane_height_m(thin_object)
    reach = float(np.max(np.hypot(*np.asarray(thin_object.outline_B, float).T)))
    depth = camera_model.X_OC.translation()[2] - z
    return int(math.ceil(scale * max(K[0, 0], K[1, 1]) * reach / depth)) + _MARGIN_PX


def sprite_fits(thin_object, camera_model: CameraModel) -> bool:
    """Whether a sprite of ``thin_object`` at the image's resolution fits MAX_SPRITE_PX
    (and the camera is above the object)."""
    if camera_model.X_OC.translation()[2] <= marker_plane_height_m(thin_object):
        return False
    return 2 * _sprite_half_width_px(thin_object, camera_model, 1.0) + 1 <= MAX_SPRITE_PX


def _box_filter_unshift(box_px: int) -> np.ndarray:
    """The 3x3 translation of sprite pixels that undoes cv2.blur's shift by a
    ``box_px``-wide box: its default anchor (box_px // 2) averages pixels i - box_px // 2
    .. i - box_px // 2 + box_px - 1 into pixel i, centred on i - (box_px // 2 -
    (box_px - 1) / 2), so the filtered sprite's content sits half a sprite pixel further
    along both axes when box_px is even (none when odd)."""
    shift = box_px // 2 - (box_px - 1) / 2.0
    return np.array([[1.0, 0.0, -shift], [0.0, 1.0, -shift], [0.0, 0.0, 1.0]])


def plane_to_image(camera_matrix: np.ndarray, X_CO: RigidTransform, z_m: float):
    """The 3x3 homography from points (x, y, 1) [m] of the plane z = ``z_m`` of O to
    homogeneous pixel coordinates (OpenCV's convention) of a pinhole with intrinsics
    ``camera_matrix`` at X_OC = ``X_CO``^-1."""
    R, p = X_CO.rotation().matrix(), X_CO.translation()
    return camera_matrix @ np.column_stack([R[:, 0], R[:, 1], R[:, 2] * z_m + p])


def planar_pose(x: float, y: float, psi: float) -> np.ndarray:
    """The 3x3 homogeneous transform of the plane: a turn by psi then (x, y) [m]."""
    c, s = math.cos(psi), math.sin(psi)
    return np.array([[c, -s, x], [s, c, y], [0.0, 0.0, 1.0]])


class _SceneRenderer:
    """The scene in a SceneGraph of its own, rendered on demand (at construction only)."""

    def __init__(self, thin_object, marker, finger_radius_m: float, texture_directory: str):
        self._scene_graph = SceneGraph()
        self._scene_graph.AddRenderer(RENDERER_NAME,
                                      MakeRenderEngineVtk(RenderEngineVtkParams(backend="EGL")))
        source_id = self._scene_graph.RegisterSource("sprite_scene")
        self._frame_id = register_scene(self._scene_graph, source_id, thin_object, marker,
                                        finger_radius_m, texture_directory)
        self._context = self._scene_graph.CreateDefaultContext()
        self._pose_port = self._scene_graph.get_source_pose_port(source_id)

    def render(self, X_OB: RigidTransform, K: np.ndarray, size: tuple[int, int],
               X_OC: RigidTransform):
        """(RGBA (H, W, 4), object mask (H, W) bool) with the object at X_OB, seen by a
        pinhole of OpenCV intrinsics K and ``size`` (W, H) at X_OC."""
        poses = FramePoseVector()
        poses.set_value(self._frame_id, X_OB)
        self._pose_port.FixValue(self._context, poses)
        core = RenderCameraCore(RENDERER_NAME, render_camera_info(K, *size),
                                ClippingRange(0.01, 50.0), RigidTransform())
        query = self._scene_graph.get_query_output_port().Eval(self._context)
        world = self._scene_graph.world_frame_id()
        camera = ColorRenderCamera(core, False)
        color = query.RenderColorImage(camera, world, X_OC)
        labels = query.RenderLabelImage(camera, world, X_OC).data[:, :, 0]
        return color.data.copy(), np.isin(labels, OBJECT_LABELS)


class SpriteRenderer(LeafSystem):
    """The clean (undegraded) frame of the overhead camera, composed from a background and
    an object sprite rendered once (module docstring).

    .. pydrake_system::

        name: SpriteRenderer
        input_ports:
        - exposed_pose
        output_ports:
        - rendered_image

    - ``exposed_pose`` (3): the object's (x [m], y [m], psi [rad]) in O at the exposure
      (ObjectPoseSource's ``exposed_pose``).
    - ``rendered_image`` (ImageRgba8U): ``camera_model``'s size, computed when evaluated
      and cached until the pose changes.
    """

    def __init__(self, *, thin_object, marker, camera_model: CameraModel,
                 finger_radius_m: float, texture_directory: str):
        LeafSystem.__init__(self)
        scene = _SceneRenderer(thin_object, marker, finger_radius_m, texture_directory)
        size = (camera_model.width_px, camera_model.height_px)
        K = np.asarray(camera_model.camera_matrix, float)
        self._background, _ = scene.render(RigidTransform([0.0, 0.0, _OUT_OF_VIEW_M]), K, size,
                                           camera_model.X_OC)
        # The sprite: from straight above O at the camera's height, the object at X_OB = I,
        # as fine as SUPERSAMPLE or MAX_SPRITE_PX allow.
        if not sprite_fits(thin_object, camera_model):
            raise ValueError(f"SpriteRenderer: the {thin_object.name} spans more than "
                             f"{MAX_SPRITE_PX} px of this camera's image (sprite_fits)")
        z = marker_plane_height_m(thin_object)
        height = camera_model.X_OC.translation()[2]
        scale = SUPERSAMPLE
        while 2 * _sprite_half_width_px(thin_object, camera_model, scale) + 1 > MAX_SPRITE_PX:
            scale -= 1
        half = _sprite_half_width_px(thin_object, camera_model, scale)
        K_sprite = np.array([[scale * K[0, 0], 0.0, half],
                             [0.0, scale * K[1, 1], half], [0.0, 0.0, 1.0]])
        X_OS = RigidTransform(RotationMatrix.MakeXRotation(math.pi), [0.0, 0.0, height])
        sprite, mask = scene.render(RigidTransform(), K_sprite, (2 * half + 1, 2 * half + 1),
                                    X_OS)
        sprite[:, :, 3] = np.where(mask, 255, 0)
        self._sprite = cv2.blur(sprite, (scale, scale)) if scale > 1 else sprite
        self._to_image = plane_to_image(K, camera_model.X_CO, z)
        self._from_sprite = (np.linalg.inv(plane_to_image(K_sprite, X_OS.inverse(), z))
                             @ _box_filter_unshift(scale))
        self._pose_port = self.DeclareVectorInputPort("exposed_pose", 3)
        self.DeclareAbstractOutputPort(
            "rendered_image", lambda: AbstractValue.Make(ImageRgba8U(*size)),
            self._calc_image, prerequisites_of_calc={self._pose_port.ticket()})

    def compose(self, x: float, y: float, psi: float) -> np.ndarray:
        """The frame (H, W, 4) uint8 with the object's COM at (x, y) [m] turned by psi."""
        H = self._to_image @ planar_pose(x, y, psi) @ self._from_sprite
        h, w = self._background.shape[:2]
        warped = cv2.warpPerspective(self._sprite, H, (w, h), flags=cv2.INTER_LINEAR,
                                     borderMode=cv2.BORDER_CONSTANT, borderValue=0)
        _, mask = cv2.threshold(warped[:, :, 3], 127, 255, cv2.THRESH_BINARY)
        frame = self._background.copy()
        cv2.copyTo(warped, mask, frame)
        frame[:, :, 3] = 255
        return frame

    def _calc_image(self, context, output):
        output.get_mutable_value().mutable_data[:] = self.compose(
            *self._pose_port.Eval(context).tolist())
