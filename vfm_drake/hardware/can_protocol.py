"""The VFM firmware's CAN protocol (docs/design.md, "Hardware"), byte for byte as the
public firmware (noamnh/VFM_Firmware, CAN_Communication.cpp) speaks it, plus our ERM
extension.

Every frame is a classic 8-byte data frame on the node id 0x201, in both directions (the
firmware replies with its own id; a CAN controller does not receive its own frames, so the
direction is never ambiguous on a two-node bus). Byte 0 is the command code:

| code | command | request bytes | reply |
|---|---|---|---|
| 0x17 | start | - | byte 1 = 1 started / 0 refused (not homed) |
| 0x18 | stop | - | echo |
| 0x19 | home | - | echo, sent when homing is done |
| 0x20 | absolute position | 4..7 float32 target [rad] | 4..7 float32 measured [rad] |
| 0x21 | incremental position | 4..7 float32 step [rad] | 4..7 float32 measured [rad] |
| 0x22 | ERM drive (**ours**) | see below | byte 1 = 1 vibrating / 0 off, 4..7 measured |
| 0xFF | (reply only) unknown command | | |

The ERM drive request (0x22): byte 1 duty cycle in 1/255 (0..255), bytes 2..3 uint16
pulse period [ms] (1..65535), bytes 4..7 float32 frequency [Hz] (0 = off); its ranges are
``vibration_error``'s.

Numbers are little-endian (the STM32's memcpy). The firmware parses bytes 2..3 of the
position commands as a "vibration" field it never applies; we send zeros there and carry
the ERM drive in the reserved code 0x22 instead (0x23 stays reserved). A stop (0x18) also
turns the vibration off in our extension.
"""

from __future__ import annotations

import dataclasses as dc
import math
import struct

import can

NODE_ID = 0x201
CMD_START = 0x17
CMD_STOP = 0x18
CMD_HOME = 0x19
CMD_ABSOLUTE = 0x20
CMD_INCREMENTAL = 0x21
CMD_VIBRATION = 0x22
REPLY_UNKNOWN = 0xFF
COMMANDS = (CMD_START, CMD_STOP, CMD_HOME, CMD_ABSOLUTE, CMD_INCREMENTAL, CMD_VIBRATION)
# The ERM extension's ranges: what fits its bytes (the period in whole ms of a uint16), and
# a frequency bound well above the ERM's (the controller drives it at 168 to 240 Hz).
MIN_PULSE_PERIOD_S = 0.001
MAX_PULSE_PERIOD_S = 65.535
MAX_FREQUENCY_HZ = 1000.0


class MalformedFrame(ValueError):
    """A frame on the VFM's id that is not a valid command or reply."""


@dc.dataclass(frozen=True)
class Frame:
    """A decoded frame: ``code`` (byte 0), ``flag`` (byte 1), ``period_ms`` (bytes 2..3)
    and ``value`` (the float32 of bytes 4..7: an angle [rad] or a frequency [Hz])."""

    code: int
    flag: int = 0
    period_ms: int = 0
    value: float = 0.0


def encode(frame: Frame) -> can.Message:
    """The CAN message of ``frame`` on NODE_ID."""
    data = struct.pack("<BBHf", frame.code, frame.flag, frame.period_ms, frame.value)
    return can.Message(arbitration_id=NODE_ID, is_extended_id=False, data=data)


def decode(message: can.Message, *, allowed=COMMANDS + (REPLY_UNKNOWN,)) -> Frame:
    """The Frame of a message on NODE_ID; raises MalformedFrame unless it is an 8-byte
    data frame with a code in ``allowed`` and a finite float."""
    if message.is_remote_frame or message.is_error_frame or len(message.data) != 8:
        raise MalformedFrame(f"not an 8-byte data frame: {message}")
    code, flag, period_ms, value = struct.unpack("<BBHf", bytes(message.data))
    if code not in allowed:
        raise MalformedFrame(f"unknown code 0x{code:02X}")
    if not math.isfinite(value):
        raise MalformedFrame(f"code 0x{code:02X} carries a non-finite value")
    return Frame(code, flag, period_ms, value)


def vibration_error(frequency_hz: float, duty_cycle: float, pulse_period_s: float):
    """Why an ERM drive with ``frequency_hz`` > 0 [Hz], ``duty_cycle`` and
    ``pulse_period_s`` [s] does not fit the 0x22 request (a one-line reason), or None."""
    if not (math.isfinite(frequency_hz) and 0.0 < frequency_hz <= MAX_FREQUENCY_HZ):
        return f"motor_frequency_hz {frequency_hz}: must be in (0, {MAX_FREQUENCY_HZ}] Hz"
    if not (math.isfinite(duty_cycle) and 0.0 <= duty_cycle <= 1.0):
        return f"duty_cycle {duty_cycle}: must be in [0, 1]"
    if not (math.isfinite(pulse_period_s)
            and MIN_PULSE_PERIOD_S <= pulse_period_s <= MAX_PULSE_PERIOD_S):
        return (f"pulse_period_s {pulse_period_s}: must be in [{MIN_PULSE_PERIOD_S}, "
                f"{MAX_PULSE_PERIOD_S}] s")
    return None


def vibration_frame(frequency_hz: float, duty_cycle: float, pulse_period_s: float) -> Frame:
    """The 0x22 request for an ERM drive (``frequency_hz`` > 0); raises ValueError with
    ``vibration_error``'s reason when a value does not fit."""
    error = vibration_error(frequency_hz, duty_cycle, pulse_period_s)
    if error is not None:
        raise ValueError(error)
    return Frame(CMD_VIBRATION, round(255 * duty_cycle), round(1e3 * pulse_period_s),
                 frequency_hz)


def vibration_off_frame() -> Frame:
    """The 0x22 request that turns the ERM off."""
    return Frame(CMD_VIBRATION, 0, 1, 0.0)
