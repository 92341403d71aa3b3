"""Named discrete state: a dataclass of scalars laid out over a Drake discrete-state vector.

A supervisor's state is a handful of numbers of different meanings (a phase, times, counts,
flags, angles). Held as a Drake discrete-state vector it keeps the discrete-update
semantics the controller relies on (every system's update at one tick reads the state from
before that tick; abstract state would need unrestricted updates, which Drake applies
before the discrete ones of the same tick), and a context clone owns its own copy. This
module gives the vector's slots names: ``StateLayout(record_type)`` packs a record (a
dataclass whose fields are float, int, bool, an ``enum.IntEnum`` or a nested such dataclass)
into a float vector and unpacks it again, so that code reads ``state.rotation.rotations``,
not ``s[15]``. Every value round-trips exactly (ints and flags are small whole floats).
"""

from __future__ import annotations

import dataclasses as dc
import enum
import typing

import numpy as np


def _slot_reader(kind: type, index: int, name: str):
    """A function from the vector (a list of floats) to slot ``index`` as a ``kind``."""
    if kind is bool:
        return lambda values: values[index] > 0.5
    if kind is int:
        return lambda values: int(values[index])
    if kind is float:
        return lambda values: values[index]
    if isinstance(kind, type) and issubclass(kind, enum.IntEnum):
        return lambda values: kind(int(values[index]))
    raise TypeError(f"state field {name} of type {kind!r}: must be float, int, bool, an "
                    "IntEnum or such a dataclass")


def _compile(record_type: type, start: int):
    """(read, write, field names, next slot) for ``record_type`` laid out from ``start``:
    read(values) builds the record from the list of floats, write(record, out) appends its
    slots to the list ``out``."""
    hints = typing.get_type_hints(record_type)
    readers, writers, names = [], [], []
    index = start
    for field in dc.fields(record_type):
        kind = hints[field.name]
        if dc.is_dataclass(kind):
            read, write, inner, index = _compile(kind, index)
            names += [f"{field.name}.{name}" for name in inner]
        else:
            read, write = _slot_reader(kind, index, field.name), None
            names.append(field.name)
            index += 1
        readers.append(read)
        writers.append((field.name, write))

    def read_record(values):
        return record_type(*[read(values) for read in readers])

    def write_record(record, out: list):
        for name, write in writers:
            if write is None:
                out.append(getattr(record, name))
            else:
                write(getattr(record, name), out)

    return read_record, write_record, names, index


class StateLayout:
    """The slots of ``record_type`` over a flat float vector, in field order (a nested
    record's fields in place of it)."""

    def __init__(self, record_type: type):
        self._read, self._write, names, self.size = _compile(record_type, 0)
        self._index = {name: i for i, name in enumerate(names)}

    def index(self, name: str) -> int:
        """The slot of field ``name`` (``"outer.inner"`` for a nested record's field)."""
        return self._index[name]

    def pack(self, record) -> np.ndarray:
        out: list = []
        self._write(record, out)
        return np.array(out, dtype=float)

    def unpack(self, vector):
        """The record held by ``vector`` (a numpy array or a sequence of floats)."""
        return self._read(vector.tolist() if isinstance(vector, np.ndarray) else vector)
