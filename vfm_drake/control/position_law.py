"""The position law of Nahum & Sintov (the paper's eq. 14), stateless."""

from __future__ import annotations

import math

from vfm_drake.physics.jit import jitable


@jitable
def position_law_aim(x: float, y: float, x_target: float, y_target: float) -> float:
    """Eq. 14 in the shaft's absolute frame: the direction alpha [rad], in (-pi, pi], from
    the COM at (x, y) [m] in O to the target (x_target, y_target) [m] in O.

    The paper writes the law relative to r-hat, theta = atan2(k2, k1) - phi with
    k1 = r_g cos(phi_g) - r cos(phi) and k2 = r_g sin(phi_g) - r sin(phi); the shaft's
    absolute direction is alpha = phi + theta = atan2(k2, k1), which is what this returns,
    so no angle is subtracted here to be added back later (docs/design.md, "Algorithm 1").
    Steering the vibration along alpha drives the COM straight at the target and leaves the
    orientation free (a partially stable law). With the COM at O it is the target's polar
    angle: Algorithm 1's theta = phi_g at r = 0.
    """
    return math.atan2(y_target - y, x_target - x)
