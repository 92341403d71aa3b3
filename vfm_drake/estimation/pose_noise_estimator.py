"""PoseNoiseEstimator: the pose_noise camera mode, the estimate from the true state."""

from __future__ import annotations

import math

from vfm_drake.estimation.frame_random import FrameRandom
from vfm_drake.estimation.sampled_pose_estimator import SampledPoseEstimator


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
    """

    def __init__(self, *, position_sigma_m: float, orientation_sigma_rad: float,
                 frame_rate_hz: float, latency_frames: int = 0,
                 dropout_probability: float = 0.0, seed: int = 0, visible=None):
        SampledPoseEstimator.__init__(self, frame_rate_hz=frame_rate_hz,
                                      latency_frames=latency_frames,
                                      dropout_probability=dropout_probability, seed=seed)
        self._sigmas = (float(position_sigma_m), float(orientation_sigma_rad))
        self._visible = visible
        self._noise_random = FrameRandom(seed, 2)
        self._state_port = self.DeclareVectorInputPort("object_state", 6)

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
