"""read_probe_log: a probe's LCM log (vfm_drake.calibration.probe) as its segments, each
with its start pose, its commands and its measured poses, on the probe's clock.

A log that cannot be identified from raises InputError, one line naming the file and
what is wrong: not a file, empty, not an LCM log or cut short inside an event, none of the
probe's channels, a message that does not decode, no segment markers, or no end marker
(the probe stopped before its protocol ended).
"""

from __future__ import annotations

import dataclasses as dc
import math
import os
import struct

import lcm as lcm_python
import numpy as np

from vfm_drake.calibration.protocol import HOLD_S
from vfm_drake.errors import InputError
from vfm_drake.lcmtypes import lcmt_vfm_command, lcmt_vfm_pose, lcmt_vfm_probe_segment
from vfm_drake.lcmtypes.channels import COMMAND_CHANNEL, POSE_CHANNEL, SEGMENT_CHANNEL

_TYPES = {COMMAND_CHANNEL: lcmt_vfm_command, POSE_CHANNEL: lcmt_vfm_pose,
          SEGMENT_CHANNEL: lcmt_vfm_probe_segment}


@dc.dataclass
class SegmentData:
    """One segment of a probe log, its times [s] relative to its action's start
    ``action_time_s`` on the probe's clock.

    - ``start``: (r [m], phi [rad], psi [rad], shaft angle [rad], vx [m/s], vy [m/s],
      psidot [rad/s]) at the action's start: the pose and its rates from a straight line
      fitted to the estimates of the rest's last HOLD_S (the object may still coast
      there), the last measured shaft angle;
    - ``command_times`` and ``commands`` (steering [rad], frequency [Hz], duty, pulse
      period [s]) from the action's start to its end;
    - ``times`` and ``poses``: the valid estimates' capture times in (0, duration] and
      (x [m], y [m], psi [rad]) in O, psi unwrapped.
    """

    index: int
    kind: str
    name: str
    action_time_s: float
    duration_s: float
    start: tuple
    command_times: np.ndarray
    commands: np.ndarray
    times: np.ndarray
    poses: np.ndarray


@dc.dataclass
class ProbeLog:
    """A probe log: its protocol, every segment's marker and the fitted segments' data."""

    path: str
    protocol: str
    markers: list
    segments: list


def read_probe_log(path: str) -> ProbeLog:
    """The probe log at ``path``, its fitted segments (``fit`` markers) with data; raises
    InputError (one line) on a log that is not a whole probe log."""
    messages = _read_messages(path)
    markers = {}
    for m in messages[SEGMENT_CHANNEL]:
        markers.setdefault(m.index, m)
    if not markers:
        raise InputError(f"{path}: no segment markers on {SEGMENT_CHANNEL}: not a log of "
                         "'vfm-drake probe'")
    count = max(m.segment_count for m in markers.values())
    missing = [k for k in range(count + 1) if k not in markers]
    if missing:
        last = "the end marker" if missing[-1] == count else f"segment {missing[-1]}"
        raise InputError(f"{path}: truncated: {len(missing)} of the protocol's {count} "
                         f"segments and its end marker are missing (from {last}); the "
                         "probe did not finish")
    commands = _command_table(messages[COMMAND_CHANNEL])
    poses = _pose_table(messages[POSE_CHANNEL])
    segments = [_segment(markers[k], commands, poses, path) for k in range(count)
                if markers[k].fit]
    return ProbeLog(path=path, protocol=markers[0].protocol,
                    markers=[markers[k] for k in range(count)], segments=segments)


