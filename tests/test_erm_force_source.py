"""ErmForceSource alone: eqs. 3-4, the rotor lag and the duty-cycle pulses."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from vfm_drake.config import ErmParams
from vfm_drake.physics.erm import RotorLag, drive_on
from vfm_drake.systems.erm_force_source import ErmForceSource

H = 5e-5


def run(command, seconds, erm=ErmParams()):
    """Rows (t_k, speed, phase, f_v, f_n) of the state after k updates, k = 0..n; the
    update at t_k = k h uses the command at t_k. Sampled between update times."""
    system = ErmForceSource(erm, H)
    simulator = Simulator(system)
    context = simulator.get_mutable_context()
    system.GetInputPort("motor_command").FixValue(context, command)
    rows = []
    for k in range(int(round(seconds / H)) + 1):
        if k > 0:
            simulator.AdvanceTo((k - 0.5) * H)
        speed, phase = context.get_discrete_state(0).value()
        f_v, f_n = system.GetOutputPort("vibration_force").Eval(context)
        rows.append((k * H, speed, phase, f_v, f_n))
    return np.array(rows)


def test_eqs_3_4_amplitude_and_phase():
    """At steady speed the force has amplitude m l w^2, f_v = A cos, f_n = -A sin (our spin
    sense), and the period of the commanded frequency."""
    erm = ErmParams()
    rows = run([200.0, 1.0, 0.1], 0.5, erm)
    steady = rows[rows[:, 0] > 0.4]
    w = 2 * math.pi * 200.0
    amplitude = erm.eccentric_moment_kg_m * w * w
    assert steady[:, 1] == pytest.approx(w, rel=1e-4)
    assert np.hypot(steady[:, 3], steady[:, 4]) == pytest.approx(amplitude, rel=2e-4)
    phase = steady[:, 2]
    assert steady[:, 3] == pytest.approx(amplitude * np.cos(phase), rel=1e-3, abs=1e-9)
    assert steady[:, 4] == pytest.approx(-amplitude * np.sin(phase), rel=1e-3, abs=1e-9)
    # Upward zero crossings of f_v are one period apart.
    f_v = steady[:, 3]
    crossings = steady[1:, 0][(f_v[:-1] < 0) & (f_v[1:] >= 0)]
    assert np.diff(crossings) == pytest.approx(1 / 200.0, abs=H)


def test_spin_up_and_spin_down_lag():
    """First-order lag: after one time constant the rotor reaches 1 - 1/e of the command;
    after the motor is switched off it decays with the spin-down constant."""
    erm = ErmParams()
    rows = run([150.0, 1.0, 0.1], erm.spin_up_time_constant_s, erm)
    w = 2 * math.pi * 150.0
    assert rows[-1, 1] == pytest.approx(w * (1 - math.exp(-1)), rel=1e-6)
    lag = RotorLag(H, erm.spin_up_time_constant_s, erm.spin_down_time_constant_s)
    speed, phase = w, 0.0
    for _ in range(int(round(erm.spin_down_time_constant_s / H))):
        speed, phase = lag.step(speed, phase, 0.0)
    assert speed == pytest.approx(w * math.exp(-1), rel=1e-6)


def test_duty_cycle_pulses():
    """Duty 0.5 with a 0.1 s period: driven for the first 50 ms of each period. The rotor
    speed follows the exact exponentials of the two phases."""
    erm = ErmParams()
    rows = run([200.0, 0.5, 0.1], 0.2, erm)
    t, speed = rows[:, 0], rows[:, 1]
    w = 2 * math.pi * 200.0
    on_end = w * (1 - math.exp(-0.05 / erm.spin_up_time_constant_s))
    assert np.interp(0.05, t, speed) == pytest.approx(on_end, rel=2e-3)
    off_end = on_end * math.exp(-0.05 / erm.spin_down_time_constant_s)
    assert np.interp(0.10, t, speed) == pytest.approx(off_end, rel=2e-3)
    # Rising only while powered, falling only while off.
    powered = np.array([drive_on(x, 0.5, 0.1) for x in t[:-1]])
    rising = np.diff(speed) > 0
    assert np.all(rising[powered]) and not np.any(rising[~powered])


def test_off_means_no_force():
    rows = run([0.0, 1.0, 0.1], 0.05)
    assert np.all(rows[:, 3:] == 0.0)


@pytest.mark.parametrize("command, field", [([-1.0, 1.0, 0.1], "frequency_hz"),
                                            ([float("nan"), 1.0, 0.1], "frequency_hz"),
                                            ([100.0, 1.5, 0.1], "duty_cycle"),
                                            ([100.0, 0.5, 0.0], "pulse_period_s")])
def test_bad_command_names_the_field(command, field):
    system = ErmForceSource(ErmParams(), H)
    simulator = Simulator(system)
    system.GetInputPort("motor_command").FixValue(simulator.get_mutable_context(), command)
    with pytest.raises(Exception, match=field):
        simulator.AdvanceTo(2 * H)
