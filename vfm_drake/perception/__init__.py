"""Perception kernels, with no systems in them: the overhead camera's model (intrinsics,
X_OC, OpenCV calibration files), the ArUco marker printed on the object, and the
detection and solvePnP of one marker into (r, phi, psi).

- ``camera_model``: intrinsics and the camera-to-O transform X_OC; OpenCV calibration YAML.
- ``marker``: the printed marker (texture, size, pose in the object's frame B).
- ``marker_pose``: detection and solvePnP of one marker id, and (r, phi, psi) from it.
"""
