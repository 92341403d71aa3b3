"""The field checks of the scenario and of the command line's options: each failure is one
InputError naming the field (or the flag), the value and what is allowed.

``Range`` is a documented interval (vfm_drake.config.ranges holds every field's); the
other helpers are the checks a range cannot say (a choice among names, whole multiples).
"""

from __future__ import annotations

import dataclasses as dc
import math

from vfm_drake.errors import InputError


def _is_number(value) -> bool:
    return (isinstance(value, (int, float)) and not isinstance(value, bool)
            and math.isfinite(value))


@dc.dataclass(frozen=True)
class Range:
    """A finite number in [low, high] (``low_open``/``high_open``: that end excluded) in
    ``unit``; with ``integer`` an int. ``note`` is appended to the message."""

    low: float
    high: float
    unit: str = ""
    low_open: bool = False
    high_open: bool = False
    integer: bool = False
    note: str = ""

    def contains(self, value) -> bool:
        if self.integer and not (isinstance(value, int) and not isinstance(value, bool)):
            return False
        if not _is_number(value):
            return False
        above = value > self.low if self.low_open else value >= self.low
        below = value < self.high if self.high_open else value <= self.high
        return above and below

    def describe(self) -> str:
        """What is allowed, e.g. "in (0, 3600] s" or "an integer in [1, 10000]"."""
        if math.isinf(self.low) and math.isinf(self.high):
            return " ".join(filter(None, ("a finite number", self.unit, self.note)))
        low, high = ((f"{self.low:d}", f"{self.high:d}") if self.integer
                     else (f"{self.low:g}", f"{self.high:g}"))
        interval = (f"{'(' if self.low_open else '['}{low}, {high}"
                    f"{')' if self.high_open else ']'}")
        kind = "an integer in" if self.integer else "in"
        return " ".join(filter(None, (kind, interval, self.unit, self.note)))

    def scaled(self, factor: float, unit: str) -> Range:
        """The same interval in a unit ``factor`` times smaller (a field in m as a flag in
        mm: ``scaled(1e3, "mm")``)."""
        return dc.replace(self, low=self.low * factor, high=self.high * factor, unit=unit)


def not_allowed(field: str, value, allowed: str) -> InputError:
    """The one-line error: "field = value is not allowed: must be allowed" (a flag, which
    starts with "-", without the "=")."""
    shown = f"{field} {value}" if field.startswith("-") else f"{field} = {value!r}"
    return InputError(f"{shown} is not allowed: must be {allowed}")


def require(condition: bool, field: str, allowed: str, value) -> None:
    if not condition:
        raise not_allowed(field, value, allowed)


def check_range(value, field: str, allowed: Range) -> None:
    """InputError naming ``field`` unless ``value`` is in ``allowed``."""
    require(allowed.contains(value), field, allowed.describe(), value)


def positive(value, field):
    require(_is_number(value) and value > 0, field, "a finite number > 0", value)


def finite(value, field):
    require(_is_number(value), field, "a finite number", value)


def one_of(value, field: str, choices) -> None:
    require(value in choices, field, " or ".join(choices), value)


def in_range(value, field: str, low: float, high: float, *, low_open: bool = False,
             high_open: bool = False, unit: str = "", note: str = "") -> None:
    """``value`` a finite number in [low, high], either end open if asked."""
    check_range(value, field, Range(low, high, unit, low_open, high_open, note=note))


def integer_in_range(value, field: str, low: int, high: int | None = None) -> None:
    """``value`` an int >= low, and <= high if given."""
    allowed = f"an integer >= {low}" if high is None else f"an integer in [{low}, {high}]"
    require(isinstance(value, int) and not isinstance(value, bool) and low <= value
            and (high is None or value <= high), field, allowed, value)


def whole_multiple(period: float, step: float) -> bool:
    """Whether ``period`` is a whole multiple (1, 2, ...) of ``step``, to rounding."""
    ratio = period / step
    return abs(ratio - round(ratio)) < 1e-9 and round(ratio) >= 1
