"""The driver process against 10 000 random and adversarial messages on VFM_COMMAND
(issue 14): it survives, keeps publishing its status at 200 Hz, and counts exactly what it
refused. The driver runs as ``vfm-drake driver --can-interface virtual`` (its emulator in
its process) and the messages come over udpm://...?ttl=0 from this one."""

import json
import math
import os
import signal
import struct
import subprocess
import sys
import time

import lcm
import numpy as np
from hardware_rig import GOOD_COMMAND, command_message, end_process, read_line

from vfm_drake.lcmtypes import lcmt_vfm_status
from vfm_drake.lcmtypes.channels import COMMAND_CHANNEL, STATUS_CHANNEL

_S = lcmt_vfm_status
MESSAGES = 10000
BURST = 100            # back to back, then wait for the driver to count them
BURST_PERIOD_S = 0.05  # a burst every 50 ms at most: the run lasts 5 s or more
MIN_STATUS_RATE_HZ = 150.0
_SIZE = len(command_message().encode())

# Values that no range of a field allows, per field (the checks' bounds are 1e4 rad, 1 kHz,
# [0, 1] and [1 ms, 65.535 s] while vibrating).
_BAD = {"angle_rad": [math.nan, math.inf, -math.inf, 1e39, -1e39, 1e5, -1e308],
        "frequency_hz": [math.nan, math.inf, -math.inf, -1.0, 1e6, 1e39, 1000.5],
        "duty": [math.nan, math.inf, -0.1, 1.5, 1e39, -1e39],
        "period_s": [math.nan, math.inf, 0.0, -1.0, 1e39, 1e-4, 100.0]}


def _valid(rng):
    return dict(angle_rad=rng.uniform(-10, 10), frequency_hz=rng.uniform(1, 300),
                duty=rng.uniform(0, 1), period_s=rng.uniform(0.001, 1.0))


def _case(rng):
    """(bytes, what the driver must make of them: valid, invalid or malformed)."""
    utime = int(rng.integers(-2**63, 2**63 - 1, endpoint=True))
    kind = rng.choice(["valid", "invalid", "truncated", "trailing", "random", "empty"])
    if kind in ("valid", "invalid"):
        fields = _valid(rng)
        if kind == "invalid":
            name = rng.choice(list(_BAD))
            fields[name] = rng.choice(_BAD[name])
        return command_message(utime, **fields).encode(), kind
    data = command_message(utime, **_valid(rng)).encode()
    if kind == "truncated":
        return data[:rng.integers(1, _SIZE)], "malformed"
    if kind == "trailing":
        return data + rng.bytes(int(rng.integers(1, 17))), "malformed"
    if kind == "random":   # the right length, a wrong fingerprint
        return struct.pack(">Q", 1) + rng.bytes(_SIZE - 8), "malformed"
    return b"", "malformed"


def _messages(rng):
    """MESSAGES cases in bursts of BURST: random ones, and floods (a burst of copies)."""
    bursts = []
    while len(bursts) * BURST < MESSAGES:
        if rng.uniform() < 0.1:
            bursts.append([_case(rng)] * BURST)
        else:
            bursts.append([_case(rng) for _ in range(BURST)])
    return bursts


class StatusListener:
    def __init__(self, url):
        self.lcm = lcm.LCM(url)
        self.statuses = []
        self.lcm.subscribe(STATUS_CHANNEL, lambda _, data: self.statuses.append(
            (time.monotonic(), lcmt_vfm_status.decode(data)))).set_queue_capacity(0)

    def until(self, predicate, timeout_s):
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            self.lcm.handle_timeout(5)
            if self.statuses and predicate(self.statuses[-1][1]):
                return True
        return False


def test_the_driver_survives_10000_random_and_adversarial_commands(tmp_path):
    url = f"udpm://239.255.76.67:{35000 + os.getpid() % 10000}?ttl=0"
    summary_file = tmp_path / "driver.json"
    driver = subprocess.Popen(
        [sys.executable, "-m", "vfm_drake.cli", "driver", "--can-interface", "virtual",
         "--can-channel", f"vfm-fuzz-{os.getpid()}", "--lcm-url", url, "--seconds", "300",
         "--json", str(summary_file)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True)
    try:
        assert "running" in read_line(driver), "the driver did not start"
        listener, publisher = StatusListener(url), lcm.LCM(url)
        assert listener.until(lambda s: s.running, 30.0)
        sent = {"valid": 0, "invalid": 0, "malformed": 0}
        start, first = time.monotonic(), len(listener.statuses)
        for burst in _messages(np.random.default_rng(14)):
            burst_start = time.monotonic()
            for data, kind in burst:
                publisher.publish(COMMAND_CHANNEL, data)
                sent[kind] += 1
            assert listener.until(lambda s: (s.malformed_lcm_count, s.invalid_command_count)
                                  == (sent["malformed"], sent["invalid"]), 10.0), sent
            listener.until(lambda s: False, burst_start + BURST_PERIOD_S - time.monotonic())
        elapsed = time.monotonic() - start
        rate_hz = (len(listener.statuses) - first) / elapsed
        assert sum(sent.values()) == MESSAGES and min(sent.values()) > 1000
        assert rate_hz >= MIN_STATUS_RATE_HZ, (rate_hz, elapsed)
        for _ in range(30):   # and it still drives the VFM
            publisher.publish(COMMAND_CHANNEL, command_message(1, **GOOD_COMMAND).encode())
            listener.until(lambda s: False, 0.01)
        status = listener.statuses[-1][1]
        assert status.motor_state == _S.MOTOR_ON and status.fault_flags == 0
        driver.send_signal(signal.SIGTERM)
        assert driver.wait(timeout=30) == 0, driver.stderr.read()
    finally:
        end_process(driver)
    summary = json.loads(summary_file.read_text())
    assert (summary["malformed_lcm_count"], summary["invalid_command_count"]) == (
        sent["malformed"], sent["invalid"])
    assert summary["driver_error_count"] == 0
    assert summary["emulator"]["vibration_frequency_hz"] == 0.0
