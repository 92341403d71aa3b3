"""FramePoseEstimator: the hardware probe's eyes, every camera frame measured once, in
the order received, and logged as its own pose message stamped with the frame's own
time.

An estimator sampling the latest frame at its own ticks (SampledPoseEstimator) sees a
frame twice or not at all whenever the camera's clock and the probe's drift against
each other: a SIL that falls behind and catches up, or a probe process starved of CPU
(a loaded run logged every other frame), loses the frames in between. A camera's every
frame is worth fitting, so here the frames are queued as they arrive (the DrakeLcm
subscription's handler), and each tick measures all those queued.
"""

from __future__ import annotations

import collections
import zlib

import cv2
import numpy as np
from drake import lcmt_image, lcmt_image_array
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem

from vfm_drake.lcmtypes import lcmt_vfm_pose

# The RGBA conversions of the uncompressed or zlib-compressed 8-bit pixel formats.
_TO_RGBA = {lcmt_image.PIXEL_FORMAT_RGBA: None, lcmt_image.PIXEL_FORMAT_RGB: cv2.COLOR_RGB2RGBA,
            lcmt_image.PIXEL_FORMAT_BGR: cv2.COLOR_BGR2RGBA,
            lcmt_image.PIXEL_FORMAT_BGRA: cv2.COLOR_BGRA2RGBA,
            lcmt_image.PIXEL_FORMAT_GRAY: cv2.COLOR_GRAY2RGBA}
_CHANNELS = {lcmt_image.PIXEL_FORMAT_RGBA: 4, lcmt_image.PIXEL_FORMAT_RGB: 3,
             lcmt_image.PIXEL_FORMAT_BGR: 3, lcmt_image.PIXEL_FORMAT_BGRA: 4,
             lcmt_image.PIXEL_FORMAT_GRAY: 1}


def decode_rgba(image: lcmt_image) -> np.ndarray | None:
    """An lcmt_image as an (H, W, 4) uint8 RGBA array: JPEG (any colour), or raw or zlib
    8-bit RGBA, RGB, BGR, BGRA or grey; None for anything else or data that does not
    decode (the frame then counts as invalid)."""
    data = np.frombuffer(bytes(image.data), dtype=np.uint8)
    try:
        if image.compression_method == lcmt_image.COMPRESSION_METHOD_JPEG:
            bgr = cv2.imdecode(data, cv2.IMREAD_COLOR)
            return None if bgr is None else cv2.cvtColor(bgr, cv2.COLOR_BGR2RGBA)
        if (image.channel_type != lcmt_image.CHANNEL_TYPE_UINT8
                or image.pixel_format not in _TO_RGBA):
            return None
        if image.compression_method == lcmt_image.COMPRESSION_METHOD_ZLIB:
            data = np.frombuffer(zlib.decompress(data.tobytes()), dtype=np.uint8)
        elif image.compression_method != lcmt_image.COMPRESSION_METHOD_NOT_COMPRESSED:
            return None
        channels = _CHANNELS[image.pixel_format]
        rows = data.reshape(image.height, image.row_stride)
        pixels = np.ascontiguousarray(rows[:, :image.width * channels].reshape(
            image.height, image.width, channels))
    except (ValueError, zlib.error, cv2.error):
        return None
    conversion = _TO_RGBA[image.pixel_format]
    return pixels if conversion is None else cv2.cvtColor(pixels, conversion)


class FramePoseEstimator(LeafSystem):
    """Measures every camera frame on ``channel`` of ``lcm`` (a DrakeLcm that an
    LcmInterfaceSystem pumps) with ``solver`` (a MarkerPoseSolver) and publishes one
    lcmt_vfm_pose per frame on ``pose_channel``.

    .. pydrake_system::

        name: FramePoseEstimator
        input_ports:
        - steering_angle_measured
        output_ports:
        - estimated_state

    Every ``period_s`` an unrestricted update measures the frames received since the
    last (lcmt_image_array, the first image: decode_rgba) in order; ``estimated_state``
    (3) is the latest valid estimate's (r [m], phi [rad], psi [rad]) in O (zeros before
    the first). A periodic publish at the same ticks publishes the previous update's
    messages, each with the frame's header utime as its capture_utime (the frame's
    time on the clock of the process that sent it: the SIL's, a driver's), ``utime``
    the probe's context time [us], ``valid`` whether the marker was found (else the held
    estimate) and the ``steering_angle_measured`` [rad].
    """

    def __init__(self, *, lcm, channel: str, pose_channel: str, solver, period_s: float):
        LeafSystem.__init__(self)
        self._lcm = lcm
        self._pose_channel = pose_channel
        self._solver = solver
        self._received = collections.deque()
        lcm.Subscribe(channel, self._received.append)
        self._shaft = self.DeclareVectorInputPort("steering_angle_measured", 1)
        self._estimate_index = self.DeclareDiscreteState(BasicVector(np.zeros(3)))
        self._batch_index = self.DeclareAbstractState(AbstractValue.Make(()))
        self.DeclarePeriodicUnrestrictedUpdateEvent(period_s, 0.0, self._measure)
        self.DeclarePeriodicPublishEvent(period_s, 0.0, self._publish)
        self.DeclareStateOutputPort("estimated_state", self._estimate_index)

    def _measure(self, context, state):
        estimate = context.get_discrete_state(self._estimate_index).value().copy()
        shaft = float(self._shaft.Eval(context)[0])
        batch = []
        while self._received:
            data = self._received.popleft()
            pose = lcmt_vfm_pose()
            pose.utime = int(round(1e6 * context.get_time()))
            pose.steering_angle_measured_rad = shaft
            try:
                images = lcmt_image_array.decode(data).images
            except ValueError:
                images = []
            pose.capture_utime = images[0].header.utime if images else -1
            rgba = decode_rgba(images[0]) if images else None
            measurement = None if rgba is None else self._solver.measure(rgba)
            pose.valid = measurement is not None and pose.capture_utime > 0
            if pose.valid:
                estimate[:] = measurement.state
            pose.r_m, pose.phi_rad, pose.psi_rad = (float(v) for v in estimate)
            batch.append(pose.encode())
        state.get_mutable_discrete_state(self._estimate_index).set_value(estimate)
        state.get_mutable_abstract_state(self._batch_index).set_value(tuple(batch))

    def _publish(self, context):
        for data in context.get_abstract_state(self._batch_index).get_value():
            self._lcm.Publish(self._pose_channel, data)

