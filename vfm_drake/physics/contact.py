"""Stick-slip at the VFM contact patch, solved at the velocity level in a discrete step.

Model (eqs. 6-10 plus the patch torsion of DESIGN.md section 3). The object's COM is at
p = (x, y) in frame O, the contact at O's origin. Over one step h:

- normal load f_N = f_b + f_n + M g + f_d(r), eq. 6, with f_d = M g r / r_d (eq. 7; equal
  to the shape-split form, tests/test_objects.py). f_N <= 0 is a flight phase: the finger
  neither pushes nor rubs the object.
- the vibration force f_v along the shaft direction alpha acts at O (eq. 3).
- friction acts at O on the contact's generalised slip velocity
  u = (v_O, rho (psidot - alphadot)): the in-plane velocity of the object's material point
  over O, and its spin relative to the patch, which turns with the shaft at alphadot.
  The patch's ellipsoidal limit surface of torsional radius rho makes the admissible
  friction impulses a disc lambda = (L_x, L_y, L_tau / rho), |lambda| <= mu f_N h.

Stick is a constraint, not a force: each step first asks for the impulse that makes
u = 0 at the end of the step. If it lies within the static cone |lambda| <= mu_s f_N h the
contact sticks exactly; otherwise it slides and the impulse is the maximum-dissipation one
on the mu_k cone, antiparallel to the end-of-step slip velocity. With the Delassus operator
W = P / M + g g^T / I, g = (y, -x, rho), the sliding impulse is lambda = -(W + k 1)^-1 u*
with k > 0 chosen so |lambda| = mu_k f_N h (Newton's method on 1/|lambda|, bracketed).
This is the discrete Coulomb law of Stewart-Trinkle/Anitescu-Potra time stepping for one
contact; no regularisation, so a sub-threshold vibration leaves the object exactly still. As h -> 0
this is Coulomb's law with static friction: a contact at rest stays at rest while the push
is within mu_s f_N, and a sliding one is caught by static friction once it has slowed to
within O(h) of rest.
"""

from __future__ import annotations

import math

from vfm_drake.physics.thin_object import STANDARD_GRAVITY_M_S2, ThinObject


def delassus_shifted_solve(k, b1, b2, b3, x, y, mass, inertia, rho):
    """(W + k 1)^-1 b for the contact's Delassus operator W = P / M + g g^T / I,
    g = (y, -x, rho), P = diag(1, 1, 0), and a shift k > 0: Sherman-Morrison on the
    diagonal part diag(1/M + k, 1/M + k, k)."""
    ai = 1.0 / (1.0 / mass + k)
    ki = 1.0 / k
    d1, d2, d3 = b1 * ai, b2 * ai, b3 * ki
    f = (y * d1 - x * d2 + rho * d3) / (inertia + (x * x + y * y) * ai + rho * rho * ki)
    return d1 - y * ai * f, d2 + x * ai * f, d3 - rho * ki * f


def solve_friction(ux: float, uy: float, ut: float, x: float, y: float, mass: float,
                   inertia: float, rho: float, stick_limit: float,
                   slide_limit: float) -> tuple[float, float, float, bool]:
    """Friction impulse at the contact for one step.

    Args:
        ux, uy, ut: the slip velocity u* the contact would have at the end of the step
            without friction [m/s] (ut = rho * relative spin).
        x, y: COM position in O [m] (the lever arm of the contact).
        mass, inertia: object mass [kg] and rotational inertia about the COM [kg m^2].
        rho: torsional radius of the patch [m].
        stick_limit: largest impulse norm static friction can give this step [N s].
        slide_limit: impulse norm of kinetic friction this step [N s].

    Returns:
        (L_x, L_y, L_t, stuck): force impulse [N s] in O, scaled torsion impulse
        L_t = torque impulse / rho [N s], and whether the contact sticks.
    """
    # Impulse that brings u to zero: W lam = -u*, solved with W's structure.
    s = -ut * inertia / rho  # s = g . lam, from W's third row
    l1 = -mass * (ux + y * s / inertia)
    l2 = -mass * (uy - x * s / inertia)
    l3 = (s - y * l1 + x * l2) / rho
    norm = math.sqrt(l1 * l1 + l2 * l2 + l3 * l3)
    if norm <= stick_limit:
        return l1, l2, l3, True
    if slide_limit <= 0.0:
        return 0.0, 0.0, 0.0, False
    u_norm = math.sqrt(ux * ux + uy * uy + ut * ut)
    # |(W + k)^-1 u| lies between |u| / (w_max + k) and |u| / k: a bracket for k.
    w_max = 1.0 / mass + (x * x + y * y + rho * rho) / inertia
    k_lo = max(u_norm / slide_limit - w_max, 0.0)
    k_hi = u_norm / slide_limit
    k = k_hi
    for _ in range(60):
        m1, m2, m3 = delassus_shifted_solve(k, ux, uy, ut, x, y, mass, inertia, rho)
        norm = math.sqrt(m1 * m1 + m2 * m2 + m3 * m3)
        if abs(norm - slide_limit) <= 1e-12 * slide_limit:
            break
        if norm > slide_limit:
            k_lo = k
        else:
            k_hi = k
        q1, q2, q3 = delassus_shifted_solve(k, m1, m2, m3, x, y, mass, inertia, rho)
        slope = (m1 * q1 + m2 * q2 + m3 * q3) / (norm * norm * norm)  # d(1/|lam|)/dk
        k_next = k + (1.0 / slide_limit - 1.0 / norm) / slope
        k = k_next if k_lo < k_next < k_hi else 0.5 * (k_lo + k_hi)
    return -m1, -m2, -m3, False


