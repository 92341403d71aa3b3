"""PolarObjectPlant alone: eqs. 11-13 integrated in Cartesian form."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from vfm_drake.config import InitialState
from vfm_drake.config.objects import OBJECT_CATALOGUE
from vfm_drake.physics.planar_body import cartesian_state, polar_state
from vfm_drake.plants.polar_object_plant import PolarObjectPlant

H = 1e-4


def simulate(wrench, seconds, initial=InitialState(), name="card"):
    obj = OBJECT_CATALOGUE[name]
    plant = PolarObjectPlant(obj, H, initial)
    simulator = Simulator(plant)
    context = simulator.get_mutable_context()
    plant.GetInputPort("contact_wrench").FixValue(context, wrench)
    simulator.AdvanceTo(seconds)
    return plant, context, obj


def test_constant_force_gives_uniform_acceleration():
    f = np.array([0.01, -0.02])
    plant, context, obj = simulate([*f, 0.0], 1.0)
    x, y = plant.GetOutputPort("object_cartesian_state").Eval(context)[:2]
    exact = 0.5 * f / obj.mass_kg * 1.0 ** 2
    # Symplectic Euler sums h^2 a (1 + 2 + ... + n) = exact (1 + h / T): first order in h.
    assert [x, y] == pytest.approx(exact * (1 + H / 1.0), rel=1e-9)


def test_polar_output_matches_the_cartesian_state_and_handles_the_origin():
    initial = InitialState(r_m=0.01, phi_rad=2.0, psi_rad=0.3, rdot_m_s=0.002,
                           phidot_rad_s=0.5, psidot_rad_s=-0.2)
    plant = PolarObjectPlant(OBJECT_CATALOGUE["card"], H, initial)
    context = plant.CreateDefaultContext()
    assert plant.GetOutputPort("object_state").Eval(context) == pytest.approx(
        [0.01, 2.0, 0.3, 0.002, 0.5, -0.2])
    assert polar_state(0.0, 0.0, 0.1, 0.003, -0.004, 0.2) == pytest.approx(
        (0.0, 0.0, 0.1, 0.005, 0.0, 0.2))
    assert polar_state(*cartesian_state(0.02, -3.0, 1.0, 0.1, 0.2, 0.3)) == pytest.approx(
        (0.02, -3.0, 1.0, 0.1, 0.2, 0.3))


def test_force_at_the_contact_conserves_angular_momentum_about_o():
    """A force at O has no moment about O, so I psidot + M (p x v) is constant; the torque
    about the COM has the physical sign -r F sin(theta), not eq. 13's printed +."""
    obj = OBJECT_CATALOGUE["card"]
    x, y = 0.02, 0.01
    force = np.array([0.03, 0.05])
    torque_about_com = y * force[0] - x * force[1]  # (p_O - p) x F
    r, phi = math.hypot(x, y), math.atan2(y, x)
    theta = math.atan2(force[1], force[0]) - phi
    assert torque_about_com == pytest.approx(-r * np.linalg.norm(force) * math.sin(theta))
    plant = PolarObjectPlant(obj, H, InitialState(r_m=r, phi_rad=phi))
    context = plant.CreateDefaultContext()
    plant.GetInputPort("contact_wrench").FixValue(context, [*force, torque_about_com])
    state = plant.GetOutputPort("object_cartesian_state").Eval(context)
    # One step with the wrench of a force at the initial O lever arm: L_O is unchanged.
    simulator = Simulator(plant, context)
    simulator.AdvanceTo(H)
    s = plant.GetOutputPort("object_cartesian_state").Eval(context)
    angular_momentum = (obj.rotational_inertia_kg_m2 * s[5]
                        + obj.mass_kg * (s[0] * s[4] - s[1] * s[3]))
    assert state[5] == 0.0
    assert angular_momentum == pytest.approx(0.0, abs=1e-18)
