"""VfmMeshcatVisualizer: the station drawn on Drake's Meshcat from its pose signal.

A system that reads a pose vector and calls SetObject/SetTransform from its publish events,
not SceneGraph with MeshcatVisualizer: neither station has a SceneGraph holding the
object's pose (the hardware station's only pose is the camera estimate), so one system
draws both the same way, from ``object_state`` in simulation or ``estimated_state`` on
hardware, along with what is not geometry (the vibration arrow, the COM trail, the goal).
It costs nothing between its publish events (30 Hz by default).
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.geometry import Cylinder, Meshcat, MeshcatCone, Rgba, Sphere
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import EventStatus, LeafSystem

from vfm_drake.config import ContactParams, MarkerParams
from vfm_drake.perception.marker import MarkerGeometry, marker_geometry, marker_plane_height_m
from vfm_drake.physics.thin_object import ThinObject, prism_mesh

OBJECT_RGBA = Rgba(0.95, 0.50, 0.10, 1.0)
GOAL_RGBA = Rgba(0.15, 0.75, 0.30, 0.30)
TRAIL_RGBA = Rgba(0.10, 0.20, 0.70, 1.0)
ARROW_RGBA = Rgba(0.85, 0.10, 0.10, 1.0)
PATCH_RGBA = Rgba(0.85, 0.10, 0.10, 1.0)
FINGER_RGBA = Rgba(0.55, 0.55, 0.60, 1.0)
PASSIVE_FINGER_RGBA = Rgba(0.55, 0.55, 0.60, 0.35)
TRAIL_WIDTH_M = 1.0e-3
GOAL_LIFT_M = 1.0e-3
SHAFT_LENGTH_M = 0.030
ARROW_LENGTH_M = 0.030


def marker_mesh(marker: MarkerGeometry, z_m: float
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vertices (3, 4 k^2) [m] in B, triangles and per-vertex colours of the printed
    marker's black square (its border and the id's bits, k modules across, one quad each),
    posed at the marker's X_BM at height ``z_m``, for Meshcat.SetTriangleColorMesh. The
    label's white margin is left out: on the drawn object no detector needs it."""
    cells = marker.module_image()
    k = cells.shape[0]
    step = marker.size_m / k
    rows, cols = np.divmod(np.arange(k * k), k)
    x0 = -marker.size_m / 2 + cols * step
    y0 = marker.size_m / 2 - (rows + 1) * step  # image rows run down M's -y
    x = (x0[:, None] + step * np.array([0, 1, 1, 0])).ravel()
    y = (y0[:, None] + step * np.array([0, 0, 1, 1])).ravel()
    vertices = marker.X_BM.multiply(np.vstack([x, y, np.zeros_like(x)]))
    vertices[2] = z_m
    quad = 4 * np.arange(k * k)
    faces = np.hstack([np.vstack([quad, quad + 1, quad + 2]),
                       np.vstack([quad, quad + 2, quad + 3])]).astype(np.int32)
    shade = np.repeat(np.where(cells.ravel() > 127, 0.95, 0.05), 4)
    return vertices, faces, np.tile(shade, (3, 1))


