"""read_probe_log: a probe's LCM log (vfm_drake.calibration.probe) as its segments, each
with its start pose, its commands and its measured poses, on the station's clock.

Every time is on the station's clock: the segment markers' and the poses' capture times
already (the probe runs its protocol on it and stamps each estimate with its frame's own
time). The commands are the whole run's (replay simulates the shaft through all of it):
on the simulated station the probe's own, on its one clock; on hardware the ones the
driver's (or the SIL's) statuses report applied, each from the first status that
reports it (lcmt_vfm_status.last_command_utime, on the station's clock), the vibration
off where a status reports it off (a fault, a stale command). A command no status
reports was never applied: the station samples the latest command at its own period, so
of two that reach it within one period the first is lost (a quarter of the probe's
10 ms commands at the SIL's 10 ms blocks), and replaying it at a time guessed between
its neighbours' put the shaft's ramps a command late in a quarter of the blocks.

A log that cannot be identified from raises InputError, one line naming the file and
what is wrong: not a file, empty, not an LCM log or cut short inside
an event, none of the probe's channels, a message that does not decode, no segment
markers, or no end marker (the probe stopped before its protocol ended).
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
from vfm_drake.lcmtypes import (
    lcmt_vfm_command,
    lcmt_vfm_pose,
    lcmt_vfm_probe_segment,
    lcmt_vfm_status,
)
from vfm_drake.lcmtypes.channels import (
    COMMAND_CHANNEL,
    POSE_CHANNEL,
    SEGMENT_CHANNEL,
    STATUS_CHANNEL,
)

_TYPES = {COMMAND_CHANNEL: lcmt_vfm_command, POSE_CHANNEL: lcmt_vfm_pose,
          SEGMENT_CHANNEL: lcmt_vfm_probe_segment}
# Read as well when present: the driver's (or the SIL's) first shaft reading is the
# shaft's start (the probe's own reading is 0 until a status arrives).
_OPTIONAL_TYPES = {STATUS_CHANNEL: lcmt_vfm_status}


@dc.dataclass
class SegmentData:
    """One fitted segment of a probe log, its times [s] relative to the start of its
    action, ``start_time_s`` on the station's clock (its rest is not fitted).

    - ``start``: the object's (x [m], y [m], psi [rad], vx [m/s], vy [m/s], psidot
      [rad/s]) in O at the action's start: the mean of the estimates of the rest's last
      HOLD_S, where the object is still;
    - ``times`` and ``poses``: the valid estimates' capture times in (0, duration] and
      (x [m], y [m], psi [rad]) in O, psi unwrapped from the start's;
    - ``hold_poses``: the estimates ``start`` was averaged from, likewise.
    """

    index: int
    kind: str
    name: str
    start_time_s: float
    duration_s: float
    start: tuple
    times: np.ndarray
    poses: np.ndarray
    hold_poses: np.ndarray


@dc.dataclass
class ProbeLog:
    """A probe log: its protocol, every segment's marker, the fitted segments' data, and
    the whole run's commands as applied: ``command_times`` [s] on the station's clock and
    ``commands`` rows (steering [rad], frequency [Hz], duty, pulse period [s]), and the
    shaft angle measured first [rad]."""

    path: str
    protocol: str
    markers: list
    segments: list
    command_times: np.ndarray
    commands: np.ndarray
    initial_shaft_rad: float


def read_probe_log(path: str) -> ProbeLog:
    """The probe log at ``path``, its fitted segments (``fit`` markers) with data; raises
    InputError (one line) on a log that is not a whole probe log."""
    messages = _read_messages(path)
    markers = {}
    for m in messages[SEGMENT_CHANNEL]:  # the last of each (the times do not change)
        markers[m.index] = m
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
    commands = _applied_commands(messages[STATUS_CHANNEL],
                                 _command_table(messages[COMMAND_CHANNEL]))
    poses = _pose_table(messages[POSE_CHANNEL])
    segments = [_segment(markers[k], commands, poses, path) for k in range(count)
                if markers[k].fit]
    return ProbeLog(path=path, protocol=markers[0].protocol,
                    markers=[markers[k] for k in range(count)], segments=segments,
                    command_times=1e-6 * commands[:, 0], commands=commands[:, 1:],
                    initial_shaft_rad=_initial_shaft(messages, poses))


def _read_messages(path: str) -> dict:
    """The decoded messages of the probe's channels, by channel."""
    if not os.path.isfile(path):
        raise InputError(f"{path}: no such file")
    if os.path.getsize(path) == 0:
        raise InputError(f"{path}: the log is empty")
    messages = {channel: [] for channel in {**_TYPES, **_OPTIONAL_TYPES}}
    seen = set()
    try:
        for event in lcm_python.EventLog(path, "r"):
            seen.add(event.channel)
            kind = _TYPES.get(event.channel) or _OPTIONAL_TYPES.get(event.channel)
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


