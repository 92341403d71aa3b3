"""ArucoPoseEstimator: camera frames to the object's (r, phi, psi) in O."""

from __future__ import annotations

from pydrake.common.value import AbstractValue
from pydrake.systems.sensors import ImageRgba8U

from vfm_drake.estimation.sampled_pose_estimator import SampledPoseEstimator
from vfm_drake.perception.marker_pose import MarkerPoseSolver


class ArucoPoseEstimator(SampledPoseEstimator):
    """Finds the configured ArUco marker in each frame and solves the object's planar
    state (vfm_drake.perception.marker_pose: ArucoDetector, SOLVEPNP_IPPE_SQUARE, X_OC from
    the calibration, the marker-to-COM offset).

    .. pydrake_system::

        name: ArucoPoseEstimator
        input_ports:
        - camera_image
        output_ports:
        - estimated_state
        - measurement_valid
        - measurement_time

    - ``camera_image`` (ImageRgba8U): the camera's frame, read once per tick at
      ``frame_rate_hz``; a camera feeding it should expose its frames at the same ticks.
    - ``estimated_state`` (3), ``measurement_valid`` (1), ``measurement_time`` (1): see
      SampledPoseEstimator. A frame is invalid when the marker id is not seen exactly once
      (lost, occluded, out of the image, turned away), or the frame is not the calibrated
      size (a corrupted frame); the last valid estimate is then held.
    """

    def __init__(self, *, solver: MarkerPoseSolver, frame_rate_hz: float,
                 latency_frames: int = 0, dropout_probability: float = 0.0, seed: int = 0):
        SampledPoseEstimator.__init__(self, frame_rate_hz=frame_rate_hz,
                                      latency_frames=latency_frames,
                                      dropout_probability=dropout_probability, seed=seed)
        self._solver = solver
        height, width, _ = solver.expected_shape
        self._image_port = self.DeclareAbstractInputPort(
            "camera_image", AbstractValue.Make(ImageRgba8U(width, height)))

    def _measure(self, context, frame):
        measurement = self._solver.measure(self._image_port.Eval(context).data)
        return None if measurement is None else measurement.state