def _read_messages(path: str) -> dict:
    """The decoded messages of the probe's channels, by channel."""
    if not os.path.isfile(path):
        raise InputError(f"{path}: no such file")
    if os.path.getsize(path) == 0:
        raise InputError(f"{path}: the log is empty")
    messages = {channel: [] for channel in _TYPES}
    seen = set()
    try:
        for event in lcm_python.EventLog(path, "r"):
            seen.add(event.channel)
            kind = _TYPES.get(event.channel)
            if kind is None:
                continue
            try:
                messages[event.channel].append(kind.decode(event.data))
            except (ValueError, struct.error) as e:  # a wrong fingerprint, short data
                raise InputError(f"{path}: event {event.eventnum} on {event.channel} does "
                                 f"not decode as {kind.__name__} ({e})") from None
    except (OSError, ValueError) as e:
        raise InputError(f"{path}: not a whole LCM log ({e})") from None
    if not seen:
        raise InputError(f"{path}: no LCM events: not an LCM log")
    absent = [channel for channel in _TYPES if not messages[channel]]
    if len(absent) == len(_TYPES):
        found = ", ".join(sorted(seen))
        raise InputError(f"{path}: wrong channels: it has {found}; a probe log has "
                         + ", ".join(_TYPES))
    if COMMAND_CHANNEL in absent or POSE_CHANNEL in absent:
        raise InputError(f"{path}: no messages on " + " or ".join(
            c for c in (COMMAND_CHANNEL, POSE_CHANNEL) if c in absent)
            + ": a probe log records both")
    return messages


def _command_table(commands) -> np.ndarray:
    """(utime [us], steering, frequency, duty, period) rows, one per utime, in order."""
    rows = {c.utime: (c.utime, c.steering_angle_rad, c.motor_frequency_hz, c.duty_cycle,
                      c.pulse_period_s) for c in commands}
    return np.array([rows[k] for k in sorted(rows)], dtype=float)


def _pose_table(poses) -> np.ndarray:
    """(utime, capture utime, r, phi, psi, valid, shaft) rows in order of utime."""
    rows = sorted((p.utime, p.capture_utime, p.r_m, p.phi_rad, p.psi_rad, float(p.valid),
                   p.steering_angle_measured_rad) for p in poses)
    return np.array(rows, dtype=float)


def _segment(marker, commands, poses, path) -> SegmentData:
    action, end = marker.action_utime, marker.end_utime
    in_action = (commands[:, 0] >= action) & (commands[:, 0] < end)
    # The estimates, one per frame (capture time), valid only.
    valid = poses[poses[:, 5] > 0.5]
    _, first = np.unique(valid[:, 1], return_index=True)
    frames = valid[first]
    hold = frames[(frames[:, 1] >= action - 1e6 * HOLD_S) & (frames[:, 1] < action)]
    measured = frames[(frames[:, 1] > action) & (frames[:, 1] <= end)]
    before = poses[poses[:, 0] <= action]
    if not in_action.any() or len(hold) == 0 or len(measured) == 0 or len(before) == 0:
        raise InputError(f"{path}: segment {marker.index} ({marker.name}) has no commands "
                         "or no valid pose estimates before or during its action")
    start = _start_state(hold, action, float(before[-1, 6]))
    psi0 = start[2]
    psi = np.unwrap(np.concatenate([[psi0], measured[:, 4]]))[1:]
    xy = measured[:, 2:3] * np.column_stack([np.cos(measured[:, 3]), np.sin(measured[:, 3])])
    return SegmentData(
        index=marker.index, kind=marker.kind, name=marker.name,
        action_time_s=1e-6 * action, duration_s=1e-6 * (end - action), start=start,
        command_times=1e-6 * (commands[in_action, 0] - action),
        commands=commands[in_action, 1:], times=1e-6 * (measured[:, 1] - action),
        poses=np.column_stack([xy, psi]))


def _start_state(hold, action_utime, shaft) -> tuple:
    """The start of a segment from its hold window's estimates (rows of _pose_table):
    x, y and psi fitted by straight lines in time, evaluated at the action's start."""
    t = 1e-6 * (hold[:, 1] - action_utime)
    x = hold[:, 2] * np.cos(hold[:, 3])
    y = hold[:, 2] * np.sin(hold[:, 3])
    psi = np.unwrap(hold[:, 4])
    if len(t) < 3:
        x0, y0, psi0 = float(np.mean(x)), float(np.mean(y)), float(psi[-1])
        return (math.hypot(x0, y0), math.atan2(y0, x0), psi0, shaft, 0.0, 0.0, 0.0)
    (vx, x0), (vy, y0), (w, psi0) = (np.polyfit(t, v, 1) for v in (x, y, psi))
    return (math.hypot(x0, y0), math.atan2(y0, x0), math.remainder(psi0, 2 * math.pi),
            shaft, float(vx), float(vy), float(w))
