"""The discrete stick-slip law against an independent, event-driven integration of the
same continuous law (tests/exact_stick_slip.py)."""

import pytest
from exact_stick_slip import mean_drift_velocity

from vfm_drake.physics.averaged import slip_threshold_ratio
from vfm_drake.physics.averaged_calibration import mean_velocity_in_similarity_units

CYCLES = 40


@pytest.mark.parametrize("a", [1.0, 1.5, 3.0, 6.0])
def test_discrete_law_converges_to_the_exact_integration(scenario, a):
    """1024 steps per cycle: within 0.5 %. The station's coarsest resolution, 62.5 us at
    300 Hz (53.3 steps per cycle): within 4 %."""
    c, erm = scenario.contact, scenario.erm
    exact = mean_drift_velocity(a, c.static_friction, c.kinetic_friction,
                                erm.normal_force_ratio, cycles=CYCLES)
    assert exact > 0
    fine = mean_velocity_in_similarity_units(a, c, erm, lateral_force=0.0, cycles=CYCLES,
                                             steps_per_cycle=1024)[0]
    assert fine == pytest.approx(exact, rel=5e-3)
    steps = 1.0 / (300.0 * scenario.simulation.cycle_time_step_s)
    coarse = mean_velocity_in_similarity_units(a, c, erm, lateral_force=0.0, cycles=CYCLES,
                                               steps_per_cycle=steps)[0]
    assert coarse == pytest.approx(exact, rel=0.04)


def test_below_the_threshold_of_eq_9_neither_integration_moves(scenario):
    c, erm = scenario.contact, scenario.erm
    a = 0.99 * slip_threshold_ratio(c.static_friction, erm.normal_force_ratio)
    assert mean_drift_velocity(a, c.static_friction, c.kinetic_friction, cycles=5) == 0.0
    assert mean_velocity_in_similarity_units(a, c, erm, lateral_force=0.0, cycles=5,
                                             steps_per_cycle=256) == (0.0, 0.0)
