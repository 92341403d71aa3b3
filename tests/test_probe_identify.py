"""Issue 16: the probe protocol on the simulated station with hidden parameters and the
camera's noise on, and the parameters identified from its log."""

import math

import numpy as np
import pytest

from vfm_drake.calibration.hidden_gripper import HIDDEN_FIELDS, TOLERANCE
from vfm_drake.calibration.identify import identify
from vfm_drake.calibration.probe import run_probe
from vfm_drake.calibration.probe_log import read_probe_log
from vfm_drake.calibration.replay import with_fields
from vfm_drake.config import load_scenario
from vfm_drake.experiments.open_loop import simulate_open_loop

# The hidden gripper (eccentric moment x1.3, mu_s 0.5, mu_k 0.42, grip 0.7 N, patch
# radius 1.2 mm) and its accuracy, as the SIL's test has them.
HIDDEN = HIDDEN_FIELDS


@pytest.fixture(scope="module")
def fitted(tmp_path_factory):
    """The short protocol probed on the hidden gripper (pose_noise camera, seed 3), and
    the five fields fitted from the defaults."""
    log_path = str(tmp_path_factory.mktemp("probe") / "probe.lcmlog")
    hidden = with_fields(load_scenario(overrides=["{camera: {seed: 3}}"]), HIDDEN)
    result = run_probe(scenario=hidden, log_path=log_path, protocol="short")
    assert result.completed and not result.dropped
    log = read_probe_log(log_path)
    return hidden, log, identify(log=log, scenario=load_scenario(), fields=list(HIDDEN),
                                 workers=2)


def test_the_fit_explains_every_segment_to_the_camera_noise(fitted):
    _, log, result = fitted
    assert len(result.segments) == len(log.segments) >= 6
    # Residuals in units of the camera's sigma: a right model leaves the noise, 1 (the
    # start pose's own error adds a little); the defaults are far off.
    for row in result.segments:
        assert 0.8 < row["rms_fitted"] < 1.2, row
    assert result.cost_fitted < 0.1 * result.cost_start


def test_hidden_parameters_are_recovered(fitted):
    _, _, result = fitted
    errors = {e.field: e.value / HIDDEN[e.field] - 1.0 for e in result.estimates}
    print("recovery errors:", {f: f"{100 * v:+.1f} %" for f, v in errors.items()})
    assert all(abs(errors[f]) <= TOLERANCE[f] for f in HIDDEN), errors


def test_estimates_have_intervals_and_the_fitted_scenario_validates(fitted):
    _, _, result = fitted
    for e in result.estimates:
        assert e.low < e.value < e.high and e.sigma > 0.0
    # The simulated station's frames are stamped with the time of the state they show.
    assert result.delay.low < 0.0 < result.delay.high
    values = {e.field: e.value for e in result.estimates}
    assert result.scenario.contact.grip_force_n == pytest.approx(
        values["contact.grip_force_n"])


def _rms_position_error(scenario, truth) -> float:
    """RMS distance [m] between ``scenario``'s prediction of the held-out run and the
    truth's."""
    run = _held_out(scenario)
    n = min(len(run.states), len(truth.states))
    a, b = run.cartesian()[:n, :2], truth.cartesian()[:n, :2]
    return float(np.sqrt(np.mean(np.sum((a - b) ** 2, axis=1))))


def _held_out(scenario):
    """A manipulation the probe never ran: from r = 8 mm at 40 deg, the shaft at 150 deg
    to r-hat (towards O and across), 210 Hz pulsed at duty 0.6, for 3 s."""
    start = {"initial_state.r_m": 0.008, "initial_state.phi_rad": math.radians(40.0),
             "initial_state.shaft_angle_rad": math.radians(190.0)}
    return simulate_open_loop(scenario=with_fields(scenario, start), frequency_hz=210.0,
                              duty_cycle=0.6, pulse_period_s=0.15, seconds=3.0,
                              theta_rad=math.radians(150.0))


def test_the_fitted_scenario_predicts_a_held_out_manipulation_better(fitted):
    hidden, _, result = fitted
    truth = _held_out(hidden)
    assert not truth.dropped
    fitted_error = _rms_position_error(result.scenario, truth)
    default_error = _rms_position_error(load_scenario(), truth)
    print(f"held-out RMS position error: fitted {1e3 * fitted_error:.3f} mm, defaults "
          f"{1e3 * default_error:.3f} mm")
    assert fitted_error < 0.5 * default_error


def test_the_recorded_start_replays_the_truth_exactly(tmp_path):
    """Without camera noise, the hidden parameters replay the log exactly: the commands,
    the clock, the shaft's history and the times of the states the frames show are the
    run's."""
    from vfm_drake.calibration.identify import pose_weights
    from vfm_drake.calibration.replay import replay_log, wrap

    quiet = with_fields(load_scenario(overrides=[
        "{camera: {pose_noise: {position_sigma_m: 1.0e-7, orientation_sigma_deg: 1.0e-4}}}"]),
        HIDDEN)
    path = str(tmp_path / "quiet.lcmlog")
    run_probe(scenario=quiet, log_path=path, protocol="short")
    log = read_probe_log(path)
    for segment, predicted in zip(log.segments, replay_log(
            with_fields(load_scenario(), HIDDEN), log)):
        error = predicted - segment.poses
        error[:, 2] = wrap(error[:, 2])
        # A twentieth of the camera's sigmas: no error of the replay's own.
        assert np.all(np.sqrt(np.mean(error ** 2, axis=0)) < 0.05 / pose_weights(
            load_scenario())), segment.name
