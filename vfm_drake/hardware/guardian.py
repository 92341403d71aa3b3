"""The driver's guardian: a child process that stops the VFM when the driver dies.

The firmware has no command timeout of its own: an ERM drive (0x22) runs until another
frame changes it. The driver turns the vibration off on every fault it sees, but a driver
that is killed (SIGKILL, the OOM killer, a crash of the interpreter) sends nothing. So
``run_driver`` starts this guardian first: a separate process with its own CAN handle,
blocked reading a pipe whose only writer is the driver. The kernel closes that pipe when
the driver ends, however it ends; on end-of-file the guardian sends ERM off (0x22, 0 Hz) and
stop (0x18) and exits. On a clean exit the driver has sent them already; the repeat is
harmless.

The guardian ignores SIGINT and SIGTERM and runs in its own session, so a Ctrl-C or a
SIGTERM of the driver's process group leaves it to do its job once the driver has gone.
What it cannot cover: the loss of the host (power, kernel), the CAN adapter or the bus, and
a SIGKILL of both processes at once (docs/hardware-safety.md).

Run as ``python -m vfm_drake.hardware.guardian INTERFACE CHANNEL``: it prints ``armed``
once its bus is open, then waits on its standard input.
"""

from __future__ import annotations

import os
import select
import signal
import subprocess
import sys

import can

from vfm_drake.errors import InputError
from vfm_drake.hardware import can_protocol as cp
from vfm_drake.hardware.can_bus import open_can_bus

_ARMED = "armed"
_SEND_ATTEMPTS = 5


class Guardian:
    """The parent's handle on a guardian process for the VFM on ``can_interface`` /
    ``can_channel``; raises InputError if it does not arm within ``timeout_s`` [s]."""

    def __init__(self, *, can_interface: str, can_channel: str, timeout_s: float = 10.0):
        self._process = subprocess.Popen(
            [sys.executable, "-m", "vfm_drake.hardware.guardian", can_interface,
             can_channel], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
            stderr=subprocess.PIPE, text=True, start_new_session=True)
        try:
            line = self._process.stdout.readline() if _wait_readable(
                self._process.stdout, timeout_s) else ""
        except OSError:
            line = ""
        if line.strip() != _ARMED:
            self.close()
            error = self._process.stderr.read().strip().splitlines()
            raise InputError(f"--can-channel {can_channel}: the guardian did not arm "
                             f"({error[-1] if error else 'no reply'})")

    def alive(self) -> bool:
        """Whether the guardian still runs (and so still guards)."""
        return self._process.poll() is None

    def close(self, timeout_s: float = 2.0) -> None:
        """Closes the pipe (the guardian then sends ERM off and stop) and waits for it."""
        if self._process.stdin is not None and not self._process.stdin.closed:
            try:
                self._process.stdin.close()
            except OSError:
                pass
        try:
            self._process.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            self._process.kill()
            self._process.wait()
        for stream in (self._process.stdout, self._process.stderr):
            stream.close()


def _wait_readable(stream, timeout_s: float) -> bool:
    return bool(select.select([stream], [], [], timeout_s)[0])


def _send_stop(bus) -> None:
    """ERM off, then stop, each retried a few times on a full or failing bus."""
    for frame in (cp.vibration_off_frame(), cp.Frame(cp.CMD_STOP)):
        for _ in range(_SEND_ATTEMPTS):
            try:
                bus.send(cp.encode(frame), timeout=0.05)
                break
            except can.CanError:
                continue


def main(argv=None) -> int:
    """The guardian process (see the module docstring)."""
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.SIG_IGN)
    can_interface, can_channel = argv if argv is not None else sys.argv[1:3]
    try:
        bus = open_can_bus(can_interface=can_interface, can_channel=can_channel)
    except InputError as e:
        sys.stderr.write(f"{e}\n")
        return 2
    try:
        print(_ARMED, flush=True)
        while os.read(sys.stdin.fileno(), 4096):
            pass   # the driver never writes; only end-of-file matters
        _send_stop(bus)
    finally:
        bus.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
