"""The object's motion along the grasp axis: a compliant, unilateral pad contact.

The quasi-static law (vfm_drake.physics.contact.normal_load) takes eq. 6's normal load
f_N = f_b + f_n + M g + f_d as given and clips it at zero. Here the load comes from the
object's normal dynamics instead (``contact.normal_model: compliant``; docs/multibody.md).

Frame and coordinate. The pad is the ERM-driven tip of the VFM; the in-plane law reads
eqs. 3-4 as the force the vibration exerts on the object in the pad's frame (the pad's
acceleration times M: f_v - f_k drives the object relative to a pad that is fixed in
that frame). In the same frame the object's normal coordinate is the gap g [m] between
its face and the pad's undeformed surface (> 0 apart, < 0 the sleeve indented by
delta = -g), positive away from the pad. Newton along +g:

    M g'' = f_c(delta, delta') - f_n - (f_b + M g + f_d(r)) - k_g (g - g_0 + z_p) - c_g (g' + z_p')

- f_n is eq. 4 with our spin sense (vfm_drake.physics.erm): in the pad's frame the
  inertial force of a pad accelerating towards the object at f_n / M;
- z_p, z_p' are the pad's own harmonic motion towards the object, z_p = -f_n / (M w^2):
  the grip's spring is fixed to the gripper, not to the pad (pad_motion);
- the grip (the passive roller-ball finger on its gripper jaw) holds the preload f_b
  through a stiffness k_g and damping c_g about the rest gap g_0 = -(f_b + M g) / k_c;
  M g and eq. 7's tilt couple f_d(r) press the object onto the pad as in eq. 6 (the tilt
  is quasi-static: the object's tilt is no DOF);
- the pad's sleeve is a Hunt-Crossley contact, f_c = K delta^n (1 + d delta') when
  indented and >= 0 (it pushes, never pulls): n = 1 is Drake's compliant point contact,
  1.5 Hertz's sphere, 2 a hydroelastic sphere on a plane (F = pi E delta^2), K set so that
  the tangent stiffness at the rest load F_0 = f_b + M g is k_c (sleeve_law). The object
  separates (a flight) when f_c reaches zero and impacts on landing, with a restitution
  set by the dissipation d.

With a rigid sleeve and a soft grip (k_c -> inf, k_g -> 0) this is eq. 6 whenever the
object stays on the pad. A compliant sleeve has a bounce frequency sqrt(k_c / M) / (2 pi)
(114 Hz for the disk on the default sleeve): below it the object follows the pad and the
load swings with f_n as in eq. 6; above it the object cannot follow, the pad indents it
by its own motion, and the load swings by about -(k_c / (M w^2)) f_n: against f_n, so
that the drift reverses (docs/multibody.md). A load that would turn negative lifts the
object.

Step. Over a step h the spring and damping terms are implicit in the end-of-step gap rate
(unconditionally stable for any stiffness), linearised at the step's start: the tangent
stiffness n K delta_0^(n-1) and the Hunt-Crossley damping K delta_0^n d. The contact is
active when the free motion would indent the sleeve at the end of the step and then
pushes with the force it has there; the friction of the step sees that force as its
normal load.
"""

from __future__ import annotations

import math

from vfm_drake.physics.jit import jitable

# contact.normal_model as the kernels see it (ContactParams.normal_model): the index in
# vfm_drake.config.schema.NORMAL_MODELS. vfm_drake.physics.contact.compliant_cycle_wrench
# is the cycle law with this normal load.
QUASI_STATIC, COMPLIANT = 0, 1


@jitable
def pad_motion(eccentric_moment, normal_force_ratio, speed, phase, mass):
    """The pad's displacement z_p [m] and velocity z_p' [m/s] towards the object: the
    harmonic motion whose acceleration times ``mass`` M [kg] is eq. 4's
    f_n = -k_n m l w^2 sin(vartheta) at a steady rotor speed w [rad/s] and phase vartheta
    [rad] (vfm_drake.physics.erm.vibration_forces): z_p = k_n (m l / M) sin(vartheta),
    z_p' = k_n (m l / M) w cos(vartheta). Its amplitude does not depend on w."""
    amplitude = normal_force_ratio * eccentric_moment / mass
    return amplitude * math.sin(phase), amplitude * speed * math.cos(phase)


@jitable
def normal_step(gap, gap_rate, load, f_n, pad_z, pad_rate, h, mass, coefficient, exponent,
                dissipation, grip_stiffness, grip_damping, rest_gap):
    """One step of the object's normal motion.

    Args:
        gap, gap_rate: g [m] and g' [m/s] at the step's start (see the module).
        load: f_b + M g + f_d(r) [N], pressing the object onto the pad.
        f_n: eq. 4's normal force [N] (positive: the pad accelerates into the object).
        pad_z, pad_rate: the pad's displacement [m] and velocity [m/s] (pad_motion).
        h: the step [s]; mass [kg]; the sleeve's elastic force K delta^n: coefficient K
        [N/m^n] and exponent n (sleeve_law); dissipation d [s/m];
        grip_stiffness k_g [N/m]; grip_damping c_g [N s/m]; rest_gap g_0 [m], where
        the grip's spring holds exactly f_b.

    Returns:
        (f_c, gap, gap_rate): the pad's contact force over the step [N] (>= 0) and the
        state at its end.
    """
    push = (-f_n - load - grip_stiffness * (gap - rest_gap + pad_z) - grip_damping * pad_rate)
    grip_implicit = h * (grip_stiffness * h + grip_damping)
    free_rate = (mass * gap_rate + h * push) / (mass + grip_implicit)
    if gap + h * free_rate >= 0.0:  # the sleeve is not indented at the end: no contact
        return 0.0, gap + h * free_rate, free_rate
    indent = -gap if gap < 0.0 else 0.0
    elastic = coefficient * indent ** exponent
    tangent = exponent * coefficient * indent ** (exponent - 1.0)
    damping = elastic * dissipation
    rate = ((mass * gap_rate + h * (push + elastic))
            / (mass + grip_implicit + h * (tangent * h + damping)))
    force = elastic - (tangent * h + damping) * rate
    if force <= 0.0:  # Hunt-Crossley never pulls: the object lifts off the sleeve
        return 0.0, gap + h * free_rate, free_rate
    return force, gap + h * rate, rate


@jitable
def sleeve_law(stiffness: float, exponent: float, load: float) -> tuple[float, float]:
    """(K [N/m^n], rest indentation [m]) of the sleeve K delta^n whose tangent stiffness
    under ``load`` [N] is ``stiffness`` [N/m]: delta_0 = n F_0 / k_c, K = F_0 / delta_0^n."""
    indent = exponent * load / stiffness
    return load / indent ** exponent, indent
