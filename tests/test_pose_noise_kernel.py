"""The pose-noise estimator's compiled frame update (estimation/pose_noise_kernel.py) gives
exactly the interpreted update's samples, and both are the model: the true pose plus
frame_rng's normals on x, y in O and psi."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from vfm_drake.estimation.factory import make_pose_noise_estimator
from vfm_drake.estimation.frame_random import frame_rng

RATE = 60.0


def truth_at(frame: int) -> list:
    """A moving object: r sweeping 0-0.3 m (so through the camera's safe disc, the rest
    of its view, and out of it), phi and psi turning."""
    return [0.3 * (frame % 40) / 40.0, 0.37 * frame, 2.0 - 0.11 * frame, 0.0, 0.0, 0.0]


def samples(scenario, kernels: str, frames: int):
    """Per frame (estimate, valid, time) just after each tick, the object at truth_at."""
    scenario.simulation.kernels = kernels
    estimator = make_pose_noise_estimator(scenario)
    simulator = Simulator(estimator)
    context = simulator.get_mutable_context()
    rows = []
    for k in range(frames):
        estimator.GetInputPort("object_state").FixValue(context, truth_at(k))
        simulator.AdvanceTo((k + 0.5) / RATE)
        rows.append((*estimator.GetOutputPort("estimated_state").Eval(context),
                     estimator.GetOutputPort("measurement_valid").Eval(context)[0],
                     estimator.GetOutputPort("measurement_time").Eval(context)[0]))
    return estimator, np.array(rows)


def compiled_or_skip(estimator):
    if estimator.kernels != "compiled":
        pytest.skip("numba or numpy's random functions cannot be used here")


@pytest.mark.parametrize("latency", [0, 1, 3])
@pytest.mark.parametrize("dropout", [0.0, 0.3])
def test_the_compiled_update_gives_the_interpreted_samples(scenario, latency, dropout):
    scenario.camera.latency_frames = latency
    scenario.camera.dropout_probability = dropout
    scenario.camera.seed = 11
    compiled, rows = samples(scenario, "compiled", 400)
    compiled_or_skip(compiled)
    python, reference = samples(scenario, "python", 400)
    assert python.kernels == "python"
    assert 0 < reference[:, 3].sum() < len(reference)  # frames seen, and lost
    assert rows.tolist() == reference.tolist()


def test_a_frame_is_the_true_pose_plus_the_frames_normals(scenario):
    """Without latency and dropouts, frame k's estimate is the true COM (x, y) in O plus
    position_sigma times frame_rng(seed, k, 2)'s first two normals, and psi plus
    orientation_sigma times the third, wrapped to (-pi, pi]."""
    scenario.camera.latency_frames = 0
    scenario.camera.seed = 5
    estimator, rows = samples(scenario, "compiled", 30)
    compiled_or_skip(estimator)
    sigma_m = scenario.camera.pose_noise.position_sigma_m
    sigma_rad = math.radians(scenario.camera.pose_noise.orientation_sigma_deg)
    seen = 0
    for k, row in enumerate(rows):
        r, phi, psi = truth_at(k)[:3]
        if r > 0.15:  # toward or out of the view's edge: visibility decides
            continue
        noise = frame_rng(5, k, 2).standard_normal(3)
        x = r * math.cos(phi) + sigma_m * noise[0]
        y = r * math.sin(phi) + sigma_m * noise[1]
        psi_hat = math.atan2(math.sin(psi + sigma_rad * noise[2]),
                             math.cos(psi + sigma_rad * noise[2]))
        assert row.tolist() == [math.hypot(x, y), math.atan2(y, x), psi_hat, 1.0, k / RATE]
        seen += 1
    assert seen > 10


def test_a_visibility_without_a_safe_disc_runs_interpreted(scenario):
    scenario.camera.latency_frames = 0
    estimator = make_pose_noise_estimator(scenario)
    compiled_or_skip(estimator)
    estimator = type(estimator)(position_sigma_m=0.001, orientation_sigma_rad=0.01,
                                frame_rate_hz=RATE, visible=lambda x, y, psi: True)
    assert estimator.kernels == "python"
