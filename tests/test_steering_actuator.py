"""SteeringActuator alone: the geared shaft under the firmware loop, and its encoder."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from vfm_drake.config import SteeringParams
from vfm_drake.systems.steering_actuator import SteeringActuator

COUNT = 2 * math.pi / 2800


def run(command, seconds, steering=SteeringParams()):
    system = SteeringActuator(steering)
    simulator = Simulator(system)
    context = simulator.get_mutable_context()
    system.GetInputPort("steering_angle_command").FixValue(context, [command])
    rows = []
    h = steering.control_period_s
    for k in range(int(round(seconds / h)) + 1):
        if k > 0:
            simulator.AdvanceTo((k - 0.5) * h)  # the state after k ticks
        measured = system.GetOutputPort("steering_angle_measured").Eval(context)[0]
        alpha, rate = system.GetOutputPort("shaft_state").Eval(context)
        rows.append((k * h, measured, alpha, rate))
    return np.array(rows)


def test_encoder_has_2800_counts_per_rev():
    assert SteeringParams().counts_per_rev == 2800
    rows = run(1.0, 0.3)
    counts = rows[:, 1] / COUNT
    assert counts == pytest.approx(np.round(counts), abs=1e-6)
    assert np.all(np.abs(rows[:, 2] - rows[:, 1]) < COUNT + 1e-12)


def linear_loop(steering):
    """Velocity gain [1/s] and damping ratio of the proportional firmware loop with the
    motor's first-order lag, outside the breakaway dead band:
    alphadot = w_max kp e / (360 (1 - d_0)) per count of error e."""
    k_v = (steering.no_load_speed_rad_s * steering.proportional_gain_per_count
           / (steering.output_limit * (1 - steering.breakaway_duty))
           * steering.counts_per_rev / (2 * math.pi))
    return k_v, 1 / (2 * math.sqrt(k_v * steering.motor_time_constant_s))


def test_small_step_is_the_linear_second_order_loop():
    """A 40-count step stays inside the unsaturated zone (72 counts): one overshoot as the
    damping ratio of the P loop predicts; the shaft then stops inside the motor's dead band
    and the integral term works the error off to within a count."""
    steering = SteeringParams()
    step = 40 * COUNT
    rows = run(step, 10.0, steering)
    alpha = rows[:, 2]
    _, zeta = linear_loop(steering)
    overshoot = math.exp(-math.pi * zeta / math.sqrt(1 - zeta ** 2))
    assert (np.max(alpha) - step) / step == pytest.approx(overshoot, rel=0.3)
    assert abs(rows[-1, 1] - step) <= COUNT + 1e-12


def test_large_step_slews_then_unwinds():
    """A 1 rad step (445 counts): the clipped PI output drives the shaft at its no-load
    speed; the integral the firmware accumulates meanwhile (clamped at +-360 like its PID)
    overshoots the target, and the error then shrinks without a limit cycle."""
    steering = SteeringParams()
    rows = run(1.0, 2.0, steering)
    t, alpha, rate = rows[:, 0], rows[:, 2], rows[:, 3]
    assert np.max(np.abs(rate)) <= steering.no_load_speed_rad_s
    assert np.max(rate) > 0.9 * steering.no_load_speed_rad_s
    slew_time = 1.0 / steering.no_load_speed_rad_s + steering.motor_time_constant_s
    assert t[np.argmax(alpha >= 1.0)] == pytest.approx(slew_time, rel=0.15)
    after = t > 0.5
    assert np.max(np.abs(rate[after])) < 0.1
    error = np.abs(alpha[after] - 1.0)
    assert error[-1] < error[0] and error[-1] < math.radians(1.0)


def test_negative_and_multi_turn_commands():
    """No end stops and no wrapping: a command of -7 rad turns the shaft past a full turn."""
    rows = run(-7.0, 1.2)
    assert np.min(rows[:, 2]) < -2 * math.pi
    assert rows[-1, 2] == pytest.approx(-7.0, abs=0.2)
