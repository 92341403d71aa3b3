"""PoseWindow alone, fed estimates one camera period at a time."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from vfm_drake.config import ControllerParams
from vfm_drake.estimation.pose_window import PoseWindow

PERIOD = 0.01


class Bench:
    def __init__(self, position_window_s=0.06, rate_window_s=0.06, period=PERIOD):
        self.period = period
        self.system = PoseWindow(period_s=period, position_window_s=position_window_s,
                                 rate_window_s=rate_window_s)
        self.simulator = Simulator(self.system)
        self.context = self.simulator.get_mutable_context()
        self.ticks = 0

    def feed(self, x=0.0, y=0.0, psi=0.0):
        """The estimate at the next sample (x, y [m], psi [rad]); returns the outputs then,
        before that sample is stored."""
        if self.ticks > 0:
            self.simulator.AdvanceTo(self.ticks * self.period)  # the previous one stored
        self.system.GetInputPort("estimated_state").FixValue(
            self.context, [math.hypot(x, y), math.atan2(y, x), psi])
        self.ticks += 1
        return {name: self.system.GetOutputPort(name).Eval(self.context).copy() for name in
                ("com_position", "com_position_smoothed", "psi_unwrapped", "psi_smoothed",
                 "psidot")}


def test_the_windows_are_as_long_as_controller_params_ask():
    """The defaults at 60 Hz: 0.2 s of positions is 12 samples, the rate's 0.2 s spans 13
    samples (12 periods); each includes the current estimate."""
    p = ControllerParams()
    window = PoseWindow(period_s=p.period_s, position_window_s=p.position_filter_window_s,
                        rate_window_s=p.rate_window_s)
    assert (window.position_samples, window.psi_samples) == (12, 13)
    short = PoseWindow(period_s=0.1, position_window_s=0.01, rate_window_s=0.01)
    assert (short.position_samples, short.psi_samples) == (1, 2)


def test_the_smoothed_position_is_the_mean_of_the_last_n_estimates():
    """Window 6: after x = 0, 1, ..., 9 mm the smoothed x is the mean of 4..9 mm."""
    bench = Bench()
    for k in range(10):
        out = bench.feed(x=1e-3 * k, y=2e-3)
    assert out["com_position_smoothed"] == pytest.approx([6.5e-3, 2e-3], abs=1e-15)


def test_the_position_now_does_not_lag_a_com_at_constant_velocity():
    """5 mm/s along x: the line fit is where the COM is now, the mean half a window (2.5
    periods) behind it; until two samples, the current estimate."""
    bench = Bench()
    v = 0.005
    assert bench.feed(x=0.002, y=0.001)["com_position"] == pytest.approx([0.002, 0.001])
    for k in range(1, 10):
        out = bench.feed(x=0.002 + v * PERIOD * k, y=0.001)
    now = 0.002 + v * PERIOD * 9
    assert out["com_position"] == pytest.approx([now, 0.001], abs=1e-12)
    assert out["com_position_smoothed"][0] == pytest.approx(now - 2.5 * v * PERIOD, abs=1e-12)


def test_the_position_now_of_a_still_noisy_com_is_the_least_squares_line_at_the_last_sample():
    bench = Bench()
    rng = np.random.default_rng(3)
    xs, ys = 0.003 + 5e-4 * rng.standard_normal((2, 6))
    for x, y in zip(xs, ys):
        out = bench.feed(x=x, y=y)
    k = np.arange(6)
    expected = [np.polyval(np.polyfit(k, v, 1), k[-1]) for v in (xs, ys)]
    assert out["com_position"] == pytest.approx(expected, abs=1e-12)


def test_psi_is_unwrapped_across_pi():
    bench = Bench()
    outs = [bench.feed(psi=psi)["psi_unwrapped"][0] for psi in (3.0, 3.1, -3.1, -3.0)]
    assert outs == pytest.approx([3.0, 3.1, 2 * math.pi - 3.1, 2 * math.pi - 3.0])


def test_psidot_is_the_rate_of_a_steady_turn_once_the_window_is_full():
    """Turning at -2 rad/s through -pi: psidot_hat is exactly -2 rad/s once the 7-sample
    window is full (nan before); psi_smoothed is the window's mean."""
    bench = Bench()
    rate = -2.0
    psis = [-3.0 + rate * PERIOD * k for k in range(10)]
    outs = [bench.feed(psi=math.remainder(psi, 2 * math.pi)) for psi in psis]
    assert all(math.isnan(out["psidot"][0]) for out in outs[:6])
    assert [out["psidot"][0] for out in outs[6:]] == pytest.approx([rate] * 4)
    assert outs[-1]["psi_smoothed"][0] == pytest.approx(np.mean(psis[-7:]))
