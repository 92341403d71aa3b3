"""The scenario's field checks: each failure is one InputError naming the field, the value
and what is allowed."""

from __future__ import annotations

import math

from vfm_drake.errors import InputError


def require(condition: bool, field: str, allowed: str, value) -> None:
    if not condition:
        raise InputError(f"{field} = {value!r} is not allowed: must be {allowed}")


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and math.isfinite(value)


def positive(value, field):
    require(_is_number(value) and value > 0, field, "a finite number > 0", value)


def finite(value, field):
    require(_is_number(value), field, "a finite number", value)


def one_of(value, field: str, choices) -> None:
    require(value in choices, field, " or ".join(choices), value)


def in_range(value, field: str, low: float, high: float, *, low_open: bool = False,
             high_open: bool = False, unit: str = "", note: str = "") -> None:
    """``value`` a finite number in [low, high], either end open if asked; ``unit`` and
    ``note`` are appended to what the message says is allowed."""
    above = value > low if low_open else value >= low
    below = value < high if high_open else value <= high
    interval = f"{'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"
    require(_is_number(value) and above and below, field,
            " ".join(filter(None, ("in", interval, unit, note))), value)


def integer_in_range(value, field: str, low: int, high: int | None = None) -> None:
    """``value`` an int >= low, and <= high if given."""
    allowed = f"an integer >= {low}" if high is None else f"an integer in [{low}, {high}]"
    require(isinstance(value, int) and low <= value and (high is None or value <= high),
            field, allowed, value)


def whole_multiple(period: float, step: float) -> bool:
    """Whether ``period`` is a whole multiple (1, 2, ...) of ``step``, to rounding."""
    ratio = period / step
    return abs(ratio - round(ratio)) < 1e-9 and round(ratio) >= 1
