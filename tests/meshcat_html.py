"""Reads the commands a Meshcat StaticHtml page replays: each is a msgpack message embedded
as a base64 data URL. A small msgpack reader (the subset Meshcat writes) keeps the tests
free of another dependency."""

from __future__ import annotations

import base64
import re
import struct

import numpy as np

_DATA_URL = re.compile(r'data:application/octet-binary;base64,([A-Za-z0-9+/=]+)')
# The msgpack extension types of JavaScript's typed arrays that Meshcat reads (msgpack-lite's
# numbering: Int8Array 0x11 ... Float64Array 0x18; Drake writes Uint32Array indices and
# Float32Array positions and colours).
_EXT_DTYPES = {0x11: "<i1", 0x12: "<u1", 0x13: "<i2", 0x14: "<u2", 0x15: "<i4", 0x16: "<u4",
               0x17: "<f4", 0x18: "<f8"}


def html_commands(html: str) -> list:
    """The decoded commands (dicts with "type", "path", ...) in page order."""
    return [unpack(base64.b64decode(blob)) for blob in _DATA_URL.findall(html)]


def unpack(data: bytes):
    value, end = _read(data, 0)
    if end != len(data):
        raise ValueError(f"{len(data) - end} trailing bytes")
    return value


def _read(b: bytes, i: int):
    t = b[i]
    i += 1
    if t <= 0x7f:
        return t, i
    if 0x80 <= t <= 0x8f:
        return _map(b, i, t & 0x0f)
    if 0x90 <= t <= 0x9f:
        return _array(b, i, t & 0x0f)
    if 0xa0 <= t <= 0xbf:
        n = t & 0x1f
        return b[i:i + n].decode(), i + n
    if t >= 0xe0:
        return t - 0x100, i
    simple = {0xc0: None, 0xc2: False, 0xc3: True}
    if t in simple:
        return simple[t], i
    sized = {0xc4: ("B", "bin"), 0xc5: ("H", "bin"), 0xc6: ("I", "bin"),
             0xd9: ("B", "str"), 0xda: ("H", "str"), 0xdb: ("I", "str"),
             0xdc: ("H", "array"), 0xdd: ("I", "array"), 0xde: ("H", "map"),
             0xdf: ("I", "map"), 0xc7: ("B", "ext"), 0xc8: ("H", "ext"), 0xc9: ("I", "ext")}
    if t in sized:
        fmt, kind = sized[t]
        width = struct.calcsize(fmt)
        (n,) = struct.unpack(">" + fmt, b[i:i + width])
        i += width
        if kind == "bin":
            return bytes(b[i:i + n]), i + n
        if kind == "str":
            return b[i:i + n].decode(), i + n
        if kind == "array":
            return _array(b, i, n)
        if kind == "map":
            return _map(b, i, n)
        code = b[i]
        return _ext(code, b[i + 1:i + 1 + n]), i + 1 + n
    fixed = {0xca: ">f", 0xcb: ">d", 0xcc: ">B", 0xcd: ">H", 0xce: ">I", 0xcf: ">Q",
             0xd0: ">b", 0xd1: ">h", 0xd2: ">i", 0xd3: ">q"}
    if t in fixed:
        width = struct.calcsize(fixed[t])
        return struct.unpack(fixed[t], b[i:i + width])[0], i + width
    fixext = {0xd4: 1, 0xd5: 2, 0xd6: 4, 0xd7: 8, 0xd8: 16}
    if t in fixext:
        n = fixext[t]
        return _ext(b[i], b[i + 1:i + 1 + n]), i + 1 + n
    raise ValueError(f"msgpack type 0x{t:02x} at byte {i - 1}")


def _array(b, i, n):
    out = []
    for _ in range(n):
        value, i = _read(b, i)
        out.append(value)
    return out, i


def _map(b, i, n):
    out = {}
    for _ in range(n):
        key, i = _read(b, i)
        out[key], i = _read(b, i)
    return out, i


def _ext(code: int, payload: bytes):
    if code in _EXT_DTYPES:
        return np.frombuffer(payload, dtype=_EXT_DTYPES[code])
    return ("ext", code, bytes(payload))
