"""The camera channel's publishing side: ImageRgba8U frames as Drake's lcmt_image_array
on VFM_CAMERA, which the hardware station decodes with LcmImageArrayToImages: one colour
image, zlib-compressed RGBA (ImageToLcmImageArrayT: lossless, 9.9 ms for a 640x480 frame)
or JPEG-compressed RGB (JpegImageArrayEncoder: what a webcam's MJPEG stream delivers,
1.6 ms). A raw 640x480 RGBA frame is 1.2 MB (74 MB/s at 60 Hz); the benchmark reports
the compressed size.

``run_camera_publisher`` is ``vfm-drake camera``: cv2.VideoCapture frames
(VideoCaptureCameraSource) published in real time; the SIL process publishes its rendered
frames through the same ``add_camera_image_publisher``, JPEG-compressed and stamped, as a
camera stamps its frames, with their exposure (ExposureClock): a frame is published a
frame period after it is exposed (a publish at t sees the state before the exposure at
t), so the publish time is a frame period late for what the frame shows.
"""

from __future__ import annotations

import math
import time

import cv2
import numpy as np
from drake import lcmt_image, lcmt_image_array
from pydrake.common.value import AbstractValue
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem
from pydrake.systems.lcm import LcmInterfaceSystem, LcmPublisherSystem
from pydrake.systems.sensors import ImageRgba8U, ImageToLcmImageArrayT, PixelType

from vfm_drake.hardware.camera_source import VideoCaptureCameraSource
from vfm_drake.hardware.lcm_url import check_lcm_url
from vfm_drake.hardware.signals import run_until_stopped
from vfm_drake.lcmtypes.channels import CAMERA_CHANNEL

# JPEG quality of the camera channel (OpenCV's scale, 0-100), a webcam's MJPEG setting:
# on rendered default frames the estimate moves by 0.02 mm and 0.02 degree (median; at
# most 0.17 mm, 0.09 degree) against the lossless frame, 1.6 ms and 140 KiB a frame
# (quality 90: 0.05 mm, 0.07 degree).
JPEG_QUALITY = 95
COMPRESSIONS = ("zlib", "jpeg")


class ExposureClock(LeafSystem):
    """The time [s] of the state a camera's latest exposure shows: sampled as the
    camera samples its scene (ObjectPoseSource: every ``period_s``, offset 0, and at
    initialisation, unrestricted), so that it holds the time of the frame the camera's
    image port holds. With ``state_period_s`` the scene is a state held through each of
    its periods at the period's end (FusedVfmDynamics' object_state through a fused
    block), so an exposure within a period shows that end's state and its time is that
    end (an exposure on a period's start: the start's).

    .. pydrake_system::

        name: ExposureClock
        output_ports:
        - exposure_time
    """

    def __init__(self, *, period_s: float, state_period_s: float | None = None):
        LeafSystem.__init__(self)
        self._state_period = state_period_s
        self._time_index = self.DeclareDiscreteState(BasicVector([0.0]))
        self.DeclareInitializationUnrestrictedUpdateEvent(self._expose)
        self.DeclarePeriodicUnrestrictedUpdateEvent(period_s, 0.0, self._expose)
        self.DeclareStateOutputPort("exposure_time", self._time_index)

    def _expose(self, context, state):
        t = context.get_time()
        if self._state_period is not None:
            t = math.ceil(t / self._state_period - 1e-6) * self._state_period
        state.get_mutable_discrete_state(self._time_index).set_value(np.array([t]))


class JpegImageArrayEncoder(LeafSystem):
    """An ImageRgba8U as an lcmt_image_array of one JPEG-compressed RGB image (the alpha
    dropped: the camera's frames are opaque), the Python message for an
    LcmPublisherSystem with the Python serializer, its utimes the ``exposure_time`` [s]
    (an ExposureClock's) where connected, else the context time.

    .. pydrake_system::

        name: JpegImageArrayEncoder
        input_ports:
        - color
        - exposure_time
        output_ports:
        - lcmt_image_array
    """

    def __init__(self, *, quality: int = JPEG_QUALITY):
        LeafSystem.__init__(self)
        self._quality = int(quality)
        self._image_port = self.DeclareAbstractInputPort(
            "color", AbstractValue.Make(ImageRgba8U()))
        self._exposure_port = self.DeclareVectorInputPort("exposure_time", 1)
        self.DeclareAbstractOutputPort("lcmt_image_array",
                                       lambda: AbstractValue.Make(lcmt_image_array()),
                                       self._calc_message)

    def _calc_message(self, context, output):
        image = self._image_port.Eval(context)
        bgr = cv2.cvtColor(image.data, cv2.COLOR_RGBA2BGR)
        ok, jpeg = cv2.imencode(".jpg", bgr, [cv2.IMWRITE_JPEG_QUALITY, self._quality])
        if not ok:
            raise RuntimeError("cv2.imencode could not compress a camera frame as JPEG")
        color = lcmt_image()
        exposed = (self._exposure_port.Eval(context)[0] if self._exposure_port.HasValue(
            context) else context.get_time())
        color.header.utime = int(round(1e6 * exposed))
        color.header.frame_name = "color"
        color.width, color.height = image.width(), image.height()
        color.row_stride = 3 * image.width()
        color.pixel_format = lcmt_image.PIXEL_FORMAT_RGB
        color.channel_type = lcmt_image.CHANNEL_TYPE_UINT8
        color.compression_method = lcmt_image.COMPRESSION_METHOD_JPEG
        color.data = jpeg.tobytes()
        color.size = len(color.data)
        message = lcmt_image_array()
        message.header.utime = color.header.utime
        message.num_images, message.images = 1, [color]
        output.set_value(message)


def add_camera_image_publisher(builder: DiagramBuilder, image_port, *, lcm: DrakeLcm,
                               frame_rate_hz: float, channel: str = CAMERA_CHANNEL,
                               compression: str = "zlib", exposure_time_port=None):
    """Adds an encoder (``compression`` "zlib": ImageToLcmImageArrayT, stamped with the
    publish time; "jpeg": JpegImageArrayEncoder, stamped with ``exposure_time_port``
    [s] if given) and an LcmPublisherSystem publishing ``image_port`` (ImageRgba8U) on
    ``channel`` every 1 / ``frame_rate_hz`` s; returns the publisher."""
    if compression not in COMPRESSIONS:
        raise ValueError(f"compression = {compression!r} is not allowed: must be one of "
                         f"{', '.join(COMPRESSIONS)}")
    if compression == "jpeg":
        encoder = builder.AddNamedSystem("camera_image_encoder", JpegImageArrayEncoder())
        color, message = encoder.GetInputPort("color"), encoder.get_output_port()
        if exposure_time_port is not None:
            builder.Connect(exposure_time_port, encoder.GetInputPort("exposure_time"))
    else:
        encoder = builder.AddNamedSystem("camera_image_encoder", ImageToLcmImageArrayT(
            do_compress=True))
        color = encoder.DeclareImageInputPort[PixelType.kRgba8U]("color")
        message = encoder.image_array_t_msg_output_port()
    publisher = builder.AddNamedSystem("camera_image_publisher", LcmPublisherSystem.Make(
        channel=channel, lcm_type=lcmt_image_array, lcm=lcm,
        publish_period=1.0 / frame_rate_hz, use_cpp_serializer=compression == "zlib"))
    builder.Connect(image_port, color)
    builder.Connect(message, publisher.get_input_port())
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
