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
from pydrake.systems.sensors import CameraInfo, RgbdSensor

from vfm_drake.perception.camera_model import CameraModel
from vfm_drake.systems.camera_scene import register_scene
from vfm_drake.systems.image_degradation import ImageDegradation
from vfm_drake.systems.object_pose_source import ObjectPoseSource

RENDERER_NAME = "vfm_overhead_vtk"
# RenderEngineVtk draws a point at pixel (cx_drake - 0.5, cy_drake - 0.5) in OpenCV's
# convention (pixel centres at integers): measured, a rendered marker's detected corners sit
# half a pixel up and left of where the same CameraInfo projects them with cv2. So Drake's
# principal point is OpenCV's plus half a pixel, and the estimator's calibration of the
# simulated camera is exact (tests/test_perception_rendered.py checks the bias).
RENDER_PIXEL_OFFSET_PX = 0.5


class OverheadCamera(Diagram):
    """Drake's RgbdSensor with RenderEngineVtk (EGL backend: headless, no display) over the
    gripper, seeing the object with its printed ArUco label, the VFM finger and a plain
    background, with the image degraded as a real camera's.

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

    Inside: ObjectPoseSource -> SceneGraph -> RgbdSensor -> ImageDegradation. The
    simulated lens is an ideal pinhole (distortion is not rendered).
    """

    def __init__(self, *, thin_object, marker, camera_model: CameraModel,
                 finger_radius_m: float, frame_rate_hz: float, degradation, seed: int):
        Diagram.__init__(self)
        # The marker texture must exist as long as the render engine may reload it.
        self._texture_directory = tempfile.TemporaryDirectory(prefix="vfm_marker_")
        builder = DiagramBuilder()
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
        K = camera_model.camera_matrix
        info = CameraInfo(camera_model.width_px, camera_model.height_px, K[0, 0], K[1, 1],
                          K[0, 2] + RENDER_PIXEL_OFFSET_PX, K[1, 2] + RENDER_PIXEL_OFFSET_PX)
        core = RenderCameraCore(RENDERER_NAME, info, ClippingRange(0.01, 5.0),
                                RigidTransform())
        sensor = builder.AddNamedSystem("rgbd_sensor", RgbdSensor(
            parent_id=scene_graph.world_frame_id(), X_PB=camera_model.X_OC,
            color_camera=ColorRenderCamera(core, False),
            depth_camera=DepthRenderCamera(core, DepthRange(0.011, 4.9))))
        builder.Connect(scene_graph.get_query_output_port(), sensor.query_object_input_port())
        degrade = builder.AddNamedSystem("image_degradation", ImageDegradation(
            degradation, frame_rate_hz=frame_rate_hz, seed=seed,
            width_px=camera_model.width_px, height_px=camera_model.height_px))
        builder.Connect(sensor.color_image_output_port(),
                        degrade.GetInputPort("rendered_image"))
        builder.ExportInput(poser.GetInputPort("object_state"), "object_state")
        builder.ExportOutput(degrade.GetOutputPort("camera_image"), "camera_image")
        builder.BuildInto(self)
