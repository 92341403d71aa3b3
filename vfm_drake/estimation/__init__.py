"""The controller side's pose estimation: the ArUco estimator on camera images, the
pose-noise model for campaigns, and add_pose_estimator, which adds the scenario's
estimator to a diagram for either station (vfm_drake.estimation.factory)."""

from vfm_drake.estimation.factory import add_pose_estimator

__all__ = ["add_pose_estimator"]
