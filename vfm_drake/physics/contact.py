"""Stick-slip at the VFM contact patch, solved at the velocity level in a discrete step.

Model (eqs. 6-10 plus the patch torsion of docs/design.md, "Contact law"). The object's COM
is at p = (x, y) in frame O, the contact at O's origin. Over one step h:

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
from typing import NamedTuple

from vfm_drake.physics.jit import hypot, jitable
from vfm_drake.physics.normal_contact import normal_step, sleeve_law
from vfm_drake.physics.thin_object import STANDARD_GRAVITY_M_S2, ThinObject


@jitable
def delassus_shifted_solve(k, b1, b2, b3, x, y, mass, inertia, rho):
    """(W + k 1)^-1 b for the contact's Delassus operator W = P / M + g g^T / I,
    g = (y, -x, rho), P = diag(1, 1, 0), and a shift k > 0: Sherman-Morrison on the
    diagonal part diag(1/M + k, 1/M + k, k)."""
    ai = 1.0 / (1.0 / mass + k)
    ki = 1.0 / k
    d1, d2, d3 = b1 * ai, b2 * ai, b3 * ki
    f = (y * d1 - x * d2 + rho * d3) / (inertia + (x * x + y * y) * ai + rho * rho * ki)
    return d1 - y * ai * f, d2 + x * ai * f, d3 - rho * ki * f


@jitable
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


class ContactParams(NamedTuple):
    """What the contact kernels need, SI units. ``edges`` holds, per outline edge of the
    object in its body frame B, a point and the outward unit normal (ex, ey, nx, ny):
    tuples when interpreted, an (N, 4) array when compiled."""

    h: float                # the step [s]
    mass: float             # [kg]
    inertia: float          # about the COM [kg m^2]
    rho: float              # torsional radius of the patch [m]
    mu_s: float
    mu_k: float
    base_load: float        # f_b + M g [N]
    tilt_gain: float        # f_d / r = M g / r_d [N/m] (eq. 7)
    inradius: float         # [m]: the contact is inside the outline within it
    inradius_sq: float      # [m^2]
    circumradius_sq: float  # [m^2]: and outside beyond it
    edges: tuple
    # The normal law (vfm_drake.physics.normal_contact): its index in NORMAL_MODELS, the
    # sleeve's force K delta^n (K [N/m^n], n) and Hunt-Crossley dissipation [s/m], the
    # grip's stiffness [N/m] and damping [N s/m], and the rest gap [m] about which the
    # grip holds f_b.
    normal_model: int = 0
    pad_coefficient: float = 1.0
    pad_exponent: float = 1.0
    pad_dissipation: float = 0.0
    grip_stiffness: float = 0.0
    grip_damping: float = 0.0
    rest_gap: float = 0.0


def contact_params(thin_object: ThinObject, contact, time_step_s: float) -> ContactParams:
    """The kernels' view of an object on the contact of ``contact`` (ContactParams of the
    scenario), stepped at ``time_step_s`` [s]."""
    mass = thin_object.mass_kg
    weight = mass * STANDARD_GRAVITY_M_S2
    return ContactParams(
        h=time_step_s, mass=mass, inertia=thin_object.rotational_inertia_kg_m2,
        rho=contact.torsion_radius_m, mu_s=contact.static_friction,
        mu_k=contact.kinetic_friction, base_load=contact.grip_force_n + weight,
        tilt_gain=weight / contact.finger_radius_m, inradius=thin_object.inradius_m,
        # The outline test of ThinObject.contains_B, with its own precomputed numbers.
        inradius_sq=thin_object._inradius_sq, circumradius_sq=thin_object._circumradius_sq,
        edges=tuple(tuple(float(v) for v in edge) for edge in thin_object._edges),
        **normal_fields(contact, contact.grip_force_n + weight))


def normal_fields(contact, base_load: float) -> dict:
    """ContactParams' normal-law fields for the scenario's ``contact`` under the load
    f_b + M g = ``base_load`` [N]."""
    compliant = contact.normal_model == "compliant"
    coefficient, indent = sleeve_law(contact.pad_stiffness_n_m, contact.pad_force_exponent,
                                     base_load)
    return dict(normal_model=1 if compliant else 0, pad_coefficient=coefficient,
                pad_exponent=contact.pad_force_exponent,
                pad_dissipation=contact.pad_dissipation_s_m,
                grip_stiffness=contact.grip_stiffness_n_m,
                grip_damping=contact.grip_damping_n_s_m,
                rest_gap=-indent if compliant else 0.0)


@jitable
def in_contact(x, y, psi, p):
    """Whether the contact point (O's origin) lies inside the outline (boundary counts),
    for the COM at (x, y) [m] in O and orientation psi [rad]: ThinObject.contains_B of
    ThinObject.contact_point_B."""
    c, s = math.cos(psi), math.sin(psi)
    qx, qy = -(c * x + s * y), -(-s * x + c * y)
    rr = qx * qx + qy * qy
    if rr <= p.inradius_sq:
        return True
    if rr > p.circumradius_sq:
        return False
    for k in range(len(p.edges)):
        edge = p.edges[k]
        if (qx - edge[0]) * edge[2] + (qy - edge[1]) * edge[3] > 0.0:
            return False
    return True


@jitable
def free_slip(x, y, vx, vy, w, fx, fy, alpha_rate, p):
    """The contact's slip velocity u* = (v_O, rho (psidot - alphadot)) at the end of the
    step if only the push (fx, fy) [N] at O acted, and that push's torque about the COM,
    (p_O - p_Com) x F. Returns (tau, ux, uy, ut)."""
    h = p.h
    tau = y * fx - x * fy
    w1 = w + h * tau / p.inertia
    return (tau, vx + h * fx / p.mass + w1 * y, vy + h * fy / p.mass - w1 * x,
            p.rho * (w1 - alpha_rate))


@jitable
def mean_wrench(x, y, fx, fy, tau, lx, ly, lt, p):
    """The step's mean wrench (F_x, F_y [N], tau [N m] about the COM) from the push at O
    and the friction impulse (lx, ly [N s] at O, lt = torque impulse / rho)."""
    inv_h = 1.0 / p.h
    return (fx + lx * inv_h, fy + ly * inv_h,
            tau + (y * lx - x * ly + p.rho * lt) * inv_h)


@jitable
def normal_load(r, f_n, p):
    """f_N of eq. 6 [N] at COM distance r [m] under the ERM's normal force f_n [N],
    clipped at zero (a flight phase)."""
    return max(0.0, p.base_load + f_n + p.tilt_gain * r)


@jitable
def on_outline(x, y, psi, r, p):
    """in_contact for the COM at distance r = |(x, y)| [m]: inside the inscribed circle
    there is no need to locate the contact in the outline."""
    return r <= p.inradius or in_contact(x, y, psi, p)


@jitable
def friction_wrench(x, y, vx, vy, w, f_v, f_normal, cos_alpha, sin_alpha, alpha_rate, p):
    """The step's mean wrench (F_x, F_y, tau) under the normal load f_normal > 0 [N]: the
    push f_v [N] along alpha at O and the friction impulse of solve_friction."""
    fx = f_v * cos_alpha
    fy = f_v * sin_alpha
    tau, ux, uy, ut = free_slip(x, y, vx, vy, w, fx, fy, alpha_rate, p)
    limit = f_normal * p.h
    lx, ly, lt, _ = solve_friction(ux, uy, ut, x, y, p.mass, p.inertia, p.rho,
                                   p.mu_s * limit, p.mu_k * limit)
    return mean_wrench(x, y, fx, fy, tau, lx, ly, lt, p)


@jitable
def cycle_wrench(x, y, psi, vx, vy, w, f_v, f_n, cos_alpha, sin_alpha, alpha_rate, p):
    """Mean contact wrench of the cycle-resolved law over one step.

    Args:
        x, y, psi, vx, vy, w: object state at the step's start (COM in O [m], [rad],
            [m/s], [rad/s]).
        f_v, f_n: ERM forces [N] (eqs. 3-4) held over the step.
        cos_alpha, sin_alpha, alpha_rate: the shaft direction alpha in O (its cosine and
            sine, computed once per shaft move) and its rate [rad/s].
        p: ContactParams.

    Returns:
        (F_x, F_y, tau): force on the object [N] in O and torque about the COM [N m];
        zero when the object has left the contact (dropped) or in a flight phase.
    """
    r = hypot(x, y)
    if not on_outline(x, y, psi, r, p):
        return 0.0, 0.0, 0.0
    f_normal = normal_load(r, f_n, p)
    if f_normal <= 0.0:
        return 0.0, 0.0, 0.0
    return friction_wrench(x, y, vx, vy, w, f_v, f_normal, cos_alpha, sin_alpha,
                           alpha_rate, p)


@jitable
def compliant_cycle_wrench(x, y, psi, vx, vy, w, gap, gap_rate, f_v, f_n, pad_z, pad_rate,
                           cos_alpha, sin_alpha, alpha_rate, p):
    """cycle_wrench with the normal load of vfm_drake.physics.normal_contact.normal_step.

    Args: as cycle_wrench's, plus the normal state (gap [m], gap_rate [m/s]) and the pad's
    motion (pad_z [m], pad_rate [m/s], pad_motion); ``p``: ContactParams.

    Returns:
        (F_x, F_y, tau, gap, gap_rate): the step's mean wrench and the normal state at its
        end. In a flight the wrench is the inertial force f_v of the pad's frame alone,
        which acts at the COM (the object keeps its velocity in the gripper's frame while
        the pad moves on under it); zero once the object has left the contact (dropped:
        the object is gone, its normal state unchanged).
    """
    r = hypot(x, y)
    if not on_outline(x, y, psi, r, p):
        return 0.0, 0.0, 0.0, gap, gap_rate
    f_normal, gap, gap_rate = normal_step(
        gap, gap_rate, p.base_load + p.tilt_gain * r, f_n, pad_z, pad_rate, p.h, p.mass,
        p.pad_coefficient, p.pad_exponent, p.pad_dissipation, p.grip_stiffness,
        p.grip_damping, p.rest_gap)
    if f_normal <= 0.0:  # a flight: only the pad frame's inertial force, at the COM
        return f_v * cos_alpha, f_v * sin_alpha, 0.0, gap, gap_rate
    fx, fy, tau = friction_wrench(x, y, vx, vy, w, f_v, f_normal, cos_alpha, sin_alpha,
                                  alpha_rate, p)
    return fx, fy, tau, gap, gap_rate


class ContactLaw:
    """What every contact law of the VFM shares: the object, the step, and the kernels'
    parameters (``params``, a ContactParams).

    A law's ``wrench(x, y, psi, vx, vy, w, <drive>, alpha, alpha_rate)`` maps the object's
    state at the start of a step, the ERM's drive and the shaft's angle and rate to the
    mean contact wrench over the step, which the planar plant then integrates with the
    same step (vfm_drake.physics.planar_body.step_planar_body). ``fidelity`` names the
    law ("cycle" or "averaged", as simulation.fidelity does).
    """

    __slots__ = ("object", "h", "params")
    fidelity = ""

    def __init__(self, thin_object: ThinObject, contact, time_step_s: float):
        self.object = thin_object
        self.h = time_step_s
        self.params = contact_params(thin_object, contact, time_step_s)

    def mean_load(self, r: float) -> float:
        """f_b + M g + f_d(r) [N] (eqs. 6-7 without the vibration) at COM distance r [m]."""
        return self.params.base_load + self.params.tilt_gain * r


class CycleContactLaw(ContactLaw):
    """The cycle-resolved stick-slip law of this module; its drive is the ERM's
    instantaneous force (f_v, f_n)."""

    __slots__ = ()
    fidelity = "cycle"

    def normal_load(self, r: float, f_n: float) -> float:
        """f_N of eq. 6 [N] at COM distance r [m], clipped at zero (a flight phase)."""
        return normal_load(r, f_n, self.params)

    def wrench(self, x, y, psi, vx, vy, w, f_v, f_n, alpha, alpha_rate):
        """cycle_wrench with this law's parameters, for the shaft at alpha [rad]."""
        return cycle_wrench(x, y, psi, vx, vy, w, f_v, f_n, math.cos(alpha), math.sin(alpha),
                            alpha_rate, self.params)


def slip_threshold_frequency_hz(thin_object: ThinObject, contact, erm, r_m: float = 0.0) -> float:
    """The lowest motor frequency [Hz] at which eq. 9 holds at some instant of the cycle,
    for the COM at distance r_m [m] from the contact:
    m l w^2 sqrt(1 + (k_n mu_s)^2) = mu_s (f_b + M g + f_d(r))."""
    weight = thin_object.mass_kg * STANDARD_GRAVITY_M_S2
    load = contact.grip_force_n + weight + weight * r_m / contact.finger_radius_m
    mu_s = contact.static_friction
    gain = erm.eccentric_moment_kg_m * math.sqrt(1.0 + (erm.normal_force_ratio * mu_s) ** 2)
    return math.sqrt(mu_s * load / gain) / (2.0 * math.pi)
