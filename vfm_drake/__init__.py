"""vfm_drake: a Drake systems-framework model of the Vibratory Finger Manipulator (VFM).

Reference: Binyamin, Shapira, Nahum, Sintov, "Vibration-based Full State In-Hand
Manipulation of Thin Objects" (arXiv:2412.14899). Frame O is at the VFM contact centre, in
the object's plane; the object's state is (r, phi, psi), the polar coordinates of its COM in
O and its orientation.
"""

__version__ = "0.1.0"
