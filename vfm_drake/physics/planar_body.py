"""The object's planar rigid-body step and its polar view (eqs. 11-13).

The state is integrated in Cartesian coordinates of frame O, (x, y, psi, vx, vy, psidot),
which has no singularity at r = 0; eqs. 11-12 are this motion written in polar
coordinates. Eq. 13 as printed, I psiddot = + r F sin(theta), has the opposite sign of the
torque a force at the contact exerts about the COM, (p_O - p_Com) x F = -r F sin(theta);
we use the physical sign (docs/design.md, "Planar body"). With it, the angular momentum about O,
I psidot + M r^2 phidot, is conserved by any force applied at O.
"""

from __future__ import annotations

import math

from vfm_drake.physics.jit import hypot, jitable


@jitable
def step_planar_body(x, y, psi, vx, vy, w, fx, fy, tau, h, mass, inertia):
    """One symplectic-Euler step of length h [s] under the mean wrench (fx, fy) [N] in O and
    tau [N m] about the COM. Returns the new (x, y, psi, vx, vy, w)."""
    vx += h * fx / mass
    vy += h * fy / mass
    w += h * tau / inertia
    return x + h * vx, y + h * vy, psi + h * w, vx, vy, w


@jitable
def polar_state(x, y, psi, vx, vy, w):
    """(r, phi, psi, rdot, phidot, psidot) of a Cartesian state.

    At r = 0, phi is 0 and phidot 0 by convention, and rdot is the speed.
    """
    r = hypot(x, y)
    if r == 0.0:
        return 0.0, 0.0, psi, hypot(vx, vy), 0.0, w
    c, s = x / r, y / r
    return r, math.atan2(y, x), psi, c * vx + s * vy, (c * vy - s * vx) / r, w


def cartesian_state(r, phi, psi, rdot, phidot, psidot):
    """The inverse of polar_state."""
    c, s = math.cos(phi), math.sin(phi)
    return (r * c, r * s, psi, rdot * c - r * phidot * s, rdot * s + r * phidot * c, psidot)
