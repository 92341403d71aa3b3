"""Rotation with theta = pi (paper section II-B-4, eqs. 15-17) and what friction does to it.

The paper's equations (averaged model, resistance "none") are checked with an ideal shaft
that keeps theta = pi exactly. The cycle model is checked against the two laws that govern
it instead: a force at O cannot change the angular momentum about O, and in-plane friction
removes the contact's tangential slip r (phidot - psidot), locking the orbit to the spin.
"""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import LogVectorOutput

from vfm_drake.config import InitialState
from vfm_drake.config.objects import OBJECT_CATALOGUE
from vfm_drake.experiments.open_loop import simulate_open_loop
from vfm_drake.physics.averaged import AveragedContactLaw, load_calibration
from vfm_drake.physics.planar_body import polar_state
from vfm_drake.plants.polar_object_plant import PolarObjectPlant
from vfm_drake.systems.averaged_contact import AveragedVibrationContact
from vfm_drake.systems.erm_force_source import ErmForceSource


class IdealShaft(LeafSystem):
    """A test stand-in for the steering loop: the shaft exactly at alpha = phi + pi, turning
    at phidot, so theta = pi at every instant."""

    def __init__(self):
        LeafSystem.__init__(self)
        self._state_port = self.DeclareVectorInputPort("object_cartesian_state", 6)
        self.DeclareVectorOutputPort("shaft_state", 2, self._calc)

    def _calc(self, context, output):
        r, phi, _, _, phidot, _ = polar_state(*self._state_port.Eval(context).tolist())
        output.SetFromVector([phi + math.pi, phidot])


def run_ideal_averaged(scenario, name, frequency_hz, initial, seconds):
    """The averaged law without resistance, rotor already at speed, ideal theta = pi."""
    thin_object = OBJECT_CATALOGUE[name]
    h = scenario.simulation.averaged_time_step_s
    law = AveragedContactLaw(thin_object, scenario.contact, scenario.erm, h,
                             load_calibration(), resistive=False)
    builder = DiagramBuilder()
    erm = builder.AddSystem(ErmForceSource(scenario.erm, h))
    contact = builder.AddSystem(AveragedVibrationContact(law))
    plant = builder.AddSystem(PolarObjectPlant(thin_object, h, initial))
    shaft = builder.AddSystem(IdealShaft())
    builder.Connect(erm.GetOutputPort("rotor_speed"), contact.GetInputPort("rotor_speed"))
    builder.Connect(shaft.get_output_port(), contact.GetInputPort("shaft_state"))
    for sink in (contact.GetInputPort("object_cartesian_state"), shaft.get_input_port()):
        builder.Connect(plant.GetOutputPort("object_cartesian_state"), sink)
    builder.Connect(contact.GetOutputPort("contact_wrench"), plant.GetInputPort("contact_wrench"))
    builder.ExportInput(erm.GetInputPort("motor_command"), "motor_command")
    logger = LogVectorOutput(plant.GetOutputPort("object_state"), builder, h)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    diagram.GetInputPort("motor_command").FixValue(context, [frequency_hz, 1.0, 0.1])
    speed = 2 * math.pi * frequency_hz
    erm.GetMyMutableContextFromRoot(context).SetDiscreteState(0, [speed, 0.0])
    simulator.AdvanceTo(seconds)
    log = logger.FindLog(context)
    drive, _ = law.drive_and_resistance(law.mean_load(initial.r_m), speed)
    return log.sample_times(), log.data().T, drive, thin_object


# The card at 168 Hz (the paper's rotation frequency) with r_c = 15 mm: the drive force
# falls with r gently enough there (d ln F / d ln r > -3) for the circle to be stable.
R_C, NAME, FREQUENCY = 0.015, "card", 168.0


