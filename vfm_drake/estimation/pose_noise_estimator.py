"""PoseNoiseEstimator: the pose_noise camera mode, the estimate from the true state."""

from __future__ import annotations

import math

import numpy as np

from vfm_drake.config.schema import KERNELS
from vfm_drake.estimation import pose_noise_kernel as kernel
from vfm_drake.estimation.frame_random import FrameRandom, link_numpy_random
from vfm_drake.estimation.sampled_pose_estimator import SampledPoseEstimator
from vfm_drake.physics.jit import compile_kernel, load_numba

_M32 = 0xFFFFFFFF
_NO_QUEUE = np.zeros(0)  # the kernel's queue without latency


class PoseNoiseEstimator(SampledPoseEstimator):
    """The estimator's outputs without rendering: each frame, the true pose plus
    independent Gaussian errors on the COM's x and y in O (``position_sigma_m``) and on psi
    (``orientation_sigma_rad``), with the same frame clock, latency, dropouts and holding as
    ArucoPoseEstimator. Simulation only: it reads the ground truth.

    .. pydrake_system::

        name: PoseNoiseEstimator
        input_ports:
        - object_state
        output_ports:
        - estimated_state
        - measurement_valid
        - measurement_time

    - ``object_state`` (6): the station's ground truth (r, phi, psi, rdot, phidot, psidot).
    - outputs: see SampledPoseEstimator.

    ``visible``, if given, is called with the true (x [m], y [m], psi [rad]) and says
    whether the camera sees the marker (vfm_drake.estimation passes the camera
    model's test of the marker's corners); a frame with the marker out of view is invalid,
    as in the rendered mode.

    ``kernels`` is "compiled" (each frame's update in one numba-compiled call,
    estimation/pose_noise_kernel.py, where numba and numpy's random functions can be
    linked, and ``visible`` is None or has a ``safe_disc``, as marker_visibility's) or
    "python" (the update interpreted, the reference): the same numbers either way.
    """

    def __init__(self, *, position_sigma_m: float, orientation_sigma_rad: float,
                 frame_rate_hz: float, latency_frames: int = 0,
                 dropout_probability: float = 0.0, seed: int = 0, visible=None,
                 kernels: str = "compiled"):
        if kernels not in KERNELS:
            raise ValueError(f"kernels = {kernels!r} is not allowed: must be one of "
                             f"{', '.join(KERNELS)}")
        SampledPoseEstimator.__init__(self, frame_rate_hz=frame_rate_hz,
                                      latency_frames=latency_frames,
                                      dropout_probability=dropout_probability, seed=seed)
        self._sigmas = (float(position_sigma_m), float(orientation_sigma_rad))
        self._visible = visible
        self._noise_random = FrameRandom(seed, 2)
        self._state_port = self.DeclareVectorInputPort("object_state", 6)
        self._kernel = self._kernel_args = None
        if kernels == "compiled":
            self._compile()

    @property
    def kernels(self) -> str:
        """The update the estimator runs: "compiled", or "python" (asked for, or the
        kernel unavailable)."""
        return "python" if self._kernel is None else "compiled"

    def _compile(self):
        """Compiles the frame update (or loads it from numba's cache) when numba, numpy's
        random functions and both generators' memory can be used and the visibility has
        a safe disc; else leaves ``_kernel`` None (the interpreted update)."""
        disc = (0.0, 0.0, math.inf) if self._visible is None else getattr(
            self._visible, "safe_disc", None)
        noise, dropout = self._noise_random.kernel_state, self._dropout_random.kernel_state
        numba = load_numba() if None not in (disc, noise, dropout) else None
        if numba is None or not link_numpy_random(numba):
            return
        params = np.zeros(kernel.PARAMS_SIZE)
        params[kernel.POSITION_SIGMA], params[kernel.ORIENTATION_SIGMA] = self._sigmas
        params[kernel.DISC_X:kernel.DISC_RADIUS + 1] = disc
        params[kernel.DROPOUT] = self._dropout
        queue = _NO_QUEUE if self._queue_index is None else np.zeros(5 * self._latency)
        args = (params, *noise, *dropout)
        self._kernel = compile_kernel(
            kernel.frame_update, (np.zeros(6), 0.0, 0, *args, queue, np.zeros(3),
                                  np.zeros(1), np.zeros(1)), name="pose noise update")
        self._kernel_args = args

    def _update(self, context, discrete_state):
        # The compiled frame; the interpreted one (SampledPoseEstimator's) where the kernel
        # cannot be used or asks for it (the visibility outside the safe disc).
        t = context.get_time()
        frame = int(round(t * self._rate))
        if self._kernel is None or not 0 <= frame <= _M32:
            return SampledPoseEstimator._update(self, context, discrete_state)
        queue = (_NO_QUEUE if self._queue_index is None
                 else discrete_state.get_mutable_value(self._queue_index))
        if not self._kernel(self._state_port.Eval(context), t, frame, *self._kernel_args,
                            queue, discrete_state.get_mutable_value(self._estimate_index),
                            discrete_state.get_mutable_value(self._time_index),
                            discrete_state.get_mutable_value(self._valid_index)):
            SampledPoseEstimator._update(self, context, discrete_state)

    def _measure(self, context, frame):
        # Python floats: called at every frame.
        r, phi, psi = self._state_port.Eval(context)[:3].tolist()
        x, y = r * math.cos(phi), r * math.sin(phi)
        if self._visible is not None and not self._visible(x, y, psi):
            return None
        noise = self._noise_random.generator(frame).standard_normal(3).tolist()
        noise_x, noise_y, noise_psi = noise
        x += self._sigmas[0] * noise_x
        y += self._sigmas[0] * noise_y
        psi_hat = psi + self._sigmas[1] * noise_psi
        return (math.hypot(x, y), math.atan2(y, x),
                math.atan2(math.sin(psi_hat), math.cos(psi_hat)))
