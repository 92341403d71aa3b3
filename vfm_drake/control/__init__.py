"""The controller side: Algorithm 1's supervisor (supervisor.py) with our additions (pause,
aiming, rotation_stop, fine_alignment), the position law of eq. 14 (position_law.py), the
steering frame, and ``make_controller``, which wires them behind the pose filter
(estimation/pose_filter.py) against either station's ports."""