def ribbon_mesh(points: np.ndarray, width_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and triangles of a flat strip of width ``width_m`` along the polyline
    ``points`` (3, N), in its plane z: a trail that WebGL draws wider than one pixel."""
    p = points.T
    xy = p[:, :2]
    # Tangent at each vertex: the chord between its neighbours (one-sided at the ends).
    tangent = xy[np.minimum(np.arange(len(p)) + 1, len(p) - 1)] - xy[
        np.maximum(np.arange(len(p)) - 1, 0)]
    norm = np.hypot(tangent[:, 0], tangent[:, 1])[:, None]
    tangent = np.where(norm > 0, tangent / np.where(norm > 0, norm, 1.0), [1.0, 0.0])
    side = np.column_stack([-tangent[:, 1], tangent[:, 0], np.zeros(len(p))])
    vertices = np.vstack([p + 0.5 * width_m * side, p - 0.5 * width_m * side]).T
    n = len(p)
    i = np.arange(n - 1)
    faces = np.hstack([np.vstack([i, n + i, i + 1]), np.vstack([i + 1, n + i, n + i + 1])])
    return vertices, faces.astype(np.int32)


def X_OB(r_m: float, phi_rad: float, psi_rad: float) -> RigidTransform:
    """Pose of body frame B in O for polar COM coordinates (r, phi) and orientation psi."""
    return RigidTransform(RotationMatrix.MakeZRotation(psi_rad),
                          [r_m * math.cos(phi_rad), r_m * math.sin(phi_rad), 0.0])


class VfmMeshcatVisualizer(LeafSystem):
    """Draws the object, the two fingers, the vibration direction, the COM trail and the
    goal on Meshcat.

    .. pydrake_system::

        name: VfmMeshcatVisualizer
        input_ports:
        - object_state (or estimated_state)
        - steering_angle (optional)

    - ``object_state`` (6): (r [m], phi [rad], psi [rad], rdot, phidot, psidot) in O, the
      simulation station's ground truth; or, with ``pose_input="estimated_state"``, the
      port ``estimated_state`` (3): (r [m], phi [rad], psi [rad]), the camera estimate of
      the hardware station. Only (r, phi, psi) are drawn.
    - ``steering_angle`` (1), declared when ``draw_steering`` is true: the shaft's absolute
      direction alpha in O [rad] (connect ``steering_angle_measured``); the red arrow at
      the contact points along it, the direction of the in-plane vibration force.

    The scene, under ``/<prefix>`` in Meshcat's world frame (frame O, z normal to the
    object's plane, the VFM below the object and the passive finger above it):

    - ``object``: the outline extruded to its thickness (orange) with the scenario's ArUco
      marker (``marker``, a scenario's camera.marker: dictionary, id, size, offset, yaw;
      the default marker if None) on its upper face; moved to (r, phi, psi) at each
      publish.
    - ``vfm``: the shaft and its contact patch (red disk) at O, turned to alpha, with the
      arrow ``vfm/arrow`` along the vibration direction.
    - ``passive_finger``: the roller ball and its finger above O.
    - ``trail``: the COM's path, a 1 mm ribbon (WebGL draws lines one pixel wide), in
      pieces of ``trail_piece_s`` of simulated time; in a recording each piece appears at
      its time, so a replay draws the trail as it grows (the newest piece, shorter than
      trail_piece_s, shows live only, and only while a browser is connected).
    - ``goal``: the object at the goal pose (r [m], phi [rad], psi [rad]), translucent
      green and lifted 1 mm above the object's plane, when ``goal`` is given.

    The static scene is (re)drawn at initialisation, the pose at each publish every
    ``publish_period_s`` when it changed. Every SetTransform carries the context time, so a
    Meshcat that is recording (Meshcat.StartRecording) records the run for PublishRecording
    and StaticHtml. With ``set_camera``, initialisation also points the browser's camera at
    the scene from above and hides Meshcat's default axes triad (the VFM marks O).

    Like Drake's MeshcatVisualizer, the system keeps its drawing bookkeeping (the trail so
    far, the last pose sent) in itself, not in the Context: it draws one simulation at a
    time, and each Simulator initialisation starts it afresh.
    """

    def __init__(self, meshcat: Meshcat, thin_object: ThinObject, *,
                 contact: ContactParams | None = None, marker: MarkerParams | None = None,
                 goal: tuple[float, float, float] | None = None,
                 pose_input: str = "object_state", draw_steering: bool = True,
                 publish_period_s: float = 1.0 / 30.0, trail_piece_s: float = 0.1,
                 prefix: str = "vfm", set_camera: bool = True):
        LeafSystem.__init__(self)
        if pose_input not in ("object_state", "estimated_state"):
            raise ValueError("pose_input must be object_state or estimated_state")
        self._meshcat = meshcat
        self._object = thin_object
        self._contact = contact if contact is not None else ContactParams()
        self._marker = marker_geometry(marker if marker is not None else MarkerParams(),
                                       thin_object)
        self._goal = None if goal is None else tuple(float(v) for v in goal)
        self._trail_piece_s = trail_piece_s
        self._prefix = "/" + prefix.strip("/")
        self._set_camera = set_camera
        self._pose_port = self.DeclareVectorInputPort(
            pose_input, 6 if pose_input == "object_state" else 3)
        self._steering_port = (self.DeclareVectorInputPort("steering_angle", 1)
                               if draw_steering else None)
        self.DeclareInitializationPublishEvent(self._initialize)
        self.DeclarePeriodicPublishEvent(publish_period_s, 0.0, self._publish)
        self.DeclareForcedPublishEvent(self._publish)
        self._trail_points: list[np.ndarray] = []
        self._trail_times: list[float] = []
        self._trail_piece_start = 0.0
        self._trail_pieces = 0
        self._held: dict = {}  # path -> (pose key, transform, time held since or None)

    def get_pose_input_port(self):
        """The ``object_state`` or ``estimated_state`` input."""
        return self._pose_port

    def get_steering_input_port(self):
        """The ``steering_angle`` input (None when draw_steering is false)."""
        return self._steering_port

    def _path(self, name: str) -> str:
        return f"{self._prefix}/{name}"

    def _initialize(self, context):
        meshcat = self._meshcat
        meshcat.Delete(self._prefix)
        thickness = self._object.thickness_m
        vertices, faces = (a.T for a in prism_mesh(self._object.outline_B, thickness))
        meshcat.SetTriangleMesh(self._path("object/plate"), vertices, faces, OBJECT_RGBA)
        meshcat.SetTriangleColorMesh(self._path("object/marker"), *marker_mesh(
            self._marker, marker_plane_height_m(self._object)))
        if self._goal is not None:
            # A ghost 1 mm above the object's plane, so the two never z-fight where they
            # overlap.
            lifted = vertices + np.array([[0.0], [0.0], [thickness + GOAL_LIFT_M]])
            meshcat.SetTriangleMesh(self._path("goal/plate"), lifted, faces, GOAL_RGBA)
            meshcat.SetTransform(self._path("goal"), X_OB(*self._goal))
        finger = self._contact.finger_radius_m
        meshcat.SetObject(self._path("vfm/shaft"), Cylinder(finger, SHAFT_LENGTH_M),
                          FINGER_RGBA)
        meshcat.SetTransform(self._path("vfm/shaft"),
                             RigidTransform([0, 0, -SHAFT_LENGTH_M / 2 - 2e-4]))
        meshcat.SetObject(self._path("vfm/patch"),
                          Cylinder(self._contact.contact_patch_radius_m, 2e-4), PATCH_RGBA)
        meshcat.SetTransform(self._path("vfm/patch"), RigidTransform([0, 0, -1e-4]))
        ball = 0.5 * finger
        meshcat.SetObject(self._path("passive_finger/ball"), Sphere(ball),
                          PASSIVE_FINGER_RGBA)
        meshcat.SetTransform(self._path("passive_finger/ball"),
                             RigidTransform([0, 0, thickness + ball]))
        meshcat.SetObject(self._path("passive_finger/body"), Cylinder(finger, SHAFT_LENGTH_M),
                          PASSIVE_FINGER_RGBA)
        meshcat.SetTransform(self._path("passive_finger/body"), RigidTransform(
            [0, 0, thickness + 1.5 * ball + SHAFT_LENGTH_M / 2]))
        if self._steering_port is not None:
            self._draw_arrow(thickness)
        if self._set_camera:
            extent = self._object.circumradius_m + self._pose(context)[0]
            if self._goal is not None:
                extent = max(extent, self._object.circumradius_m + self._goal[0])
            meshcat.SetProperty("/Axes", "visible", False)
            meshcat.SetCameraPose(np.array([-0.5, -0.9, 1.5]) * extent, np.zeros(3))
        self._held = {}
        self._trail_points = []
        self._trail_times = []
        self._trail_piece_start = context.get_time()
        self._trail_pieces = 0
        recording = meshcat.get_mutable_recording()
        recording.SetProperty(0, self._path("trail/head"), "visible", False)
        self._publish(context)
        return EventStatus.Succeeded()

    def _draw_arrow(self, thickness: float) -> None:
        """A red arrow along +x of the shaft frame, floating just above the object so the
        camera's view from above shows it."""
        z = thickness + 1e-3
        radius = 1e-3
        body = ARROW_LENGTH_M - 6e-3
        arrow = self._path("vfm/arrow")
        self._meshcat.SetObject(f"{arrow}/body", Cylinder(radius, body), ARROW_RGBA)
        self._meshcat.SetTransform(f"{arrow}/body", RigidTransform(
            RotationMatrix.MakeYRotation(math.pi / 2), [body / 2, 0, z]))
        self._meshcat.SetObject(f"{arrow}/head", MeshcatCone(6e-3, 3e-3, 3e-3), ARROW_RGBA)
        # MeshcatCone's apex is at its origin and it opens along +z: turn it to point +x.
        self._meshcat.SetTransform(f"{arrow}/head", RigidTransform(
            RotationMatrix.MakeYRotation(-math.pi / 2), [ARROW_LENGTH_M, 0, z]))

    def _pose(self, context) -> tuple[float, float, float]:
        r, phi, psi = self._pose_port.Eval(context)[:3]
        return float(r), float(phi), float(psi)

    def _publish(self, context):
        t = context.get_time()
        r, phi, psi = self._pose(context)
        self._move(self._path("object"), (r, phi, psi), X_OB(r, phi, psi), t)
        if self._steering_port is not None:
            alpha = float(self._steering_port.Eval(context)[0])
            self._move(self._path("vfm"), (alpha,),
                       RigidTransform(RotationMatrix.MakeZRotation(alpha)), t)
        self._extend_trail(t, np.array([r * math.cos(phi), r * math.sin(phi),
                                        self._object.thickness_m + 2e-4]))
        return EventStatus.Succeeded()

    def _move(self, path: str, key: tuple, X: RigidTransform, t: float) -> None:
        """SetTransform only when the pose changed (a still object or a held shaft costs
        nothing); a held pose is sent once more, at the last time it held, just before it
        changes, so a recording's interpolation starts where the motion does."""
        held = self._held.get(path)
        if held is not None and held[0] == key:
            self._held[path] = (key, held[1], t)
            return
        if held is not None and held[2] is not None:
            self._meshcat.SetTransform(path, held[1], held[2])
        self._meshcat.SetTransform(path, X, t)
        self._held[path] = (key, X, None)

    def _extend_trail(self, t: float, p: np.ndarray) -> None:
        if self._trail_times and t <= self._trail_times[-1]:
            return  # a forced publish at a time already drawn
        self._trail_points.append(p)
        self._trail_times.append(t)
        if len(self._trail_points) < 2:
            return
        points = np.array(self._trail_points).T
        if t - self._trail_piece_start >= self._trail_piece_s:
            piece = self._path(f"trail/{self._trail_pieces:05d}")
            self._meshcat.SetTriangleMesh(piece, *ribbon_mesh(points, TRAIL_WIDTH_M),
                                          TRAIL_RGBA)
            recording = self._meshcat.get_mutable_recording()
            recording.SetProperty(0, piece, "visible", False)
            recording.SetProperty(recording.frame(self._trail_piece_start), piece, "visible",
                                  True)
            self._trail_pieces += 1
            self._trail_piece_start = t
            self._trail_points = [p]
            self._trail_times = [t]
            self._meshcat.Delete(self._path("trail/head"))
        elif self._meshcat.GetNumActiveConnections() > 0:
            # The newest piece is for live viewers only (a replay hides it): skip it when
            # no browser is watching.
            self._meshcat.SetTriangleMesh(self._path("trail/head"),
                                          *ribbon_mesh(points, TRAIL_WIDTH_M), TRAIL_RGBA)


