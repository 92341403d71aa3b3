"""The shipped averaged-model table is what the calibration script makes from the cycle
law today (so a change to the law cannot leave a stale table behind)."""

import pytest

from vfm_drake.physics.averaged import load_calibration
from vfm_drake.physics.averaged_calibration import mean_velocity_in_similarity_units
from vfm_drake.physics.erm import TWO_PI


@pytest.mark.parametrize("index", [6, 20, 39])
def test_shipped_table_matches_a_fresh_calibration(scenario, index):
    table = load_calibration()
    assert table.matches(scenario.contact, scenario.erm)
    a = table.amplitude_ratio[index]
    kwargs = dict(cycles=table.cycles, steps_per_cycle=table.steps_per_cycle)
    vx, _ = mean_velocity_in_similarity_units(a, scenario.contact, scenario.erm,
                                              lateral_force=0.0, **kwargs)
    _, vy = mean_velocity_in_similarity_units(a, scenario.contact, scenario.erm,
                                              lateral_force=table.probe_force_ratio, **kwargs)
    assert vx * TWO_PI == pytest.approx(table.drift_speed_ratio[index], rel=1e-6)
    assert table.probe_force_ratio / (vy * TWO_PI) == pytest.approx(
        table.resistance_ratio[index], rel=1e-6)


def test_drift_law_is_positive_and_rising_away_from_the_threshold():
    table = load_calibration()
    strong = [v for a, v in zip(table.amplitude_ratio, table.drift_speed_ratio) if a > 0.75]
    assert all(v > 0 for v in strong)
    assert strong == sorted(strong)
