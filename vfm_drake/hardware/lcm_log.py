"""LcmLogRecorder: records all the LCM traffic on a udpm URL to a log file that
``lcm-logplayer`` replays (the lcm package's EventLog format), from inside the process
that takes part in it.

It listens with its own ``lcm.LCM`` on the URL in a background thread, so it records
every process's messages on the channels, this one's included (udpm loops multicast back
to the host), with a deep queue: DrakeLcm's subscriptions keep only the latest message,
which would lose bursts. A memq:// URL is private to one LCM instance, so it cannot be
recorded this way: DrakeLcmLogRecorder records a DrakeLcm's own traffic instead (a
simulation's, stamped with its clock), into the same format.
"""

from __future__ import annotations

import threading
import time

import lcm as lcm_python

from vfm_drake.errors import InputError

_QUEUE_CAPACITY = 100000
# udpm's own loop-back probe at start-up, not traffic.
_SELF_TEST = "LCM_SELF_TEST"
# How long close() goes on recording what is queued [s].
_DRAIN_S = 0.5


class LcmLogRecorder:
    """Writes every message on ``lcm_url`` whose channel matches the regular expression
    ``channels`` (LCM's subscription syntax; all by default) to ``path``, stamped with the
    wall clock [us], until ``close()``."""

    def __init__(self, lcm_url: str, path: str, channels: str = ".*"):
        if not lcm_url.startswith("udpm://"):
            raise InputError(f"--log with --lcm-url {lcm_url} is not allowed: recording "
                             "needs a udpm:// URL")
        self._lcm = lcm_python.LCM(lcm_url)
        self._log = lcm_python.EventLog(path, "w", overwrite=True)
        self.count = 0
        subscription = self._lcm.subscribe(channels, self._write)
        subscription.set_queue_capacity(_QUEUE_CAPACITY)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="lcm-log-recorder",
                                        daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.is_set():
            self._lcm.handle_timeout(50)

    def _write(self, channel: str, data: bytes) -> None:
        if channel == _SELF_TEST:
            return
        self._log.write_event(int(time.time() * 1e6), channel, data)
        self.count += 1

    def close(self) -> None:
        """Records what is still queued (for at most _DRAIN_S: a peer that keeps
        publishing, such as a running SIL's status, would otherwise never let it end), then
        closes the file."""
        if self._log is None:
            return
        self._stop.set()
        self._thread.join(timeout=10.0)
        deadline = time.monotonic() + _DRAIN_S
        while self._lcm.handle_timeout(20) > 0 and time.monotonic() < deadline:
            pass
        self._log.close()
        self._log = None


class DrakeLcmLogRecorder:
    """Writes every message published on ``lcm`` (a DrakeLcm, e.g. memq://) to ``path``
    as it is handled (an LcmInterfaceSystem in the diagram handles them every step),
    stamped with ``clock()`` [s] (e.g. the simulation's time), until ``close()``."""

    def __init__(self, lcm, path: str, clock):
        self._lcm = lcm
        self._clock = clock
        self._log = lcm_python.EventLog(path, "w", overwrite=True)
        self.count = 0
        lcm.SubscribeAllChannels(self._write)

    def _write(self, channel: str, data: bytes) -> None:
        if self._log is None:
            return
        self._log.write_event(int(round(1e6 * self._clock())), channel, data)
        self.count += 1

    def close(self) -> None:
        """Records what is still pending, then closes the file."""
        if self._log is None:
            return
        self._lcm.HandleSubscriptions(0)
        self._log.close()
        self._log = None
