"""When the rotation ends, alone: the coast prediction against the station's physics, the
stop rule, the learning of beta from a coast, the collapse and the stall."""

import dataclasses as dc
import math

import pytest
from pydrake.systems.analysis import Simulator

from vfm_drake.config import ControllerParams, InitialState, load_scenario
from vfm_drake.config.objects import thin_object_from_params
from vfm_drake.control import rotation_stop
from vfm_drake.control.rotation_stop import RotationState
from vfm_drake.station import make_simulation_station

P = ControllerParams()
BETA = 3.0  # rad/s^2


@pytest.mark.parametrize("object_name", ["disk", "rectangle"])
def test_a_spinning_object_coasts_as_predicted_at_the_patch_s_kinetic_torsion(object_name):
    """Motor off, shaft still: an object spinning about O at w0 is braked by the patch's
    kinetic torsion alone, beta = mu_k F_0 rho / I_O (F_0 the normal load of eqs. 6-7 at
    rest, rho = 2 a / 3 for a uniform disc patch of radius a), and turns w0^2 / (2 beta)."""
    scenario = load_scenario()
    scenario.object = dc.replace(scenario.object, name=object_name)
    scenario.simulation = dc.replace(scenario.simulation, fidelity="averaged")
    r, w0 = 0.0005, 1.3
    scenario.initial_state = InitialState(r_m=r, phidot_rad_s=w0, psidot_rad_s=w0)
    station = make_simulation_station(scenario)
    simulator = Simulator(station)
    context = simulator.get_mutable_context()
    station.GetInputPort("steering_angle_command").FixValue(context, [0.0])
    station.GetInputPort("motor_command").FixValue(context, [0.0, 1.0, 0.1])
    simulator.AdvanceTo(2.0)
    _, _, psi, _, _, psidot = station.GetOutputPort("object_state").Eval(context)
    body, contact = thin_object_from_params(scenario.object), scenario.contact
    load = contact.grip_force_n + body.mass_kg * 9.81 * (1.0 + r / contact.finger_radius_m)
    inertia_o = body.rotational_inertia_kg_m2 + body.mass_kg * r ** 2
    beta = contact.kinetic_friction * load * (2.0 / 3.0 * contact.contact_patch_radius_m) / (
        inertia_o)
    assert psidot == pytest.approx(0.0, abs=1e-9)  # at rest
    assert psi == pytest.approx(rotation_stop.coast_rad(w0, beta), rel=0.03)


def test_the_coast_is_signed_and_unknown_rates_coast_nowhere():
    assert rotation_stop.coast_rad(1.0, BETA) == pytest.approx(1.0 / 6.0)
    assert rotation_stop.coast_rad(-1.0, BETA) == pytest.approx(-1.0 / 6.0)
    assert rotation_stop.coast_rad(math.nan, BETA) == 0.0


def test_the_rotation_stops_where_the_coast_ends_at_psi_g():
    """Turning towards psi_g at 1 rad/s, beta = 3: the coast is 1/6 rad, so the rotation
    stops 1/6 rad short (to within eps_psi), not at eps_psi (Algorithm 1 as printed)."""
    p = ControllerParams(fine_alignment=False)
    goal = 1.0
    eps = p.orientation_tolerance_rad
    assert not rotation_stop.should_stop(goal - 1.0 / 6.0 - 2.0 * eps, 1.0, goal, BETA, p)
    assert rotation_stop.should_stop(goal - 1.0 / 6.0 - 0.5 * eps, 1.0, goal, BETA, p)
    # Not yet there, but the coast would carry it past: stop too.
    assert rotation_stop.should_stop(goal - 0.1, 1.0, goal, BETA, p)
    # Turning away from psi_g (the long way round), it goes on.
    assert not rotation_stop.should_stop(goal - 1.0, -1.0, goal, BETA, p)
    # Within eps_psi it stops whatever the rate; without a rate only there.
    assert rotation_stop.should_stop(goal + 0.5 * eps, math.nan, goal, BETA, p)
    assert not rotation_stop.should_stop(goal - 0.1, math.nan, goal, BETA, p)


def test_with_fine_alignment_the_coast_need_only_end_within_the_alignment_range():
    p = ControllerParams()
    assert rotation_stop.rotation_tolerance(p) == p.alignment_range_rad
    ends_short = 1.0 - 1.0 / 6.0 - 0.9 * p.alignment_range_rad  # coast ends 0.9 range short
    assert rotation_stop.should_stop(ends_short, 1.0, 1.0, BETA, p)
    assert not rotation_stop.should_stop(ends_short - 0.2 * p.alignment_range_rad, 1.0, 1.0,
                                         BETA, p)
    assert rotation_stop.rotation_tolerance(ControllerParams(fine_alignment=False)) == (
        p.orientation_tolerance_rad)


