"""The drive gain (estimation/drive_gain.py): the rotor's speed fraction through the duty
pulses as a first-order lag, and its integral, the drive time PoseFilter moves the COM by."""

import math

import pytest

from vfm_drake.estimation import drive_gain

UP, DOWN = 0.020, 0.040  # the ERM's spin-up and spin-down time constants [s]
DUTY = (240.0, 0.5, 0.1)  # the translation drive: 50 % pulses of 0.1 s


def test_a_steady_pulse_train_drives_for_its_duty():
    """A linear lag keeps a periodic input's mean: once the start-up has died away, with
    equal spin-up and spin-down constants the drive time over whole pulse periods is the
    duty times their length, and the gain comes back to the same value each period. The
    ERM spins down slower than it spins up, so its drive outlasts the pulse: more than the
    duty."""
    for up, down in ((UP, UP), (DOWN, DOWN), (UP, DOWN)):
        gain, _ = drive_gain.advance(0.0, 0.0, 2.0, DUTY, up, down)  # 20 periods: settled
        start = gain
        gain, tau = drive_gain.advance(gain, 2.0, 3.0, DUTY, up, down)
        assert gain == pytest.approx(start, rel=1e-6)
        if up == down:
            assert tau == pytest.approx(0.5 * 1.0, rel=1e-6)
        else:
            assert tau > 0.5 * 1.0


def test_the_drive_follows_the_rotor_lag_on_and_off():
    """Commanded on from rest the gain rises as 1 - exp(-t / spin-up), its integral
    t - tau_up (1 - exp(-t / tau_up)); commanded off it decays as exp(-t / spin-down). The
    motor off drives nothing: the gain only decays."""
    on = (240.0, 1.0, 0.1)
    gain, tau = drive_gain.advance(0.0, 0.0, 0.05, on, UP, DOWN)
    assert gain == pytest.approx(1.0 - math.exp(-0.05 / UP))
    assert tau == pytest.approx(0.05 - UP * (1.0 - math.exp(-0.05 / UP)))
    off = (0.0, 0.5, 0.1)
    later, coast = drive_gain.advance(gain, 0.05, 0.15, off, UP, DOWN)
    assert later == pytest.approx(gain * math.exp(-0.1 / DOWN))
    assert coast == pytest.approx(gain * DOWN * (1.0 - math.exp(-0.1 / DOWN)))
    assert not drive_gain.drive_on(off) and drive_gain.mean_gain(off) == 0.0
    assert drive_gain.mean_gain(DUTY) == 0.5


def test_the_record_interpolates_a_capture_between_updates_and_flags_a_start():
    """The record's drive time at a capture between two updates lies between theirs, and
    a command on after one off is flagged as a drive started (its drift then new); the
    record lives at its offset in the filter's state, the rest left alone."""
    record = [7.0] * 5 + [0.0] * drive_gain.RECORD_SIZE
    assert not drive_gain.record(record, 5, 1.0 / 60.0, (0.0, 0.5, 0.1), UP, DOWN)
    assert drive_gain.record(record, 5, 2.0 / 60.0, DUTY, UP, DOWN)
    assert not drive_gain.record(record, 5, 3.0 / 60.0, DUTY, UP, DOWN)
    before = drive_gain.drive_time_at(record, 5, 2.0 / 60.0)
    after = drive_gain.drive_time_at(record, 5, 3.0 / 60.0)
    assert before < drive_gain.drive_time_at(record, 5, 2.5 / 60.0) < after
    assert record[:5] == [7.0] * 5
