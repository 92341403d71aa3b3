"""The compliant normal law (vfm_drake.physics.normal_contact): rest, the quasi-static
limit of eq. 6, lift-off and impact, and its compiled and interpreted kernels alike."""

import math

import numpy as np
import pytest

from vfm_drake.config import load_scenario
from vfm_drake.config.objects import OBJECT_CATALOGUE
from vfm_drake.errors import InputError
from vfm_drake.physics.contact import CycleContactLaw, compliant_cycle_wrench
from vfm_drake.physics.erm import vibration_forces
from vfm_drake.physics.normal_contact import normal_step, pad_motion, sleeve_law

MASS = 0.078          # the disk [kg]
LOAD = 1.26           # its f_b + M g [N]


def run_normal(*, frequency_hz, amplitude, stiffness, dissipation, h, seconds,
               grip_stiffness=0.0, grip_damping=0.0, mass=MASS, load=LOAD, exponent=1.0):
    """The normal law under eq. 4's f_n at a steady rotor speed from rest: (times [s],
    contact forces [N], gaps [m], f_n [N])."""
    w = 2 * math.pi * frequency_hz
    coefficient, indent = sleeve_law(stiffness, exponent, load)
    rest = -indent
    gap, rate = rest, 0.0
    rows = []
    for i in range(int(round(seconds / h))):
        phase = w * i * h
        f_n = -amplitude * math.sin(phase)
        pad_z, pad_rate = pad_motion(amplitude / w ** 2, 1.0, w, phase, mass)
        force, gap, rate = normal_step(gap, rate, load, f_n, pad_z, pad_rate, h, mass,
                                       coefficient, exponent, dissipation, grip_stiffness,
                                       grip_damping, rest)
        rows.append((i * h, force, gap, f_n))
    return np.array(rows).T


@pytest.mark.parametrize("exponent", [1.0, 1.5, 2.0])
def test_at_rest_the_sleeve_carries_exactly_the_load(exponent):
    t, force, gap, _ = run_normal(frequency_hz=200, amplitude=0.0, stiffness=4e4,
                                  dissipation=2.0, h=6.25e-5, seconds=0.01,
                                  grip_stiffness=1e3, grip_damping=2.0, exponent=exponent)
    assert force == pytest.approx(LOAD, rel=1e-12)
    assert gap == pytest.approx(-exponent * LOAD / 4e4, rel=1e-12)


@pytest.mark.parametrize("exponent", [1.0, 1.5, 2.0])
def test_the_sleeves_tangent_stiffness_at_rest_is_k_c(exponent):
    coefficient, indent = sleeve_law(4e4, exponent, LOAD)
    e = 1e-7 * indent
    slope = coefficient * ((indent + e) ** exponent - (indent - e) ** exponent) / (2 * e)
    assert coefficient * indent ** exponent == pytest.approx(LOAD, rel=1e-12)
    assert slope == pytest.approx(4e4, rel=1e-6)


def test_a_stiff_sleeve_and_a_soft_grip_give_eq_6():
    """k_c -> inf, k_g -> 0: f_c = f_b + M g + f_n while the object stays on the pad."""
    t, force, gap, f_n = run_normal(frequency_hz=150, amplitude=0.8, stiffness=1e7,
                                    dissipation=2.0, h=5e-6, seconds=0.2)
    settled = t > 0.1
    # The quasi-static error is (w / w_n)^2 = 0.7 % of the swing; the initial ring-down of
    # a lightly damped bounce mode decays within 0.1 s.
    assert np.max(np.abs(force[settled] - (LOAD + f_n[settled]))) < 0.02 * 0.8
    assert np.all(force > 0.0)


def test_a_load_swing_beyond_the_static_load_lifts_the_object_and_it_lands_again():
    """Below the bounce frequency the pad's pull-back exceeds what the load can follow:
    flights (no force, the object off the sleeve) alternate with impacts."""
    t, force, gap, _ = run_normal(frequency_hz=60, amplitude=3.0, stiffness=4e4,
                                  dissipation=2.0, h=2e-5, seconds=0.3)
    settled = t > 0.1
    flying = force[settled] == 0.0
    assert np.all(force >= 0.0)  # a unilateral contact never pulls
    # Flights leave the sleeve (Hunt-Crossley lets go while still indented, when the
    # sleeve recovers slower than the object leaves: k delta (1 + d delta') <= 0).
    assert np.max(gap[settled]) > 1e-4
    assert 0.05 < np.mean(flying) < 0.95  # ... and end in impacts
    # The impacts are harder than the quasi-static peak f_b + M g + A would be.
    assert np.max(force[settled]) > LOAD + 3.0


