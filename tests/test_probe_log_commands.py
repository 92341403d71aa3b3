"""Issue 16: a hardware probe log's commands as the station applied them, from its
statuses (lcmt_vfm_status.last_command_utime on the station's clock)."""

import numpy as np

from vfm_drake.calibration.probe_log import _applied_commands
from vfm_drake.lcmtypes import lcmt_vfm_status


def _status(utime, applied, frequency_hz):
    s = lcmt_vfm_status()
    s.utime, s.last_command_utime, s.motor_frequency_hz = utime, applied, frequency_hz
    return s


# The probe's commands on its clock [us]: (utime, steering [rad], frequency [Hz], duty,
# pulse period [s]), every 10 ms.
COMMANDS = np.array([(1000 + 10000 * k, 0.01 * k, 200.0, 1.0, 0.1) for k in range(6)])


def test_commands_are_replayed_when_the_statuses_say_they_were_applied():
    # On the station's clock (5 s ahead): command 1 lost (command 2 reached the station
    # within the same period), command 3 applied for two periods, then a status with the
    # vibration off (a stale command: a fault).
    statuses = [_status(5_000_000, 1000, 200.0), _status(5_010_000, 21000, 200.0),
                _status(5_020_000, 31000, 200.0), _status(5_030_000, 31000, 200.0),
                _status(5_040_000, 41000, 200.0), _status(5_050_000, 41000, 0.0)]
    applied = _applied_commands(statuses, COMMANDS)
    assert applied[:, 0].tolist() == [5_000_000, 5_010_000, 5_020_000, 5_040_000,
                                      5_050_000]
    assert applied[:, 1].tolist() == [0.0, 0.02, 0.03, 0.04, 0.04]  # command 1 never
    assert applied[:, 2].tolist() == [200.0, 200.0, 200.0, 200.0, 0.0]


def test_without_such_statuses_the_commands_are_on_the_one_clock():
    # The simulated station's statuses (the probe's StatusMessageEncoder) name no command.
    statuses = [_status(1000 + 10000 * k, 0, 200.0) for k in range(6)]
    assert np.array_equal(_applied_commands(statuses, COMMANDS), COMMANDS)
