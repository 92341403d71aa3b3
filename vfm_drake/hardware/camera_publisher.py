"""The camera channel's publishing side: ImageRgba8U frames as Drake's lcmt_image_array
(one zlib-compressed colour image, ImageToLcmImageArrayT) on VFM_CAMERA, which the
hardware station decodes with LcmImageArrayToImages. zlib takes a 640x480 RGBA frame
(1.2 MB raw, 74 MB/s at 60 Hz) to a fraction of that; the benchmark reports the size.

``run_camera_publisher`` is ``vfm-drake camera``: cv2.VideoCapture frames
(VideoCaptureCameraSource) published in real time; the SIL process publishes its rendered
frames through the same ``add_camera_image_publisher``.
"""

from __future__ import annotations

import time

from drake import lcmt_image_array
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.lcm import LcmInterfaceSystem, LcmPublisherSystem
from pydrake.systems.sensors import ImageToLcmImageArrayT, PixelType

from vfm_drake.hardware.camera_source import VideoCaptureCameraSource
from vfm_drake.hardware.lcm_url import check_lcm_url
from vfm_drake.hardware.signals import run_until_stopped
from vfm_drake.lcmtypes.channels import CAMERA_CHANNEL


def add_camera_image_publisher(builder: DiagramBuilder, image_port, *, lcm: DrakeLcm,
                               frame_rate_hz: float, channel: str = CAMERA_CHANNEL):
    """Adds ImageToLcmImageArrayT (zlib) and an LcmPublisherSystem publishing
    ``image_port`` (ImageRgba8U) on ``channel`` every 1 / ``frame_rate_hz`` s; returns
    the publisher."""
    encoder = builder.AddNamedSystem("camera_image_encoder", ImageToLcmImageArrayT(
        do_compress=True))
    color = encoder.DeclareImageInputPort[PixelType.kRgba8U]("color")
    publisher = builder.AddNamedSystem("camera_image_publisher", LcmPublisherSystem.Make(
        channel=channel, lcm_type=lcmt_image_array, lcm=lcm,
        publish_period=1.0 / frame_rate_hz, use_cpp_serializer=True))
    builder.Connect(image_port, color)
    builder.Connect(encoder.image_array_t_msg_output_port(), publisher.get_input_port())
    return publisher


def run_camera_publisher(*, device: str, lcm_url: str, frame_rate_hz: float = 60.0,
                         width_px: int = 640, height_px: int = 480,
                         duration_s: float | None = None, log_file: str = "",
                         ready=None) -> dict:
    """Publishes ``device``'s frames (a device index or a video file) on VFM_CAMERA in
    real time until SIGINT/SIGTERM, ``duration_s`` or the end of a file's frames; returns
    the frames published and the rate sustained [Hz]."""
    from vfm_drake.hardware.lcm_log import LcmLogRecorder

    lcm = DrakeLcm(check_lcm_url(lcm_url))
    recorder = LcmLogRecorder(lcm_url, log_file) if log_file else None
    builder = DiagramBuilder()
    builder.AddNamedSystem("lcm_interface", LcmInterfaceSystem(lcm))
    source = builder.AddNamedSystem("camera", VideoCaptureCameraSource(
        device, frame_rate_hz=frame_rate_hz, width_px=width_px, height_px=height_px))
    add_camera_image_publisher(builder, source.GetOutputPort("camera_image"), lcm=lcm,
                               frame_rate_hz=frame_rate_hz)
    simulator = Simulator(builder.Build())
    simulator.set_target_realtime_rate(1.0)
    frames = source.frame_count()
    end = duration_s if duration_s is not None else (
        frames / frame_rate_hz if frames > 0 else float("inf"))
    wall = time.monotonic()
    try:
        run_until_stopped(simulator, end, ready=ready, chunk_s=0.1)
    finally:
        source.release()
        if recorder is not None:
            recorder.close()
    wall = time.monotonic() - wall
    published = int(simulator.get_context().get_time() * frame_rate_hz) + 1
    return {"frames_published": published, "seconds": wall, "rate_hz": published / wall}
