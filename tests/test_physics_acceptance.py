"""The station's physics against the paper's equations, in both fidelities: the slip
threshold (eq. 9), the drift direction and speed, radial motion without rotation (eq. 15),
sticking with the vibration off, and drops."""

import math

import numpy as np
import pytest

from vfm_drake.config.objects import OBJECT_CATALOGUE
from vfm_drake.experiments.open_loop import drift_velocity_m_s, simulate_open_loop
from vfm_drake.physics.contact import slip_threshold_frequency_hz
from vfm_drake.physics.thin_object import STANDARD_GRAVITY_M_S2

FIDELITIES = ["cycle", "averaged"]


@pytest.fixture(params=["compiled", "python"])
def scenario(scenario, request):
    """Every test with both kernels of the fused system."""
    scenario.simulation.kernels = request.param
    return scenario


def threshold_hz(scenario, name="disk", r_m=0.0):
    return slip_threshold_frequency_hz(OBJECT_CATALOGUE[name], scenario.contact,
                                       scenario.erm, r_m)


@pytest.mark.parametrize("fidelity", FIDELITIES)
def test_below_the_slip_threshold_the_object_stays_still(scenario, fidelity):
    """Eq. 9 false at every instant: under 0.01 mm in 1 s, and no rotation."""
    scenario.simulation.fidelity = fidelity
    result = simulate_open_loop(scenario=scenario, frequency_hz=0.97 * threshold_hz(scenario),
                                seconds=1.0, alpha_rad=0.0)
    xy = result.cartesian()[:, :2]
    assert np.max(np.hypot(*xy.T)) < 1e-5
    assert np.max(np.abs(result.states[:, 2])) == 0.0


@pytest.mark.parametrize("fidelity", FIDELITIES)
def test_above_the_slip_threshold_the_object_moves(scenario, fidelity):
    scenario.simulation.fidelity = fidelity
    result = simulate_open_loop(scenario=scenario, frequency_hz=1.3 * threshold_hz(scenario),
                                seconds=1.0, alpha_rad=0.0)
    assert result.states[-1, 0] > 5e-4


@pytest.mark.parametrize("fidelity", FIDELITIES)
@pytest.mark.parametrize("alpha", [0.0, 2.0, -1.0])
def test_the_object_drifts_along_the_shaft_direction(scenario, fidelity, alpha):
    """Our spin-sense convention (docs/design.md, "ERM force source"): the object moves
    along +theta-hat, i.e. along the shaft's direction alpha, not against it."""
    scenario.object.name = "card"
    scenario.simulation.fidelity = fidelity
    scenario.initial_state.shaft_angle_rad = alpha
    result = simulate_open_loop(scenario=scenario, frequency_hz=200.0, seconds=0.3,
                                alpha_rad=alpha)
    displacement = result.cartesian()[-1, :2]
    assert np.linalg.norm(displacement) > 2e-3
    direction = displacement / np.linalg.norm(displacement)
    assert direction @ [math.cos(alpha), math.sin(alpha)] > 0.9999


@pytest.mark.parametrize("fidelity", FIDELITIES)
@pytest.mark.parametrize("theta, r0, phi0, psi0", [(0.0, 0.005, 0.4, 0.2),
                                                   (math.pi, 0.036, 0.4 + math.pi, 0.2)])
def test_radial_drive_moves_without_rotating(scenario, fidelity, theta, r0, phi0, psi0):
    """Eq. 15: with theta = 0 or pi from rest the force passes through the COM, so the
    card moves along r-hat only: |delta psi| < 0.05 deg over 30 mm, phi unchanged."""
    scenario.object.name = "card"
    scenario.simulation.fidelity = fidelity
    scenario.initial_state.r_m = r0
    scenario.initial_state.phi_rad = phi0
    scenario.initial_state.psi_rad = psi0
    scenario.initial_state.shaft_angle_rad = phi0 + theta
    result = simulate_open_loop(scenario=scenario, frequency_hz=240.0, seconds=2.0,
                                theta_rad=theta)
    travelled = np.abs(result.states[:, 0] - r0)
    assert travelled.max() >= 0.030
    within = result.states[: np.argmax(travelled >= 0.030) + 1]
    assert np.max(np.abs(within[:, 2] - psi0)) < math.radians(0.05)
    outward = within[:, 0] > 1e-3  # phi is defined away from O
    phi_change = np.angle(np.exp(1j * (within[outward, 1] - phi0)))
    assert np.max(np.abs(phi_change)) < math.radians(0.5)