def test_eqs_15_to_17_circular_orbit_without_resistance(scenario):
    """theta = pi with the orbit rate of eq. 17, phidot^2 = (f_v - f_k) / (M r_c), and a
    spin: eq. 15 keeps psidot constant, the COM circles O at r_c (within 15 % over three
    turns) and eq. 17 holds to 5 %."""
    drive_guess = run_ideal_averaged(scenario, NAME, FREQUENCY, InitialState(r_m=R_C), 0.0)[2]
    mass = OBJECT_CATALOGUE[NAME].mass_kg
    phidot0 = math.sqrt(drive_guess / (mass * R_C))
    psidot0 = 2.0
    initial = InitialState(r_m=R_C, phidot_rad_s=phidot0, psidot_rad_s=psidot0)
    seconds = 3 * 2 * math.pi / phidot0
    t, s, drive, _ = run_ideal_averaged(scenario, NAME, FREQUENCY, initial, seconds)
    r, phi, psi, _, phidot, psidot = s.T
    assert np.unwrap(phi)[-1] - phi[0] >= 3 * 2 * math.pi * 0.98
    assert np.max(np.abs(r / R_C - 1)) < 0.15
    assert psidot == pytest.approx(psidot0, abs=1e-12)  # eq. 15
    assert np.all(np.diff(psi) > 0)
    assert np.mean(phidot ** 2 * mass * r) / drive == pytest.approx(1.0, abs=0.05)  # eq. 17


def test_off_the_eq_17_rate_the_radius_varies_periodically(scenario):
    """The paper's "periodic variations" of r: starting 20 % faster than eq. 17 the orbit
    swings outward and back, over and over."""
    mass = OBJECT_CATALOGUE[NAME].mass_kg
    drive = run_ideal_averaged(scenario, NAME, FREQUENCY, InitialState(r_m=R_C), 0.0)[2]
    phidot0 = 1.2 * math.sqrt(drive / (mass * R_C))
    initial = InitialState(r_m=R_C, phidot_rad_s=phidot0)
    t, s, _, _ = run_ideal_averaged(scenario, NAME, FREQUENCY, initial, 6 * math.pi / phidot0)
    r = s[:, 0]
    assert r.max() > 1.05 * R_C
    returns = np.flatnonzero((r[:-1] > R_C * 1.001) & (r[1:] <= R_C * 1.001))
    assert len(returns) >= 2


def test_a_force_at_o_conserves_angular_momentum_about_o_in_the_cycle_model(scenario):
    """With the patch's torsion made negligible, nothing acting at O can change
    L_O = I psidot + M r^2 phidot, however the contact sticks and slips."""
    scenario.object.name = "disk"
    scenario.contact.contact_patch_radius_m = 1e-7
    omega = 3.0
    scenario.initial_state = InitialState(r_m=0.008, phidot_rad_s=omega, psidot_rad_s=omega,
                                          shaft_angle_rad=math.pi)
    result = simulate_open_loop(scenario=scenario, frequency_hz=240.0, seconds=1.0,
                                theta_rad=math.pi)
    disk = OBJECT_CATALOGUE["disk"]
    r, _, _, _, phidot, psidot = result.states.T
    momentum = disk.rotational_inertia_kg_m2 * psidot + disk.mass_kg * r ** 2 * phidot
    assert momentum == pytest.approx(momentum[0], rel=2e-3)


