"""The LCM URL of a hardware process, checked before the process starts.

When the native LCM cannot be created from a URL (a port out of range, an address that is
not multicast) DrakeLcm prints LCM's warning and carries on with a private memq://
instance: the process then publishes into nothing and reports success. So the driver, the
SIL and the camera publisher check their URL here first, and a URL that cannot work is one
line naming it (InputError: exit status 2).

Accepted: ``memq://`` (in-process only) and ``udpm://GROUP:PORT[?OPTIONS]`` with GROUP an
IPv4 multicast address (224.0.0.0/4), PORT in [1, 65535] and OPTIONS ``&``-separated
``ttl`` in [0, 255] and ``recv_buf_size`` [bytes] >= 1, LCM's own options. Which of these a
command allows (the command line keeps to ``ttl=0``, this host) is the command line's
choice.
"""

from __future__ import annotations

import ipaddress
import re

import lcm as lcm_python

from vfm_drake.errors import InputError

_UDPM = re.compile(r"udpm://([^:/?]*):([^?]*)(?:\?(.*))?")
_OPTIONS = {"ttl": (0, 255), "recv_buf_size": (1, 2**31 - 1)}


def _url_error(url: str):
    """Why ``url`` is not an LCM URL of the module docstring, or None."""
    if url == "memq://":
        return None
    match = _UDPM.fullmatch(url)
    if match is None:
        return "must be memq:// or udpm://GROUP:PORT?ttl=N"
    group, port, options = match.groups()
    try:
        if not ipaddress.IPv4Address(group).is_multicast:
            return f"group {group} is not an IPv4 multicast address (224.0.0.0/4)"
    except ValueError:
        return f"group {group!r} is not an IPv4 address"
    if not (port.isdigit() and 1 <= int(port) <= 65535):
        return f"port {port!r} must be an integer in [1, 65535]"
    for option in options.split("&") if options else ():
        name, _, value = option.partition("=")
        if name not in _OPTIONS:
            return f"option {name!r} is not one of {', '.join(_OPTIONS)}"
        low, high = _OPTIONS[name]
        if not (value.isdigit() and low <= int(value) <= high):
            return f"option {name}={value!r} must be an integer in [{low}, {high}]"
    return None


def open_lcm(url: str, *, flag: str = "--lcm-url") -> lcm_python.LCM:
    """An ``lcm.LCM`` on ``url``; raises InputError naming ``flag`` and the URL when the
    URL is malformed or LCM cannot open it on this host (e.g. no multicast route)."""
    error = _url_error(url)
    if error is not None:
        raise InputError(f"{flag} {url} is not allowed: {error}")
    try:
        return lcm_python.LCM(url)
    except (RuntimeError, OSError) as e:
        raise InputError(f"{flag} {url}: LCM cannot open it on this host ({e})") from e


def check_lcm_url(url: str, *, flag: str = "--lcm-url") -> str:
    """Returns ``url`` if ``open_lcm`` can open it (for a process that then uses DrakeLcm,
    which would not say so); raises InputError otherwise."""
    open_lcm(url, flag=flag)
    return url