def _applied_commands(statuses, commands: np.ndarray) -> np.ndarray:
    """The commands as the station applied them: _command_table rows with their utimes
    on the station's clock [us]. Each status that reports a logged command applied
    (last_command_utime) gives a row at its own utime with that command, its frequency 0
    where the status reports the vibration off (motor_frequency_hz 0: a fault, a stale
    command); consecutive equal rows are merged. ``commands`` unchanged without such
    statuses (the simulated station: its commands are on its one clock)."""
    by_utime = {int(row[0]): row for row in commands}
    rows = []
    for m in sorted(statuses, key=lambda m: m.utime):
        command = by_utime.get(m.last_command_utime)
        if command is None:
            continue
        row = (float(m.utime), *command[1:])
        if m.motor_frequency_hz <= 0.0:
            row = (row[0], row[1], 0.0, *row[3:])
        if not rows or rows[-1][1:] != row[1:]:
            rows.append(row)
    return np.array(rows, dtype=float) if len(rows) >= 2 else commands


def _initial_shaft(messages, poses) -> float:
    """The shaft's first measured angle [rad]: the first status's, else the first pose
    message's."""
    statuses = messages[STATUS_CHANNEL]
    if statuses:
        return float(min(statuses, key=lambda m: m.utime).steering_angle_measured_rad)
    return float(poses[0, 6])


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
    action, end = float(marker.action_utime), float(marker.end_utime)
    in_action = (commands[:, 0] >= action) & (commands[:, 0] < end)
    # The estimates, one per frame (capture time), valid only.
    valid = poses[poses[:, 5] > 0.5]
    _, first = np.unique(valid[:, 1], return_index=True)
    frames = valid[first]
    hold = frames[(frames[:, 1] >= action - 1e6 * HOLD_S) & (frames[:, 1] < action)]
    measured = frames[(frames[:, 1] > action) & (frames[:, 1] <= end)]
    if not in_action.any() or len(hold) == 0 or len(measured) == 0:
        raise InputError(f"{path}: segment {marker.index} ({marker.name}) has no commands "
                         "or no valid pose estimates before or during its action")
    state = _start_state(hold, action)
    return SegmentData(
        index=marker.index, kind=marker.kind, name=marker.name,
        start_time_s=1e-6 * action, duration_s=1e-6 * (end - action), start=state,
        times=1e-6 * (measured[:, 1] - action), poses=_cartesian(measured, state[2]),
        hold_poses=_cartesian(hold, state[2]))


def _cartesian(frames, psi0: float) -> np.ndarray:
    """(x, y, psi) rows of _pose_table rows, psi unwrapped from ``psi0``."""
    psi = np.unwrap(np.concatenate([[psi0], frames[:, 4]]))[1:]
    xy = frames[:, 2:3] * np.column_stack([np.cos(frames[:, 3]), np.sin(frames[:, 3])])
    return np.column_stack([xy, psi])


def _start_state(hold, start_utime) -> tuple:
    """(x, y, psi, vx, vy, psidot) at ``start_utime`` from the estimates ``hold`` (rows
    of _pose_table) of the rest's still end: their mean pose, at rest. (A velocity fitted
    to the noise of a still object is noise, and it changes when a stroke catches the
    object: the protocol's rests are long enough for the object to stop.)"""
    x = hold[:, 2] * np.cos(hold[:, 3])
    y = hold[:, 2] * np.sin(hold[:, 3])
    psi = math.atan2(float(np.mean(np.sin(hold[:, 4]))), float(np.mean(np.cos(hold[:, 4]))))
    return (float(np.mean(x)), float(np.mean(y)), psi, 0.0, 0.0, 0.0)
