"""StickSlipContact and its kernel alone: the discrete Coulomb law with patch torsion."""

import math

import numpy as np
import pytest

from vfm_drake.config import ContactParams
from vfm_drake.config.objects import OBJECT_CATALOGUE
from vfm_drake.physics.contact import CycleContactLaw, solve_friction
from vfm_drake.physics.thin_object import STANDARD_GRAVITY_M_S2
from vfm_drake.systems.stick_slip_contact import StickSlipContact

H = 5e-5


def delassus(x, y, mass, inertia, rho):
    g = np.array([y, -x, rho])
    return np.diag([1 / mass, 1 / mass, 0.0]) + np.outer(g, g) / inertia


def test_friction_solution_is_coulomb_with_maximum_dissipation():
    """Against an independent dense computation: a stuck contact ends the step with zero
    slip; a sliding one gets an impulse of norm mu_k f_N h antiparallel to its end slip."""
    rng = np.random.default_rng(1)
    mass, inertia, rho = 0.05, 2e-4, 0.005
    stuck_seen = slid_seen = 0
    for _ in range(3000):
        x, y = rng.normal(scale=0.05, size=2)
        u = rng.normal(scale=0.01, size=3) * 10 ** rng.uniform(-3, 1, 3)
        limit = abs(rng.normal()) * 1e-4 * 10 ** rng.uniform(-2, 2)
        lx, ly, lt, stuck = solve_friction(*u, x, y, mass, inertia, rho, limit, limit)
        lam = np.array([lx, ly, lt])
        end_slip = u + delassus(x, y, mass, inertia, rho) @ lam
        if stuck:
            stuck_seen += 1
            assert np.allclose(end_slip, 0.0, atol=1e-12)
            assert np.linalg.norm(lam) <= limit * (1 + 1e-12)
        else:
            slid_seen += 1
            assert np.linalg.norm(lam) == pytest.approx(limit, rel=1e-9)
            cosine = -lam @ end_slip / np.linalg.norm(lam) / np.linalg.norm(end_slip)
            assert cosine == pytest.approx(1.0, abs=1e-9)
    assert stuck_seen > 100 and slid_seen > 100


def fixed_contact(name="disk", x=0.0, y=0.0, psi=0.0, v=(0.0, 0.0, 0.0), f_v=0.0, f_n=0.0,
                  alpha=0.0, alpha_rate=0.0):
    system = StickSlipContact(OBJECT_CATALOGUE[name], ContactParams(), H)
    context = system.CreateDefaultContext()
    system.GetInputPort("vibration_force").FixValue(context, [f_v, f_n])
    system.GetInputPort("shaft_state").FixValue(context, [alpha, alpha_rate])
    system.GetInputPort("object_cartesian_state").FixValue(context, [x, y, psi, *v])
    return system.GetOutputPort("contact_wrench").Eval(context)


def test_static_friction_holds_below_the_limit():
    """|f_v| <= mu_s f_N: the wrench cancels the push exactly (stick)."""
    contact, disk = ContactParams(), OBJECT_CATALOGUE["disk"]
    load = contact.grip_force_n + disk.mass_kg * STANDARD_GRAVITY_M_S2
    wrench = fixed_contact(f_v=0.99 * contact.static_friction * load, alpha=0.7)
    assert wrench == pytest.approx([0.0, 0.0, 0.0], abs=1e-12)


def test_slip_above_the_limit_leaves_the_kinetic_difference():
    """|f_v| > mu_s f_N from rest: net force f_v - mu_k f_N along the push (eqs. 8, 10)."""
    contact, disk = ContactParams(), OBJECT_CATALOGUE["disk"]
    load = contact.grip_force_n + disk.mass_kg * STANDARD_GRAVITY_M_S2
    f_v = 1.2 * contact.static_friction * load
    alpha = 0.7
    wrench = fixed_contact(f_v=f_v, alpha=alpha)
    net = f_v - contact.kinetic_friction * load
    assert wrench == pytest.approx([net * math.cos(alpha), net * math.sin(alpha), 0.0],
                                   rel=1e-9, abs=1e-12)


def test_normal_load_includes_the_tilt_force():
    """Eqs. 6-7: f_N = f_b + f_n + M g + M g r / r_d."""
    contact, card = ContactParams(), OBJECT_CATALOGUE["card"]
    law = CycleContactLaw(card, contact, H)
    weight = card.mass_kg * STANDARD_GRAVITY_M_S2
    r, f_n = 0.02, -0.1
    assert law.normal_load(r, f_n) == pytest.approx(
        contact.grip_force_n + f_n + weight + weight * r / contact.finger_radius_m)
    assert law.normal_load(0.0, -10.0) == 0.0


def test_flight_phase_and_drop_give_no_wrench():
    # f_n pulls the finger off the object: no push, no friction.
    assert fixed_contact(f_v=0.5, f_n=-5.0) == pytest.approx([0.0, 0.0, 0.0])
    # The ruler is 20 mm wide: with its COM 15 mm along -y of O the contact is outside.
    assert fixed_contact("ruler", y=-0.015, f_v=0.5) == pytest.approx([0.0, 0.0, 0.0])


def test_patch_torsion_resists_spin_with_the_limit_surface_torque():
    """A spinning object over the contact (COM at O) under pure torsional slip gets the full
    torsional friction mu_k f_N rho opposing the spin relative to the shaft."""
    contact, disk = ContactParams(), OBJECT_CATALOGUE["disk"]
    load = contact.grip_force_n + disk.mass_kg * STANDARD_GRAVITY_M_S2
    wrench = fixed_contact(v=(0.0, 0.0, 2.0), alpha_rate=0.5)
    torque = contact.kinetic_friction * load * contact.torsion_radius_m
    assert wrench == pytest.approx([0.0, 0.0, -torque], rel=1e-9, abs=1e-12)
    # The same spin relative to a shaft turning with it: nothing to resist.
    assert fixed_contact(v=(0.0, 0.0, 2.0), alpha_rate=2.0) == pytest.approx([0, 0, 0],
                                                                              abs=1e-12)
    # A fast slide lubricates the spin: the torque drops to about mu f_N rho^2 w / v.
    w, v = 2.0, 0.05
    wrench = fixed_contact(v=(v, 0.0, w))
    assert -wrench[2] == pytest.approx(
        contact.kinetic_friction * load * contact.torsion_radius_m ** 2 * w / v, rel=0.02)
