"""run_trial on the simulated station: Algorithm 1 closed loop through the pose estimator,
its failures, and the Quick start."""

import math

import numpy as np
import pytest

from vfm_drake.config import InitialState
from vfm_drake.config.objects import OBJECT_CATALOGUE
from vfm_drake.control.phases import Phase
from vfm_drake.errors import InputError
from vfm_drake.estimation.pose_filter import pose_filter_params, process_noise, transition
from vfm_drake.physics.angles import wrap_to_pi
from vfm_drake.physics.contact import slip_threshold_frequency_hz
from vfm_drake.physics.workspace import workspace_radius_m
from vfm_drake.trial import run_trial


@pytest.fixture
def averaged(scenario):
    scenario.simulation.fidelity = "averaged"
    scenario.camera.mode = "pose_noise"
    return scenario


def test_with_perfect_sensing_algorithm_1_stops_at_the_goal_position(averaged):
    """Through O and out along eq. 14: with an exact estimate the supervisor stops within
    eps_r (1 mm) of the goal, plus what the object travels in the last camera period."""
    averaged.camera.pose_noise.position_sigma_m = 0.0
    averaged.camera.pose_noise.orientation_sigma_deg = 0.0
    averaged.initial_state = InitialState(r_m=0.010, phi_rad=-0.5, psi_rad=0.3)
    result = run_trial(scenario=averaged, goal=(0.015, 1.0, 0.3))
    assert result.success and result.reason == "reached the goal"
    durations = result.phase_durations_s
    assert durations["move_to_com"] > 0 and durations["move_to_goal"] > 0
    speed = max(abs(s[3]) for s in result.states)
    assert result.position_error_m < averaged.controller.position_tolerance_m + (
        speed * averaged.controller.period_s)
    assert result.phases[0] == 0  # MOVE_TO_COM first


@pytest.mark.parametrize("object_name", ["disk", "rectangle"])
def test_the_fine_alignment_leaves_the_object_at_psi_g_before_the_way_out(averaged,
                                                                          object_name):
    """ALIGN ends once the pose filter's psi of the still object is within eps_psi of
    psi_g: the true orientation at the start of MOVE_TO_GOAL is within eps_psi plus three
    of the filter's steady-state standard deviations of psi. psi_g is 14 degrees from the
    start, within the alignment's range: no rotation, ALIGN alone does it."""
    averaged.object.name = object_name
    averaged.initial_state = InitialState(r_m=0.010, phi_rad=-0.5, psi_rad=0.0)
    goal = (0.015, 1.0, 0.25)
    result = run_trial(scenario=averaged, goal=goal)
    assert result.success
    assert result.phase_durations_s["align"] > 0.0
    assert result.phase_durations_s["rotate"] == 0.0
    bound = averaged.controller.orientation_tolerance_rad + 3.0 * steady_psi_sigma(averaged)
    out = list(result.phases).index(Phase.MOVE_TO_GOAL)
    assert abs(wrap_to_pi(result.states[out, 2] - goal[2])) <= bound


def steady_psi_sigma(scenario) -> float:
    """The pose filter's steady-state standard deviation of psi [rad] at the scenario's
    camera rate and noise: its Riccati recursion on the psi axis iterated to convergence."""
    params = pose_filter_params(scenario.camera)
    period = 1.0 / scenario.camera.frame_rate_hz
    f = transition(period)[2::3, 2::3]
    q = process_noise(period, np.full(3, params.angular_acceleration_density_rad2_s3))[2::3, 2::3]
    p = np.diag([params.orientation_sigma_rad ** 2, params.initial_spin_sigma_rad_s ** 2])
    for _ in range(1000):
        p = f @ p @ f.T + q
        gain = p[:, 0] / (p[0, 0] + params.orientation_sigma_rad ** 2)
        p = p - np.outer(gain, p[0, :])
    return math.sqrt(p[0, 0])


def test_a_trial_that_cannot_finish_fails_with_the_reason(averaged):
    averaged.controller.timeout_s = 1.0
    averaged.initial_state = InitialState(r_m=0.010, phi_rad=0.0, psi_rad=0.0)
    result = run_trial(scenario=averaged, goal=(0.015, 1.0, 2.0))
    assert not result.success and result.reason == "timeout" and not result.dropped
    assert result.sim_seconds == pytest.approx(1.0, abs=0.05)
    summary = result.summary()
    assert {"goal", "final_state", "final_estimate", "position_error_mm",
            "orientation_error_deg", "success", "dropped", "reason", "phase_durations_s",
            "sim_seconds", "wall_seconds"} <= set(summary)


def test_workspace_radius(scenario):
    """The contact stays inside the outline for any orientation (r below the inradius), and
    the pulsed drive's rotor, which spins up for 50 ms of each 0.1 s (20 ms lag), still
    shakes with 1.6 times eq. 9's threshold amplitude there."""
    reached = 240.0 * (1 - math.exp(-0.05 / 0.02))
    for name, thin_object in OBJECT_CATALOGUE.items():
        scenario.object.name = name
        radius = workspace_radius_m(scenario, thin_object)
        assert 0 < radius <= thin_object.inradius_m
        threshold = slip_threshold_frequency_hz(thin_object, scenario.contact, scenario.erm,
                                                radius)
        assert (reached / threshold) ** 2 >= 1.6 * (1 - 1e-9)
        if radius < thin_object.inradius_m:
            assert (reached / threshold) ** 2 == pytest.approx(1.6)


@pytest.mark.parametrize("goal, field", [((float("nan"), 0.0, 0.0), "--goal"),
                                         ((0.5, 0.0, 0.0), "--goal r"),
                                         ((-0.001, 0.0, 0.0), "--goal r")])
def test_bad_goals_are_refused(averaged, goal, field):
    with pytest.raises(InputError, match=field):
        run_trial(scenario=averaged, goal=goal)