def add_vfm_visualizer(builder, meshcat: Meshcat, thin_object: ThinObject, *,
                       pose_output_port, steering_output_port=None,
                       contact: ContactParams | None = None,
                       marker: MarkerParams | None = None,
                       goal: tuple[float, float, float] | None = None,
                       publish_period_s: float = 1.0 / 30.0) -> VfmMeshcatVisualizer:
    """Adds a VfmMeshcatVisualizer to ``builder`` and connects it: ``pose_output_port`` is
    the simulation station's ``object_state`` (6) or an estimator's ``estimated_state``
    (3), chosen by its size; ``steering_output_port`` (optional) the station's
    ``steering_angle_measured``; ``contact`` and ``marker`` the scenario's ``contact`` and
    ``camera.marker``."""
    size = pose_output_port.size()
    if size not in (3, 6):
        raise ValueError(f"pose_output_port has size {size}: must be 6 (object_state) or "
                         "3 (estimated_state)")
    visualizer = builder.AddNamedSystem("meshcat_visualizer", VfmMeshcatVisualizer(
        meshcat, thin_object, contact=contact, marker=marker, goal=goal,
        pose_input="object_state" if size == 6 else "estimated_state",
        draw_steering=steering_output_port is not None, publish_period_s=publish_period_s))
    builder.Connect(pose_output_port, visualizer.get_pose_input_port())
    if steering_output_port is not None:
        builder.Connect(steering_output_port, visualizer.get_steering_input_port())
    return visualizer
