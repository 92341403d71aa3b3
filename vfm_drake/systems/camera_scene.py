"""What the overhead camera sees, registered in a SceneGraph: the object, the marker label
on its top face, the VFM finger and a plain background.

Frame O is SceneGraph's world frame. The VFM touches the object's underside at O, so the
object occupies 0 <= z <= thickness in O and the finger (a cylinder of the contact's
finger radius) stands below it; the camera looks down on the object's top face, where the
label lies. The background is a matte plane 50 mm below the object.

The object is its outline extruded to its thickness (vfm_drake.physics.thin_object's
prism_mesh, the Meshcat drawing's too): a Convex shape from an .obj built in memory, which
renders exactly the polygon the dynamics uses for any outline, custom ones too. The label
is a thin Box whose top face carries the printed marker as its diffuse map (RenderEngineVtk
maps the whole texture onto each face of a Box, upright when seen from +z with the
texture's top towards the box's +y).
"""

from __future__ import annotations

import os

import cv2
from pydrake.common import MemoryFile
from pydrake.geometry import (
    Box,
    Convex,
    Cylinder,
    GeometryFrame,
    GeometryInstance,
    InMemoryMesh,
    MeshSource,
    PerceptionProperties,
    RenderLabel,
    Rgba,
)
from pydrake.math import RigidTransform
from pydrake.systems.sensors import CameraInfo

from vfm_drake.perception.marker import LABEL_THICKNESS_M
from vfm_drake.physics.thin_object import prism_mesh

# How far the finger reaches below the object [m], and the background's depth [m].
FINGER_LENGTH_M = 0.04
BACKGROUND_DEPTH_M = 0.05
# Colours (linear RGBA): a light object (white PLA, card, steel ruler and phone alike look
# bright under the ring light), a dark grey finger and a dark blue-grey background.
OBJECT_RGBA = Rgba(0.85, 0.85, 0.82, 1.0)
FINGER_RGBA = Rgba(0.25, 0.25, 0.25, 1.0)
BACKGROUND_RGBA = Rgba(0.15, 0.18, 0.22, 1.0)
# RenderEngineVtk draws a point at pixel (cx_drake - 0.5, cy_drake - 0.5) in OpenCV's
# convention (pixel centres at integers): measured, a rendered marker's detected corners sit
# half a pixel up and left of where the same CameraInfo projects them with cv2. So Drake's
# principal point is OpenCV's plus half a pixel, and the estimator's calibration of the
# simulated camera is exact (tests/test_perception_rendered.py checks the bias).
RENDER_PIXEL_OFFSET_PX = 0.5
# Render labels: the object's body and its marker label (the object as the camera sees
# it), the finger, the background.
OBJECT_LABELS = (1, 2)
_FINGER_LABEL, _BACKGROUND_LABEL = 3, 4


def render_camera_info(camera_matrix, width_px: int, height_px: int) -> CameraInfo:
    """Drake's CameraInfo that renders as OpenCV's pinhole ``camera_matrix`` [px] sees."""
    K = camera_matrix
    return CameraInfo(width_px, height_px, K[0, 0], K[1, 1], K[0, 2] + RENDER_PIXEL_OFFSET_PX,
                      K[1, 2] + RENDER_PIXEL_OFFSET_PX)


def extruded_polygon_obj(thin_object) -> str:
    """Wavefront OBJ text of the object's outline extruded to its thickness
    (vfm_drake.physics.thin_object.prism_mesh: outward-facing triangles)."""
    vertices, triangles = prism_mesh(thin_object.outline_B, thin_object.thickness_m)
    lines = [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in triangles]
    return "\n".join(lines) + "\n"


def _perception(rgba: Rgba, label: int, texture: str | None = None) -> PerceptionProperties:
    props = PerceptionProperties()
    props.AddProperty("phong", "diffuse", rgba)
    if texture is not None:
        props.AddProperty("phong", "diffuse_map", texture)
    props.AddProperty("label", "id", RenderLabel(label))
    return props


def register_scene(scene_graph, source_id, thin_object, marker, finger_radius_m: float,
                   texture_directory: str):
    """Registers the scene with ``source_id``; returns the object's frame id (its pose is
    X_OB with B's origin at the COM in the object's underside plane). The marker texture is
    written as a PNG into ``texture_directory``, which must outlive the scene graph."""
    frame_id = scene_graph.RegisterFrame(source_id, GeometryFrame("object"))
    mesh = InMemoryMesh()
    mesh.mesh_file = MemoryFile(extruded_polygon_obj(thin_object), ".obj",
                                f"{thin_object.name}.obj")
    body = scene_graph.RegisterGeometry(source_id, frame_id, GeometryInstance(
        RigidTransform(), Convex(MeshSource(mesh)), "object_body"))
    scene_graph.AssignRole(source_id, body, _perception(OBJECT_RGBA, OBJECT_LABELS[0]))

    texture = os.path.join(texture_directory, f"aruco_{marker.marker_id}.png")
    cv2.imwrite(texture, cv2.cvtColor(marker.label_texture_rgb(), cv2.COLOR_RGB2BGR))
    X_BL = marker.X_BM.multiply(RigidTransform(
        [0.0, 0.0, thin_object.thickness_m + LABEL_THICKNESS_M / 2.0]))
    side = marker.label_size_m
    label = scene_graph.RegisterGeometry(source_id, frame_id, GeometryInstance(
        X_BL, Box(side, side, LABEL_THICKNESS_M), "marker_label"))
    scene_graph.AssignRole(source_id, label, _perception(Rgba(1, 1, 1, 1), OBJECT_LABELS[1],
                                                        texture))

    finger = scene_graph.RegisterAnchoredGeometry(source_id, GeometryInstance(
        RigidTransform([0.0, 0.0, -FINGER_LENGTH_M / 2.0 - 1e-4]),
        Cylinder(finger_radius_m, FINGER_LENGTH_M), "vfm_finger"))
    scene_graph.AssignRole(source_id, finger, _perception(FINGER_RGBA, _FINGER_LABEL))
    background = scene_graph.RegisterAnchoredGeometry(source_id, GeometryInstance(
        RigidTransform([0.0, 0.0, -BACKGROUND_DEPTH_M]), Box(2.0, 2.0, 0.001),
        "background"))
    scene_graph.AssignRole(source_id, background, _perception(BACKGROUND_RGBA,
                                                             _BACKGROUND_LABEL))
    return frame_id