def test_friction_locks_the_orbit_to_the_spin(scenario):
    """A COM orbiting O without spin slips tangentially at the contact by r phidot; in-plane
    friction removes that slip within a few vibration cycles, leaving a rotation about O at
    the spin L_O / (I + M r^2) that the two laws above predict: whenever the contact
    sticks (rdot = 0) the object turns rigidly about O, phidot = psidot."""
    scenario.object.name = "disk"
    scenario.contact.contact_patch_radius_m = 1e-7
    r0, phidot0 = 0.008, 4.0
    scenario.initial_state = InitialState(r_m=r0, phidot_rad_s=phidot0,
                                          shaft_angle_rad=math.pi)
    result = simulate_open_loop(scenario=scenario, frequency_hz=240.0, seconds=0.2,
                                theta_rad=math.pi, log_period_s=0.01)
    disk = OBJECT_CATALOGUE["disk"]
    inertia, mass = disk.rotational_inertia_kg_m2, disk.mass_kg
    r, _, _, rdot, phidot, psidot = result.states[1:].T
    locked = mass * r0 ** 2 * phidot0 / (inertia + mass * r ** 2)
    assert psidot == pytest.approx(locked, rel=0.01)
    stuck = np.abs(rdot) < 1e-9
    assert stuck.sum() >= 3
    # Stick zeroes v_O at the step's start position; the lever arm then moves by h v.
    assert phidot[stuck] == pytest.approx(psidot[stuck], rel=1e-6)


def eq_17_rate(scenario, name, r_c, frequency_hz):
    """phidot of eq. 17 with the averaged model's net drive force at r_c."""
    thin_object = OBJECT_CATALOGUE[name]
    law = AveragedContactLaw(thin_object, scenario.contact, scenario.erm,
                             scenario.simulation.averaged_time_step_s, load_calibration())
    drive, _ = law.drive_and_resistance(law.mean_load(r_c), 2 * math.pi * frequency_hz)
    return math.sqrt(drive / (thin_object.mass_kg * r_c))


def station_rotation(scenario, fidelity, w0, seconds, r_c=0.00775, frequency_hz=168.0):
    """The paper's cyclic-motion example (the disk at 168 Hz, r_c = 7.75 mm) on the full
    station: theta = pi relative to the true r-hat through the firmware steering loop,
    from a rigid rotation about O at w0 (the state friction locks any spin into)."""
    scenario.simulation.fidelity = fidelity
    scenario.initial_state = InitialState(r_m=r_c, phidot_rad_s=w0, psidot_rad_s=w0,
                                          shaft_angle_rad=math.pi)
    result = simulate_open_loop(scenario=scenario, frequency_hz=frequency_hz,
                                seconds=seconds, theta_rad=math.pi)
    turns = (np.unwrap(result.states[:, 1]) - result.states[0, 1]) / (2 * math.pi)
    return result, turns


@pytest.mark.parametrize("fidelity", ["cycle", "averaged"])
def test_the_paper_circle_holds_for_three_turns_at_the_eq_17_rate(scenario, fidelity):
    """Spinning at the rate eq. 17 gives for r_c, the COM circles O within 15 % of r_c for
    three turns and psi advances monotonically, in both fidelities."""
    w17 = eq_17_rate(scenario, "disk", 0.00775, 168.0)
    result, turns = station_rotation(scenario, fidelity, w17, 3.2 * 2 * math.pi / w17)
    assert not result.dropped
    within = turns <= 3.0
    assert turns[-1] >= 3.0
    assert np.max(np.abs(result.states[within, 0] / 0.00775 - 1)) < 0.15
    assert np.all(np.diff(result.states[:, 2]) > 0)


@pytest.mark.parametrize("fidelity", ["cycle", "averaged"])
def test_the_circle_is_an_unstable_equilibrium(scenario, fidelity):
    """With friction the orbit is locked to the spin and L_O is (nearly) conserved, so
    r_c = F / (M w^2) is unstable: 50 % faster, the centrifugal demand beats the inward drive
    and r leaves the 15 % band within three turns; even at the eq. 17 rate it leaves within
    eight seconds."""
    w17 = eq_17_rate(scenario, "disk", 0.00775, 168.0)
    result, turns = station_rotation(scenario, fidelity, 1.5 * w17, 3 * 2 * math.pi / w17)
    assert np.max(result.states[turns <= 3.0, 0]) > 1.15 * 0.00775
    result, _ = station_rotation(scenario, fidelity, w17, 8.0)
    assert np.max(np.abs(result.states[:, 0] / 0.00775 - 1)) > 0.15