@pytest.mark.parametrize("dissipation, restitution", [(0.0, (0.99, 1.01)), (2.0, (0.3, 0.95))])
def test_a_drop_on_the_sleeve_bounces_with_the_dissipations_restitution(dissipation,
                                                                        restitution):
    """No load, no vibration: an object arriving at 0.1 m/s leaves at e * 0.1 m/s, e = 1
    for an elastic sleeve, less with Hunt-Crossley dissipation."""
    h, gap, rate = 1e-6, 1e-6, -0.1
    touched = False
    for _ in range(200000):
        force, gap, rate = normal_step(gap, rate, 0.0, 0.0, 0.0, 0.0, h, MASS, 4e4, 1.0,
                                       dissipation, 0.0, 0.0, 0.0)
        assert force >= 0.0
        touched = touched or force > 0.0
        if touched and gap > 0.0:
            break
    assert touched and gap > 0.0
    assert restitution[0] < rate / 0.1 < restitution[1]


def test_the_pads_orbit_accelerates_at_f_n_over_m():
    """pad_motion's z_p, z_p' are the harmonic motion whose acceleration times M is eq. 4's
    f_n (vfm_drake.physics.erm.vibration_forces), at any rotor speed, at rest too."""
    w, moment, k_n, h = 2 * math.pi * 200, 1.2e-6, 0.7, 1e-6
    z = [pad_motion(moment, k_n, w, phase, MASS) for phase in (1.0 - w * h, 1.0, 1.0 + w * h)]
    _, f_n = vibration_forces(moment, k_n, w, 1.0)
    assert (z[2][0] - 2 * z[1][0] + z[0][0]) / h ** 2 * MASS == pytest.approx(f_n, rel=1e-4)
    assert (z[2][0] - z[0][0]) / (2 * h) == pytest.approx(z[1][1], rel=1e-6)
    assert pad_motion(moment, k_n, 0.0, 1.0, MASS)[1] == 0.0


def test_the_normal_model_is_checked():
    with pytest.raises(InputError, match="contact.normal_model"):
        load_scenario(overrides=["{contact: {normal_model: bouncy}}"])
    with pytest.raises(InputError, match="contact.normal_model"):
        load_scenario(overrides=["{contact: {normal_model: compliant}, "
                                 "simulation: {fused: false}}"])
    with pytest.raises(InputError, match="contact.pad_stiffness_n_m"):
        load_scenario(overrides=["{contact: {pad_stiffness_n_m: 0.0}}"])


def _run_station(scenario, kernels, seconds):
    """object_state rows every block under a 240 Hz, 50 % duty drive with the shaft
    slewing a quarter turn."""
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

    from vfm_drake.station import make_simulation_station

    scenario.simulation.kernels = kernels
    builder = DiagramBuilder()
    station = builder.AddSystem(make_simulation_station(scenario))
    motor = builder.AddSystem(ConstantVectorSource([240.0, 0.5, 0.1]))
    shaft = builder.AddSystem(ConstantVectorSource([math.pi / 2]))
    builder.Connect(motor.get_output_port(), station.GetInputPort("motor_command"))
    builder.Connect(shaft.get_output_port(), station.GetInputPort("steering_angle_command"))
    log = LogVectorOutput(station.GetOutputPort("object_state"), builder, 0.01)
    simulator = Simulator(builder.Build())
    simulator.AdvanceTo(seconds)
    return station.GetSubsystemByName("vfm_dynamics").kernels, log.FindLog(
        simulator.get_context()).data().T


def test_compiled_and_python_kernels_agree_on_the_compliant_law():
    """The card near its bounce frequency (sqrt(k_c / M) / 2 pi = 270 Hz), pulsed, the
    shaft slewing: flights, impacts, stick and slip, the same to 1e-9 in both kernels."""
    pytest.importorskip("numba")
    runs = []
    for kernels in ("compiled", "python"):
        scenario = load_scenario(overrides=[
            "{object: {name: card}, contact: {normal_model: compliant}, "
            "initial_state: {r_m: 0.002}}"])
        runs.append(_run_station(scenario, kernels, 1.0))
    assert (runs[0][0], runs[1][0]) == ("compiled", "python")
    assert runs[0][1] == pytest.approx(runs[1][1], rel=1e-9, abs=1e-15)
    assert np.max(runs[0][1][:, 0]) > 0.003  # it moved


def test_in_a_flight_the_object_feels_only_the_pad_frames_inertial_force():
    """Off the sleeve no friction and no torque act; in the pad's frame the object then
    accelerates at -a_pad = f_v / M along the shaft (it keeps its velocity in the
    gripper's frame), whatever its slip."""
    scenario = load_scenario(overrides=["{contact: {normal_model: compliant}}"])
    law = CycleContactLaw(OBJECT_CATALOGUE["disk"], scenario.contact, 6.25e-5)
    c, s = math.cos(0.3), math.sin(0.3)
    fx, fy, tau, gap, rate = compliant_cycle_wrench(
        0.003, 0.001, 0.0, 0.02, -0.01, 0.5, 1e-3, 0.05, 0.9, -0.2, 0.0, 0.0, c, s, 0.0,
        law.params)
    assert (fx, fy, tau) == (0.9 * c, 0.9 * s, 0.0)
    assert gap > 1e-3 and rate < 0.05  # flying on, decelerated by the load
