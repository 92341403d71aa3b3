"""Perception: the overhead camera's model, the ArUco marker on the object, and the
estimators that turn camera frames (or, in ``pose_noise`` mode, the true state) into the
controller's ``estimated_state`` (DESIGN.md section 4).

- ``camera_model``: intrinsics and the camera-to-O transform X_OC; OpenCV calibration YAML.
- ``marker``: the printed marker (texture, size, pose in the object's frame B).
- ``marker_pose``: detection and solvePnP of one marker id, and (r, phi, psi) from it.
- ``scene``: the object, its marker, the VFM finger and the background in a SceneGraph.
- ``estimation``: ``make_pose_estimator``, the factory the controller side uses.
- ``check``: ``perception_check``, the rendered accuracy and speed survey of the CLI.
"""
