"""VideoCaptureCameraSource: frames from a real camera (or a recorded video) on the
station's ``camera_image`` port."""

from __future__ import annotations

import os

import cv2
import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem
from pydrake.systems.sensors import ImageRgba8U

from vfm_drake.errors import InputError


def open_video_capture(source: str | int) -> cv2.VideoCapture:
    """A cv2.VideoCapture on a device index (an int, or a string of digits) or a video
    file; raises InputError when it cannot be opened."""
    if isinstance(source, str) and source.isdigit():
        source = int(source)
    if isinstance(source, str) and not os.path.isfile(source):
        raise InputError(f"camera source {source!r} is not allowed: must be a device index "
                         "or an existing video file")
    capture = cv2.VideoCapture(source)
    if not capture.isOpened():
        capture.release()
        raise InputError(f"camera source {source!r}: cv2.VideoCapture cannot open it")
    return capture


class VideoCaptureCameraSource(LeafSystem):
    """Reads one frame per tick from cv2.VideoCapture: a camera device for the hardware
    station, or a video file to replay a recorded run frame by frame.

    .. pydrake_system::

        name: VideoCaptureCameraSource
        output_ports:
        - camera_image

    - ``camera_image`` (ImageRgba8U): the latest frame, BGR converted to RGBA, at the
      size the source delivers (``width_px`` x ``height_px`` is requested from a device).
      When a read fails (the file has ended, the device is gone) it is an all-black frame
      of the requested size, which an ArucoPoseEstimator reports as invalid.

    A frame is read by an unrestricted update every 1 / ``frame_rate_hz`` s, the first at
    t = 0 (until then the image is black), so an estimator ticking at the same rate
    measures the frame read at its tick (Drake handles unrestricted updates before
    discrete ones). A device is asked to queue one frame only (CAP_PROP_BUFFERSIZE, where
    its backend honours it), so that the frame read is the newest. The capture is a
    device, not state: re-initialising a context does not rewind a file. Call
    ``release()`` when done.
    """

    def __init__(self, source: str | int, *, frame_rate_hz: float, width_px: int,
                 height_px: int):
        LeafSystem.__init__(self)
        self._capture = open_video_capture(source)
        if not isinstance(source, str) or source.isdigit():
            self._capture.set(cv2.CAP_PROP_FRAME_WIDTH, width_px)
            self._capture.set(cv2.CAP_PROP_FRAME_HEIGHT, height_px)
            self._capture.set(cv2.CAP_PROP_FPS, frame_rate_hz)
            # One frame queued at most: a read after a stall gets the newest frame, not
            # the oldest of the driver's queue (V4L2 queues four by default, and reads at
            # the camera's own rate never catch up once behind).
            self._capture.set(cv2.CAP_PROP_BUFFERSIZE, 1)
        self._width, self._height = width_px, height_px
        self._image_index = self.DeclareAbstractState(
            AbstractValue.Make(ImageRgba8U(width_px, height_px)))
        self.DeclarePeriodicUnrestrictedUpdateEvent(1.0 / frame_rate_hz, 0.0, self._read)
        self._image_port = self.DeclareStateOutputPort("camera_image", self._image_index)

    def frame_count(self) -> int:
        """The number of frames of a video file (0 for a device, or when unknown)."""
        return max(0, int(self._capture.get(cv2.CAP_PROP_FRAME_COUNT)))

    def release(self) -> None:
        """Releases the device or file."""
        self._capture.release()

    def _read(self, context, state):
        ok, bgr = self._capture.read()
        if ok and bgr is not None and bgr.ndim == 3 and bgr.shape[2] == 3:
            rgba = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGBA)
        else:
            rgba = np.zeros((self._height, self._width, 4), np.uint8)
            rgba[:, :, 3] = 255
        image = ImageRgba8U(rgba.shape[1], rgba.shape[0])
        image.mutable_data[:] = rgba
        state.get_mutable_abstract_state(self._image_index).set_value(image)
