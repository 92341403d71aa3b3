"""open_can_bus: the python-can bus a hardware process talks to the VFM on.

- ``socketcan``: the lab's CAN interface (e.g. ``can0``; 1 Mbit/s is set by ``ip link``);
- ``virtual``: python-can's in-process bus, shared only by the Bus objects of one process
  (the driver's and its FirmwareEmulator's);
- ``udp_multicast``: python-can's bus over UDP multicast, which crosses processes without
  CAN hardware or the vcan kernel module (tests of the driver's guardian run on it). The
  channel is ``GROUP:PORT``, an IPv4 multicast group and a port; the TTL is 0, so no frame
  leaves this host.

Multicast loops every datagram back to every member on the host, the sender's own socket
included, whereas a CAN controller never receives its own frames (the protocol, with one
id for both directions, relies on that: vfm_drake.hardware.can_protocol). A udp_multicast
bus is therefore wrapped in EchoFilteredBus.
"""

from __future__ import annotations

import collections
import time

import can

from vfm_drake.errors import InputError

INTERFACES = ("socketcan", "virtual", "udp_multicast")


class EchoFilteredBus:
    """A python-can bus without its own frames: the frames it sent come back first (in the
    order sent, before any other node can answer them) and are dropped. If the echo of a
    frame was lost, the next echo of a later identical frame clears it too."""

    def __init__(self, bus: can.BusABC, *, pending_limit: int = 1000):
        self._bus = bus
        self._pending = collections.deque(maxlen=pending_limit)

    @staticmethod
    def _key(message: can.Message):
        return (message.arbitration_id, message.is_extended_id, message.is_remote_frame,
                bytes(message.data))

    def send(self, message: can.Message, timeout: float | None = None) -> None:
        self._bus.send(message, timeout)
        self._pending.append(self._key(message))

    def recv(self, timeout: float | None = None) -> can.Message | None:
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            remaining = None if deadline is None else max(0.0, deadline - time.monotonic())
            message = self._bus.recv(timeout=remaining)
            if message is None:
                return None
            key = self._key(message)
            if key not in self._pending:
                return message
            while self._pending.popleft() != key:
                pass   # frames sent before this one whose echo was lost

    def shutdown(self) -> None:
        self._bus.shutdown()


def open_can_bus(*, can_interface: str, can_channel: str):
    """The bus of ``can_interface`` (one of INTERFACES) on ``can_channel``; raises
    InputError when it cannot be opened."""
    try:
        if can_interface == "udp_multicast":
            group, _, port = can_channel.rpartition(":")
            if not port.isdigit():
                raise ValueError("the channel must be GROUP:PORT")
            return EchoFilteredBus(can.Bus(interface="udp_multicast", channel=group,
                                           port=int(port), hop_limit=0, fd=False))
        if can_interface not in INTERFACES:
            raise ValueError(f"the interface must be one of {', '.join(INTERFACES)}")
        return can.Bus(interface=can_interface, channel=can_channel)
    except (can.CanError, OSError, ValueError) as e:
        raise InputError(f"--can-channel {can_channel}: cannot open it on "
                         f"{can_interface}: {e}") from e