def test_beta_is_learnt_from_the_coast():
    """Stopped at 1 rad/s, the object settles 0.1 rad further: beta = 1 / (2 0.1)."""
    p = ControllerParams(fine_alignment=False)
    state = RotationState(BETA)
    rotation_stop.record_stop(state, 0.5, 1.0)
    assert state.coasting and state.rotations == 1
    again = rotation_stop.rotate_again(state, 0.6, 1.0, p)
    assert state.coast_deceleration_rad_s2 == pytest.approx(5.0)
    assert again and not state.coasting  # settled 0.4 rad short: Algorithm 1's do-while


def test_a_coast_backwards_or_too_slow_to_measure_teaches_nothing_wild():
    p = ControllerParams()
    state = RotationState(BETA)
    rotation_stop.record_stop(state, 0.5, 1.0)
    rotation_stop.rotate_again(state, 0.45, 1.0, p)  # settled behind: coast at least eps_psi
    assert state.coast_deceleration_rad_s2 == pytest.approx(
        1.0 / (2.0 * p.orientation_tolerance_rad))
    for rate in (0.5 * p.settle_rate_rad_s, math.nan):
        state = RotationState(BETA)
        rotation_stop.record_stop(state, 0.5, rate)
        rotation_stop.rotate_again(state, 0.6, 1.0, p)
        assert state.coast_deceleration_rad_s2 == BETA


def test_no_rotation_again_once_settled_within_tolerance_or_max_rotations_used():
    p = ControllerParams(fine_alignment=False, max_rotations=2)
    state = RotationState(BETA)
    rotation_stop.record_stop(state, 0.9, 0.5)
    assert not rotation_stop.rotate_again(state, 1.0 + 0.5 * p.orientation_tolerance_rad,
                                          1.0, p)
    rotation_stop.record_stop(state, 0.5, 0.5)
    assert state.rotations == 2
    assert not rotation_stop.rotate_again(state, 0.6, 1.0, p)


def test_the_circle_collapses_within_the_hold_radius_and_the_way_out_stalls():
    assert rotation_stop.collapsed(0.5 * P.steering_hold_radius_m, P)
    assert not rotation_stop.collapsed(0.01141, P)  # the disk's r_c
    assert not rotation_stop.circle_initiation_stalled(P.max_circle_initiation_s - 0.1, P)
    assert rotation_stop.circle_initiation_stalled(P.max_circle_initiation_s, P)
    state = RotationState(BETA, coasting=True)
    rotation_stop.give_up(state, P)
    assert state.rotations == P.max_rotations and not state.coasting
    assert not rotation_stop.rotate_again(state, 0.0, 1.0, P)


def test_rotate_stops_when_its_spin_stalls_or_stays_unseen():
    """After rotation_stall_s: a spin within the settle rate has stalled; an unknown one
    (the pose filter restarting) stops ROTATE only once unseen for rotation_stall_s, not
    at the kick's one restart; a spinning object goes on."""
    stall, slow = P.rotation_stall_s, 0.5 * P.settle_rate_rad_s
    assert not rotation_stop.spin_stalled(0.9 * stall, slow, 0.0, P)
    assert rotation_stop.spin_stalled(stall, slow, 0.0, P)
    assert not rotation_stop.spin_stalled(stall, 2.0 * P.settle_rate_rad_s, 0.0, P)
    assert not rotation_stop.spin_stalled(stall, math.nan, 0.5 * stall, P)
    assert rotation_stop.spin_stalled(stall, math.nan, stall, P)


def test_a_rotation_starts_again_from_the_rest_only_on_its_circle():
    """The kick is sized for a start at r_c (the outline leaves it only the kick's
    excursion): settled within eps_r of r_c it may start again there, carried further out
    it may not (it goes back to O first)."""
    p = ControllerParams(cyclic_radius_m=0.00742)  # the ruler's r_c, capped by its outline
    assert rotation_stop.on_circle(0.00742, p)
    assert rotation_stop.on_circle(0.00742 + 0.9 * p.position_tolerance_m, p)
    assert not rotation_stop.on_circle(0.00742 + 1.1 * p.position_tolerance_m, p)
    assert not rotation_stop.on_circle(0.0149, p)  # where the card's drift left it
