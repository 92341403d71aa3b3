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

The supervisor unpacks and packs its state at every camera frame, so the two functions are
generated once per layout, as ``dataclasses`` generates ``__init__`` (half the time of
walking the fields each time).
"""

from __future__ import annotations

import dataclasses as dc
import enum
import typing

import numpy as np


def _alias(kind: type, namespace: dict) -> str:
    """A name for ``kind`` in the generated code's ``namespace``."""
    name = f"_{kind.__name__}_{len(namespace)}"
    namespace[name] = kind
    return name


def _slot_expression(kind: type, index: int, namespace: dict) -> str | None:
    """The expression reading slot ``index`` of the list ``v`` as a ``kind``."""
    if kind is bool:
        return f"v[{index}] > 0.5"
    if kind is int:
        return f"int(v[{index}])"
    if kind is float:
        return f"v[{index}]"
    if isinstance(kind, type) and issubclass(kind, enum.IntEnum):
        return f"{_alias(kind, namespace)}(int(v[{index}]))"
    return None


def _layout(record_type: type, path: str, start: int, namespace: dict):
    """(the expression constructing ``record_type`` from ``v``, [(field name, attribute
    path)] of its slots, the next slot) for a record laid out from slot ``start``."""
    hints = typing.get_type_hints(record_type)
    arguments, slots, index = [], [], start
    for field in dc.fields(record_type):
        kind, attribute = hints[field.name], f"{path}.{field.name}"
        if dc.is_dataclass(kind):
            expression, inner, index = _layout(kind, attribute, index, namespace)
            slots += [(f"{field.name}.{name}", inner_path) for name, inner_path in inner]
        else:
            expression = _slot_expression(kind, index, namespace)
            if expression is None:
                raise TypeError(f"state field {attribute} of type {kind!r}: must be float, "
                                "int, bool, an IntEnum or such a dataclass")
            slots.append((field.name, attribute))
            index += 1
        arguments.append(expression)
    return f"{_alias(record_type, namespace)}({', '.join(arguments)})", slots, index


class StateLayout:
    """The slots of ``record_type`` over a flat float vector, in field order (a nested
    record's fields in place of it)."""

    def __init__(self, record_type: type):
        namespace = {"np": np}
        constructor, slots, self.size = _layout(record_type, "s", 0, namespace)
        self._index = {name: i for i, (name, _) in enumerate(slots)}
        values = ", ".join(attribute for _, attribute in slots)
        exec(f"def unpack(v):\n    return {constructor}\n"
             f"def pack(s):\n    return np.array([{values}], dtype=float)\n", namespace)
        self._unpack, self._pack = namespace["unpack"], namespace["pack"]

    def index(self, name: str) -> int:
        """The slot of field ``name`` (``"outer.inner"`` for a nested record's field)."""
        return self._index[name]

    def pack(self, record) -> np.ndarray:
        """The vector holding ``record``."""
        return self._pack(record)

    def unpack(self, vector):
        """The record held by ``vector`` (a numpy array or a sequence of floats)."""
        return self._unpack(vector.tolist() if isinstance(vector, np.ndarray) else vector)
