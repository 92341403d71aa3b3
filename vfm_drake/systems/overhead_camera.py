"""OverheadCamera: what the 60 Hz camera above the gripper sees (docs/design.md,
"Perception")."""

from __future__ import annotations

import tempfile

from pydrake.geometry import (
    ClippingRange,
    ColorRenderCamera,
    DepthRange,
    DepthRenderCamera,
    MakeRenderEngineVtk,
    RenderCameraCore,
    RenderEngineVtkParams,
    SceneGraph,
)
from pydrake.math import RigidTransform
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.sensors import RgbdSensor

from vfm_drake.perception.camera_model import CameraModel
from vfm_drake.systems.camera_scene import register_scene, render_camera_info
from vfm_drake.systems.image_degradation import ImageDegradation
from vfm_drake.systems.object_pose_source import ObjectPoseSource
from vfm_drake.systems.sprite_renderer import SpriteRenderer, sprite_fits

RENDERER_NAME = "vfm_overhead_vtk"
RENDERERS = ("sprite", "vtk")


class OverheadCamera(Diagram):
    """The camera over the gripper, seeing the object with its printed ArUco label, the VFM
    finger and a plain background by RenderEngineVtk (EGL backend: headless, no display),
    with the image degraded as a real camera's. ``renderer`` "vtk": Drake's RgbdSensor
    renders each frame; "sprite": SpriteRenderer composes it from the same engine's
    renderings made once (exact for the marker's plane, 18x faster), unless the object
    spans more than MAX_SPRITE_PX of the image (a narrow view: sprite_fits), where the
    frames are rendered as with "vtk".

    .. pydrake_system::

        name: OverheadCamera
        input_ports:
        - object_state
        output_ports:
        - camera_image

    - ``object_state`` (6): (r, phi, psi, rdot, phidot, psidot) in O, SI units.
    - ``camera_image`` (ImageRgba8U): ``camera_model``'s size. A zero-order hold: the
      object is posed at each exposure (every 1 / frame_rate_hz s, ObjectPoseSource), and
      the frame is rendered and degraded only when the port is evaluated, once per
      exposure. An unconnected camera renders nothing.

    Inside: ObjectPoseSource -> SceneGraph -> RgbdSensor -> ImageDegradation ("vtk"), or
    ObjectPoseSource -> SpriteRenderer -> ImageDegradation ("sprite"). The simulated lens
    is an ideal pinhole (distortion is not rendered).
    """

    def __init__(self, *, thin_object, marker, camera_model: CameraModel,
                 finger_radius_m: float, frame_rate_hz: float, degradation, seed: int,
                 renderer: str = "sprite"):
        Diagram.__init__(self)
        if renderer not in RENDERERS:
            raise ValueError(f"renderer = {renderer!r} is not allowed: must be one of "
                             f"{', '.join(RENDERERS)}")
        # The marker texture must exist as long as the render engine may reload it.
        self._texture_directory = tempfile.TemporaryDirectory(prefix="vfm_marker_")
        builder = DiagramBuilder()
        degrade = builder.AddNamedSystem("image_degradation", ImageDegradation(
            degradation, frame_rate_hz=frame_rate_hz, seed=seed,
            width_px=camera_model.width_px, height_px=camera_model.height_px))
        if renderer == "sprite" and sprite_fits(thin_object, camera_model):
            poser = builder.AddNamedSystem("object_pose_source", ObjectPoseSource(
                frame_id=None, period_s=1.0 / frame_rate_hz))
            sprite = builder.AddNamedSystem("sprite_renderer", SpriteRenderer(
                thin_object=thin_object, marker=marker, camera_model=camera_model,
                finger_radius_m=finger_radius_m,
                texture_directory=self._texture_directory.name))
            builder.Connect(poser.GetOutputPort("exposed_pose"),
                            sprite.GetInputPort("exposed_pose"))
            rendered = sprite.GetOutputPort("rendered_image")
        else:
            poser, rendered = self._add_rgbd_sensor(builder, thin_object, marker,
                                                    camera_model, finger_radius_m,
                                                    frame_rate_hz)
        builder.Connect(rendered, degrade.GetInputPort("rendered_image"))
        builder.ExportInput(poser.GetInputPort("object_state"), "object_state")
        builder.ExportOutput(degrade.GetOutputPort("camera_image"), "camera_image")
        builder.BuildInto(self)

    def _add_rgbd_sensor(self, builder, thin_object, marker, camera_model, finger_radius_m,
                         frame_rate_hz):
        """SceneGraph with the scene and an RgbdSensor: (the ObjectPoseSource, the color
        image port)."""
        scene_graph = builder.AddNamedSystem("scene_graph", SceneGraph())
        scene_graph.AddRenderer(RENDERER_NAME,
                                MakeRenderEngineVtk(RenderEngineVtkParams(backend="EGL")))
        source_id = scene_graph.RegisterSource("overhead_camera_scene")
        frame_id = register_scene(scene_graph, source_id, thin_object, marker,
                                  finger_radius_m, self._texture_directory.name)
        poser = builder.AddNamedSystem("object_pose_source", ObjectPoseSource(
            frame_id=frame_id, period_s=1.0 / frame_rate_hz))
        builder.Connect(poser.GetOutputPort("geometry_pose"),
                        scene_graph.get_source_pose_port(source_id))
        info = render_camera_info(camera_model.camera_matrix, camera_model.width_px,
                                  camera_model.height_px)
        core = RenderCameraCore(RENDERER_NAME, info, ClippingRange(0.01, 5.0),
                                RigidTransform())
        sensor = builder.AddNamedSystem("rgbd_sensor", RgbdSensor(
            parent_id=scene_graph.world_frame_id(), X_PB=camera_model.X_OC,
            color_camera=ColorRenderCamera(core, False),
            depth_camera=DepthRenderCamera(core, DepthRange(0.011, 4.9))))
        builder.Connect(scene_graph.get_query_output_port(), sensor.query_object_input_port())
        return poser, sensor.color_image_output_port()
