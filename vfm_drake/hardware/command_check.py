"""The one check of a VFM_COMMAND, applied alike by the driver (vfm_drake.hardware.driver)
and the software-in-the-loop process (vfm_drake.hardware.sil).

``decode_command`` takes the message's bytes: exactly an lcmt_vfm_command (its
fingerprint and 40 bytes of fields), or MalformedCommand. lcm-gen's decoder reads what it
needs and ignores the rest, so a valid command with trailing bytes would pass it.

``command_error`` says why a decoded command must not be applied (one line naming the field,
the value and the allowed range), or None:

- ``steering_angle_rad``: finite, |alpha| <= MAX_STEERING_ANGLE_RAD (1e4 rad, 1592 turns).
  The firmware turns the target into encoder counts in float32 (445.6 counts/rad); up to
  1e4 rad that target is exact to half a count, and every such angle fits the float32 of
  the 0x20 request (a finite 1e39 does not, and cannot be packed at all);
- ``motor_frequency_hz``: finite, in [0, 1000] Hz, 0 = off;
- ``duty_cycle``: finite, in [0, 1];
- ``pulse_period_s``: finite and >= 0; while the motor is on (frequency > 0) in
  [0.001, 65.535] s, what the 0x22 request's whole milliseconds in a uint16 hold.

The controller's "off" command (0 Hz with duty and period 0 before its first drive) is
valid; its duty and period are then not applied.
"""

from __future__ import annotations

import math

from vfm_drake.hardware import can_protocol as cp
from vfm_drake.lcmtypes import lcmt_vfm_command

MAX_STEERING_ANGLE_RAD = 1e4
COMMAND_SIZE = len(lcmt_vfm_command().encode())   # 8 bytes of fingerprint + 40 of fields


class MalformedCommand(ValueError):
    """Bytes on VFM_COMMAND that are not exactly one lcmt_vfm_command."""


def decode_command(data: bytes) -> lcmt_vfm_command:
    """The lcmt_vfm_command of ``data``; raises MalformedCommand unless ``data`` is one
    exactly (right fingerprint, no byte missing or left over)."""
    if len(data) != COMMAND_SIZE:
        raise MalformedCommand(f"{len(data)} bytes: an lcmt_vfm_command has {COMMAND_SIZE}")
    try:
        return lcmt_vfm_command.decode(bytes(data))
    except ValueError as e:   # lcm-gen's decoder: a wrong fingerprint
        raise MalformedCommand(f"not an lcmt_vfm_command: {e}") from e


def command_error(command: lcmt_vfm_command):
    """Why ``command`` must not be applied (one line), or None; see the module docstring."""
    angle = command.steering_angle_rad
    if not (math.isfinite(angle) and abs(angle) <= MAX_STEERING_ANGLE_RAD):
        return (f"steering_angle_rad {angle}: must be finite with |alpha| <= "
                f"{MAX_STEERING_ANGLE_RAD:g} rad")
    frequency, duty, period = (command.motor_frequency_hz, command.duty_cycle,
                               command.pulse_period_s)
    if frequency > 0.0:
        return cp.vibration_error(frequency, duty, period)
    if not (math.isfinite(frequency) and frequency == 0.0):
        return f"motor_frequency_hz {frequency}: must be in [0, {cp.MAX_FREQUENCY_HZ}] Hz"
    if not (math.isfinite(duty) and 0.0 <= duty <= 1.0):
        return f"duty_cycle {duty}: must be in [0, 1]"
    if not (math.isfinite(period) and period >= 0.0):
        return f"pulse_period_s {period}: must be finite and >= 0 (the motor is off)"
    return None