@pytest.mark.parametrize("fidelity", FIDELITIES)
def test_drift_speed_is_zero_below_threshold_and_rises_over_150_to_300_hz(scenario, fidelity):
    scenario.simulation.fidelity = fidelity
    assert threshold_hz(scenario) < 150.0
    speeds = []
    for frequency in (100.0, 150.0, 200.0, 250.0, 300.0):
        result = simulate_open_loop(scenario=scenario, frequency_hz=frequency, seconds=0.6,
                                    alpha_rad=0.0)
        speeds.append(drift_velocity_m_s(result))
    assert abs(speeds[0]) < 1e-12
    assert np.all(np.diff(speeds) > 0), speeds


def test_averaged_drift_speed_matches_the_cycle_model(scenario):
    """The calibrated averaged model within 10 % of the cycle model over 150-300 Hz, for
    a light and a heavy object (the calibration is dimensionless, so it is not fitted to
    either)."""
    for name in ("card", "disk"):
        for frequency in (150.0, 200.0, 250.0, 300.0):
            speeds = {}
            for fidelity in FIDELITIES:
                scenario.object.name = name
                scenario.simulation.fidelity = fidelity
                result = simulate_open_loop(scenario=scenario, frequency_hz=frequency,
                                            seconds=0.6, alpha_rad=0.0)
                speeds[fidelity] = drift_velocity_m_s(result)
            assert speeds["averaged"] == pytest.approx(speeds["cycle"], rel=0.10), (
                name, frequency, speeds)


@pytest.mark.parametrize("fidelity", FIDELITIES)
def test_with_the_vibration_off_nothing_moves(scenario, fidelity):
    scenario.simulation.fidelity = fidelity
    scenario.initial_state.r_m = 0.01
    scenario.initial_state.shaft_angle_rad = 1.0
    result = simulate_open_loop(scenario=scenario, frequency_hz=0.0, seconds=0.5,
                                alpha_rad=1.0)
    assert np.all(result.states == result.states[0])


@pytest.mark.parametrize("fidelity", FIDELITIES)
def test_with_the_vibration_off_a_spin_stops_under_patch_torsion(scenario, fidelity):
    """A spin over the contact (COM at O) decelerates under the torsional friction
    mu_k f_N rho of the patch and then sticks: it stops at t = I w0 / (mu_k f_N rho)."""
    scenario.simulation.fidelity = fidelity
    w0 = 2.0
    scenario.initial_state.psidot_rad_s = w0
    disk = OBJECT_CATALOGUE["disk"]
    load = scenario.contact.grip_force_n + disk.mass_kg * STANDARD_GRAVITY_M_S2
    stop_time = disk.rotational_inertia_kg_m2 * w0 / (
        scenario.contact.kinetic_friction * load * scenario.contact.torsion_radius_m)
    result = simulate_open_loop(scenario=scenario, frequency_hz=0.0, seconds=2 * stop_time,
                                alpha_rad=0.0, log_period_s=0.01)
    spin = result.states[:, 5]
    stopped = np.abs(spin) < 1e-12
    stopped_at = result.times[np.argmax(stopped)]
    assert np.all(stopped[np.argmax(stopped):])
    # Logged every 10 ms; the averaged model's step adds its own resolution.
    resolution = 0.01 + 2 * scenario.simulation.averaged_time_step_s
    assert stopped_at == pytest.approx(stop_time, abs=resolution)
    assert np.all(np.hypot(*result.cartesian()[:, :2].T) < 1e-9)


@pytest.mark.parametrize("fidelity", FIDELITIES)
def test_leaving_the_outline_is_a_drop(scenario, fidelity):
    """The 20 mm ruler driven across its width: once the contact passes its edge, 10 mm
    from the COM, the run ends, reported as dropped. The drop is seen at the end of the
    fused block in which it happens, so the COM is at most one block's travel beyond."""
    scenario.object.name = "ruler"
    scenario.simulation.fidelity = fidelity
    scenario.initial_state.shaft_angle_rad = math.pi / 2
    result = simulate_open_loop(scenario=scenario, frequency_hz=240.0, seconds=5.0,
                                alpha_rad=math.pi / 2)
    assert result.dropped
    assert result.sim_seconds < 5.0
    states = result.states
    assert np.all(states[:-1, 0] <= 0.010)
    block_travel = np.max(np.abs(states[:, 3])) * scenario.simulation.fused_block_period_s
    assert 0.010 < states[-1, 0] <= 0.010 + block_travel
