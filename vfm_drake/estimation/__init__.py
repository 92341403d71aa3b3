"""The controller side's pose estimation: the ArUco estimator on camera images, the
pose-noise model for campaigns, and the factory that adds the scenario's estimator to a
diagram for either station."""

from vfm_drake.estimation.factory import add_pose_estimator, make_aruco_pose_estimator  # noqa: F401
