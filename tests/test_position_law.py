"""The position law of eq. 14, alone."""

import math

import pytest

from vfm_drake.control.position_law import position_law_aim
from vfm_drake.physics.angles import wrap_to_pi


def _polar(r, phi):
    return r * math.cos(phi), r * math.sin(phi)


@pytest.mark.parametrize("r, phi, r_g, phi_g, theta", [
    (0.02, 0.7, 0.0, 0.0, math.pi),           # towards O: theta = pi
    (0.02, 0.7, 0.05, 0.7, 0.0),              # outward on the same ray: theta = 0
    (0.0, 0.0, 0.03, 1.2, 1.2),               # from O: theta = phi_g (Algorithm 1, r = 0)
    (0.01, 0.0, 0.01, math.pi / 2, 3 * math.pi / 4),  # to a point 90 deg round O
])
def test_eq_14_relative_to_r_hat(r, phi, r_g, phi_g, theta):
    """The paper's theta = atan2(k2, k1) - phi is the aim less phi_hat."""
    aim = position_law_aim(*_polar(r, phi), *_polar(r_g, phi_g))
    assert wrap_to_pi(aim - phi - theta) == pytest.approx(0.0, abs=1e-12)


def test_the_aim_points_the_vibration_from_the_com_at_the_target():
    """A step along the aim from the COM closes on the target by the whole step."""
    com, target = (0.004, -0.011), (-0.013, 0.006)
    aim = position_law_aim(*com, *target)
    step = 1e-4
    moved = (com[0] + step * math.cos(aim), com[1] + step * math.sin(aim))
    assert math.dist(com, target) - math.dist(moved, target) == pytest.approx(step, rel=1e-9)
