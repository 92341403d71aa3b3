"""The cyclic motion's steering (ours; docs/cyclic.md): the kick's sign, and from the kick
on the shaft aimed by the object's orientation and the COM's bearing in the body, not by
phi_hat.

In the cyclic motion the object turns rigidly about the contact (friction locks the orbit
to the spin, phidot = psidot), so r-hat is fixed in the body: phi = psi + c with c the
COM's body-fixed bearing, constant while the contact does not slide across the body
(the radial creep of the circle moves the COM along r-hat, leaving c unchanged). What
breaks the circle is the shaft's jitter, which the patch torsion couples into the object
(+-1 deg of dither at 5 Hz turns the disk's +0.09 mm/s outward drift at 11 mm into -0.27
mm/s inward; a constant offset of 5 deg does nothing). psi_hat is about five times finer
than phi_hat at a radius of 11 mm (0.47 deg a frame against 0.56 mm / 11 mm = 2.9 deg),
so the shaft follows psi_hat + c_bar, with c_bar the mean of wrap(phi_hat - psi_hat)
over about ``body_bearing_window_s``; the pose filter's psi, predicted to each command,
moves the aim smoothly between frames. Angles [rad]; ``params`` is a ControllerParams.
"""

from __future__ import annotations

import math

from vfm_drake.physics.angles import wrap_to_pi
from vfm_drake.physics.jit import jitable


@jitable
def bearing_start(phi: float, psi: float) -> float:
    """c_bar [rad] from one estimate: the COM's bearing phi_hat - psi_hat in the body."""
    return wrap_to_pi(phi - psi)


@jitable
def bearing_update(bearing: float, phi: float, psi: float, params) -> float:
    """c_bar [rad] after one supervisor period: the exponential average of
    wrap(phi_hat - psi_hat) with time constant body_bearing_window_s."""
    gain = params.period_s / params.body_bearing_window_s
    return wrap_to_pi(bearing + gain * wrap_to_pi(phi - psi - bearing))


@jitable
def rotation_aim(psi: float, bearing: float, theta: float) -> float:
    """The shaft's absolute direction [rad]: theta from r-hat, r-hat's direction being
    psi_hat + c_bar."""
    return psi + bearing + theta


@jitable
def kick_sign(psi: float, psi_goal: float, params) -> float:
    """+1 as the paper; with kick_short_way the sign that turns the object the short way
    from psi_hat to psi_g."""
    towards = wrap_to_pi(psi_goal - psi)
    if params.kick_short_way and towards != 0.0:
        return params.kick_spin_sign * math.copysign(1.0, towards)
    return 1.0
