"""The Ray engine on a local Ray instance of 2 CPUs (one for the module): the same rows as
the local pool, trial for trial, since every trial carries its own seed (only the wall
times differ), and the progress as the trials finish."""

import pytest

from vfm_drake.config import load_scenario
from vfm_drake.experiments.campaign import run_campaign
from vfm_drake.experiments.engine import Engine
from vfm_drake.experiments.robustness import run_robustness
from vfm_drake.experiments.sweep import sweep_frequency

ray = pytest.importorskip("ray")
RAY = Engine(kind="ray")
LOCAL = Engine(workers=2)


@pytest.fixture(scope="module", autouse=True)
def local_ray():
    ray.init(address="local", num_cpus=2, include_dashboard=False, log_to_driver=False,
             logging_level="ERROR")
    yield
    ray.shutdown()


# Trials of 1.5 s (they time out): what is compared is the record, not the controller.
SHORT = "{simulation: {fidelity: averaged}, controller: {timeout_s: 1.5}}"


def _without_wall_time(rows):
    return [{k: v for k, v in row.items() if k != "wall_seconds"} for row in rows]


@pytest.mark.parametrize("run", [run_campaign, run_robustness])
def test_trials_on_ray_are_the_local_pool_s(run):
    short = load_scenario(overrides=[SHORT])
    fractions = []
    on_ray, ray_rows = run(scenario=short, trials=3, seed=7, engine=RAY,
                           progress=fractions.append)
    local, local_rows = run(scenario=short, trials=3, seed=7, engine=LOCAL)
    assert _without_wall_time(ray_rows) == _without_wall_time(local_rows)
    assert [row["trial"] for row in ray_rows] == [0, 1, 2]
    assert on_ray["position_error_mm"] == local["position_error_mm"]
    assert fractions == pytest.approx([1 / 3, 2 / 3, 1.0])


def test_a_sweep_on_ray_is_the_local_pool_s(scenario):
    kwargs = dict(scenario=scenario, frequencies_hz=[150.0, 200.0], duty_cycle=0.5,
                  pulse_period_s=0.1, drift_seconds=0.05, rotation_seconds=0.7)
    assert sweep_frequency(**kwargs, engine=RAY) == sweep_frequency(**kwargs, engine=LOCAL)
