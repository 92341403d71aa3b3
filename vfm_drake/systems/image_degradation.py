"""ImageDegradation: a clean rendering made as poor as a real camera's frame."""

from __future__ import annotations

import math

import cv2
import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem
from pydrake.systems.sensors import ImageRgba8U


def degrade_rgba(rgba: np.ndarray, *, resolution_scale: float, blur_sigma_px: float,
                 noise_sigma_levels: float, exposure_gain: float, seed: int) -> np.ndarray:
    """An (H, W, 4) uint8 RGBA image after exposure gain (saturating at full scale), loss
    of resolution (area-averaged to ``resolution_scale`` of the size and scaled back up
    bilinearly, as a binned sensor mode or a camera upscaling its native readout), Gaussian
    blur, and additive Gaussian sensor noise of ``noise_sigma_levels`` drawn from ``seed``;
    alpha is opaque.

    Everything stays in 8 bits, as in a camera. The noise is luminance noise, one draw per
    pixel added to all three channels: a third of the cost of colour noise, and the
    estimator sees only the grey level anyway.
    """
    rgb = cv2.cvtColor(rgba, cv2.COLOR_RGBA2RGB)
    if exposure_gain != 1.0:
        rgb = cv2.convertScaleAbs(rgb, alpha=exposure_gain)
    h, w = rgb.shape[:2]
    if resolution_scale < 1.0:
        small = cv2.resize(rgb, (max(1, round(w * resolution_scale)),
                                 max(1, round(h * resolution_scale))),
                           interpolation=cv2.INTER_AREA)
        rgb = cv2.resize(small, (w, h), interpolation=cv2.INTER_LINEAR)
    if blur_sigma_px > 0.0:
        rgb = cv2.GaussianBlur(rgb, (0, 0), blur_sigma_px)
    if noise_sigma_levels > 0.0:
        noise = np.empty((h, w), np.int16)
        cv2.setRNGSeed(seed)
        cv2.randn(noise, 0.0, noise_sigma_levels)
        rgb = cv2.add(rgb, cv2.merge([noise, noise, noise]), dtype=cv2.CV_8U)
    return cv2.cvtColor(rgb, cv2.COLOR_RGB2RGBA)


class ImageDegradation(LeafSystem):
    """Exposure, blur and sensor noise on each rendered frame.

    .. pydrake_system::

        name: ImageDegradation
        input_ports:
        - rendered_image
        output_ports:
        - camera_image

    - ``rendered_image`` (ImageRgba8U): the clean rendering.
    - ``camera_image`` (ImageRgba8U): the same size, degraded by
      ``vfm_drake.config.ImageDegradationParams``. The noise of frame k (the one exposed
      at k / frame_rate_hz) is drawn from (seed, k), so a frame is the same whenever it is
      evaluated and every frame differs.

    Computed only when evaluated; cached until time or the rendered image changes.
    """

    def __init__(self, params, *, frame_rate_hz: float, seed: int, width_px: int,
                 height_px: int):
        LeafSystem.__init__(self)
        self._params = params
        self._rate = frame_rate_hz
        self._seed = seed
        self._input_port = self.DeclareAbstractInputPort(
            "rendered_image", AbstractValue.Make(ImageRgba8U(width_px, height_px)))
        self._output_port = self.DeclareAbstractOutputPort(
            "camera_image", lambda: AbstractValue.Make(ImageRgba8U(width_px, height_px)),
            self._calc_image,
            prerequisites_of_calc={self.time_ticket(), self._input_port.ticket()})

    def _calc_image(self, context, output):
        rendered = self._input_port.Eval(context)
        frame = int(math.floor(context.get_time() * self._rate + 1e-6))
        p = self._params
        degraded = degrade_rgba(rendered.data, resolution_scale=p.resolution_scale,
                                blur_sigma_px=p.blur_sigma_px,
                                noise_sigma_levels=p.noise_sigma_levels,
                                exposure_gain=p.exposure_gain,
                                seed=(self._seed * 1_000_003 + frame) % (2 ** 31))
        image = output.get_mutable_value()
        if image.width() != rendered.width() or image.height() != rendered.height():
            image.resize(rendered.width(), rendered.height())
        image.mutable_data[:] = degraded
