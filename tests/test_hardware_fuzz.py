"""Property tests (hypothesis) of what crosses the driver's boundaries: the LCM command
decoding and checks, and the CAN frame parsing, alone and inside a running driver and
emulator. Bounded: a few hundred examples each, no example database."""

import math

import can
import numpy as np
import pytest
from hardware_rig import Rig, command_message
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from vfm_drake.config import SteeringParams
from vfm_drake.hardware import can_protocol as cp
from vfm_drake.hardware.command_check import (
    COMMAND_SIZE,
    MalformedCommand,
    command_error,
    decode_command,
)
from vfm_drake.lcmtypes import lcmt_vfm_command

FAST = settings(max_examples=300, deadline=None, database=None)
ON_RIG = settings(max_examples=100, deadline=None, database=None,
                  suppress_health_check=[HealthCheck.function_scoped_fixture])
_FINGERPRINT = lcmt_vfm_command._get_packed_fingerprint()
# Half an encoder count [rad]: how far the float32 of a steering target may be from it.
_HALF_COUNT_RAD = 0.5 * 2 * math.pi / SteeringParams().counts_per_rev

any_float = st.floats(allow_nan=True, allow_infinity=True)


def field(low, high, *edges):
    """Any float, or one near the field's range [low, high] or on its edges."""
    return st.one_of(any_float, st.floats(low, high), st.sampled_from(edges + (0.0, -0.0)))


utimes = st.integers(-2**63, 2**63 - 1)
commands = st.builds(command_message, utimes, field(-2e4, 2e4, 1e4, -1e4, 3.5e38),
                     field(-10.0, 2000.0, 1000.0, 5e-324), field(-0.5, 1.5, 1.0),
                     field(-1.0, 100.0, 0.001, 65.535, 1e-4))
# Bytes that look like a command: its fingerprint, then anything.
near_commands = st.binary(max_size=64).map(lambda tail: _FINGERPRINT + tail)
frames = st.builds(
    lambda id_, extended, remote, error, data: can.Message(
        arbitration_id=id_, is_extended_id=extended, is_remote_frame=remote,
        is_error_frame=error, data=data, check=False),
    st.one_of(st.just(cp.NODE_ID), st.integers(0, 0x1FFFFFFF)), st.booleans(),
    st.booleans(), st.booleans(), st.binary(max_size=64))
vfm_frames = st.builds(
    lambda data: can.Message(arbitration_id=cp.NODE_ID, is_extended_id=False, data=data),
    st.one_of(st.binary(min_size=8, max_size=8), st.binary(max_size=12),
              st.tuples(st.sampled_from(cp.COMMANDS + (0x23, cp.REPLY_UNKNOWN)),
                        st.binary(min_size=7, max_size=7)).map(
                  lambda t: bytes([t[0]]) + t[1])))


def _in_range(c) -> bool:
    """The ranges of vfm_drake.hardware.command_check's docstring, written out again."""
    finite = all(map(math.isfinite, (c.steering_angle_rad, c.motor_frequency_hz,
                                      c.duty_cycle, c.pulse_period_s)))
    on = finite and c.motor_frequency_hz > 0
    return finite and abs(c.steering_angle_rad) <= 1e4 \
        and 0 <= c.motor_frequency_hz <= 1000 and 0 <= c.duty_cycle <= 1 \
        and (0.001 <= c.pulse_period_s <= 65.535 if on else c.pulse_period_s >= 0)


@FAST
@given(st.one_of(st.binary(max_size=128), near_commands))
def test_any_bytes_decode_to_a_command_or_are_malformed(data):
    try:
        message = decode_command(data)
    except MalformedCommand:
        assert len(data) != COMMAND_SIZE or not data.startswith(_FINGERPRINT)
        return
    assert message.encode() == data


@FAST
@given(commands, st.binary(min_size=1, max_size=32), st.integers(1, COMMAND_SIZE))
def test_a_command_decodes_exactly_and_only_without_extra_or_missing_bytes(
        command, extra, missing):
    data = command.encode()
    decoded = decode_command(data)
    for name in ("steering_angle_rad", "motor_frequency_hz", "duty_cycle",
                 "pulse_period_s"):
        np.testing.assert_equal(getattr(decoded, name), getattr(command, name))
    assert decoded.utime == command.utime
    for malformed in (data + extra, data[:-missing]):
        with pytest.raises(MalformedCommand):
            decode_command(malformed)


@FAST
@given(commands)
def test_a_command_passes_the_checks_exactly_when_in_range_and_then_packs(command):
    error = command_error(command)
    assert (error is None) == _in_range(command), error
    if error is not None:
        assert isinstance(error, str) and "\n" not in error
        return
    target = cp.decode(cp.encode(cp.Frame(cp.CMD_ABSOLUTE, value=command.steering_angle_rad)))
    assert abs(target.value - command.steering_angle_rad) <= _HALF_COUNT_RAD
    if command.motor_frequency_hz > 0:
        drive = cp.decode(cp.encode(cp.vibration_frame(
            command.motor_frequency_hz, command.duty_cycle, command.pulse_period_s)))
        assert abs(drive.flag / 255 - command.duty_cycle) <= 0.5 / 255
        assert abs(1e-3 * drive.period_ms - command.pulse_period_s) <= 0.5e-3


@FAST
@given(frames)
def test_any_can_frame_parses_or_is_malformed(message):
    try:
        frame = cp.decode(message)
    except cp.MalformedFrame:
        return
    assert len(message.data) == 8 and not message.is_remote_frame
    assert cp.encode(frame).data == message.data


@FAST
@given(st.sampled_from(cp.COMMANDS + (cp.REPLY_UNKNOWN,)), st.integers(0, 255),
       st.integers(0, 65535), st.floats(width=32, allow_nan=False, allow_infinity=False))
def test_a_frame_round_trips(code, flag, period_ms, value):
    frame = cp.Frame(code, flag, period_ms, value)
    assert cp.decode(cp.encode(frame)) == frame


@pytest.fixture
def rig():
    """One driver and emulator, homed and running, for all the examples of a test."""
    r = Rig()
    r.run(1.0)
    assert r.driver.stage == "running"
    yield r
    r.close()


@ON_RIG
@given(st.lists(st.one_of(commands, st.binary(max_size=64), near_commands), max_size=8))
def test_the_driver_survives_any_messages_and_forwards_only_valid_drives(rig, messages):
    errors, drive = rig.driver.driver_error_count, rig.emulator.vibration[0]
    for message in messages:
        rig.publish(message.encode() if isinstance(message, lcmt_vfm_command) else message)
        if isinstance(message, lcmt_vfm_command) and _in_range(message):
            drive = message.motor_frequency_hz
        rig.run(0.005)
        # The firmware vibrates at the last valid command's frequency, or not at all.
        applied = rig.emulator.vibration[0]
        assert applied == 0.0 or applied == pytest.approx(drive, rel=1e-6)
    assert rig.driver.driver_error_count == errors and rig.driver.stage == "running"


@ON_RIG
@given(st.lists(st.one_of(frames, vfm_frames), max_size=8))
def test_the_driver_and_emulator_survive_any_can_frames(rig, messages):
    errors, statuses = rig.driver.driver_error_count, len(rig.statuses)
    for message in messages:
        rig.spare.send(message)
    rig.run(0.01)
    assert rig.driver.driver_error_count == errors and len(rig.statuses) == statuses + 2
    while rig.spare.recv(timeout=0.0) is not None:
        pass