class ContactLaw:
    """What every contact law of the VFM shares: the object, the step, the friction
    coefficients, the mean normal load f_b + M g + f_d(r) of eqs. 6-7, and the drop test.

    A law's ``wrench(x, y, psi, vx, vy, w, <drive>, alpha, alpha_rate)`` maps the object's
    state at the start of a step, the ERM's drive and the shaft's angle and rate to the
    mean contact wrench over the step, which the planar plant then integrates with the
    same step (vfm_drake.physics.planar_body.step_planar_body).
    """

    __slots__ = ("object", "h", "mass", "inertia", "rho", "mu_s", "mu_k", "base_load",
                 "tilt_gain")

    def __init__(self, thin_object: ThinObject, contact, time_step_s: float):
        self.object = thin_object
        self.h = time_step_s
        self.mass = thin_object.mass_kg
        self.inertia = thin_object.rotational_inertia_kg_m2
        self.rho = contact.torsion_radius_m
        self.mu_s = contact.static_friction
        self.mu_k = contact.kinetic_friction
        weight = self.mass * STANDARD_GRAVITY_M_S2
        self.base_load = contact.grip_force_n + weight  # f_b + M g
        self.tilt_gain = weight / contact.finger_radius_m  # f_d = tilt_gain * r

    def in_contact(self, x: float, y: float, psi: float) -> bool:
        """Whether the contact point (O's origin) lies inside the object's outline."""
        return self.object.contains_B(*self.object.contact_point_B(x, y, psi))

    def mean_load(self, r: float) -> float:
        """f_b + M g + f_d(r) [N] (eqs. 6-7 without the vibration) at COM distance r [m]."""
        return self.base_load + self.tilt_gain * r

    def free_slip(self, x, y, vx, vy, w, fx, fy, alpha_rate):
        """The contact's slip velocity u* = (v_O, rho (psidot - alphadot)) at the end of the
        step if only the push (fx, fy) [N] at O acted, and that push's torque about the
        COM, (p_O - p_Com) x F. Returns (tau, ux, uy, ut)."""
        h = self.h
        tau = y * fx - x * fy
        w1 = w + h * tau / self.inertia
        return (tau, vx + h * fx / self.mass + w1 * y, vy + h * fy / self.mass - w1 * x,
                self.rho * (w1 - alpha_rate))

    def mean_wrench(self, x, y, fx, fy, tau, lx, ly, lt):
        """The step's mean wrench (F_x, F_y [N], tau [N m] about the COM) from the push at O
        and the friction impulse (lx, ly [N s] at O, lt = torque impulse / rho)."""
        inv_h = 1.0 / self.h
        return (fx + lx * inv_h, fy + ly * inv_h,
                tau + (y * lx - x * ly + self.rho * lt) * inv_h)


class CycleContactLaw(ContactLaw):
    """The cycle-resolved stick-slip law of this module; its drive is the ERM's
    instantaneous force (f_v, f_n)."""

    __slots__ = ()

    def normal_load(self, r: float, f_n: float) -> float:
        """f_N of eq. 6 [N] at COM distance r [m], clipped at zero (a flight phase)."""
        return max(0.0, self.base_load + f_n + self.tilt_gain * r)

    def wrench(self, x, y, psi, vx, vy, w, f_v, f_n, alpha, alpha_rate):
        """Mean contact wrench over one step.

        Args:
            x, y, psi, vx, vy, w: object state at the step's start (COM in O [m], [rad],
                [m/s], [rad/s]).
            f_v, f_n: ERM forces [N] (eqs. 3-4) held over the step.
            alpha, alpha_rate: shaft direction in O [rad] and its rate [rad/s].

        Returns:
            (F_x, F_y, tau): force on the object [N] in O and torque about the COM [N m];
            zero when the object has left the contact (dropped) or in a flight phase.
        """
        r = math.hypot(x, y)
        # The contact is at distance r from the COM: inside the inscribed circle there is
        # no need to locate it in the outline.
        if r > self.object.inradius_m and not self.in_contact(x, y, psi):
            return 0.0, 0.0, 0.0
        f_normal = self.normal_load(r, f_n)
        if f_normal <= 0.0:
            return 0.0, 0.0, 0.0
        fx = f_v * math.cos(alpha)
        fy = f_v * math.sin(alpha)
        tau, ux, uy, ut = self.free_slip(x, y, vx, vy, w, fx, fy, alpha_rate)
        limit = f_normal * self.h
        lx, ly, lt, _ = solve_friction(ux, uy, ut, x, y, self.mass, self.inertia, self.rho,
                                       self.mu_s * limit, self.mu_k * limit)
        return self.mean_wrench(x, y, fx, fy, tau, lx, ly, lt)


def slip_threshold_frequency_hz(thin_object: ThinObject, contact, erm, r_m: float = 0.0) -> float:
    """The lowest motor frequency [Hz] at which eq. 9 holds at some instant of the cycle,
    for the COM at distance r_m [m] from the contact:
    m l w^2 sqrt(1 + (k_n mu_s)^2) = mu_s (f_b + M g + f_d(r))."""
    weight = thin_object.mass_kg * STANDARD_GRAVITY_M_S2
    load = contact.grip_force_n + weight + weight * r_m / contact.finger_radius_m
    mu_s = contact.static_friction
    gain = erm.eccentric_moment_kg_m * math.sqrt(1.0 + (erm.normal_force_ratio * mu_s) ** 2)
    return math.sqrt(mu_s * load / gain) / (2.0 * math.pi)
