"""The scenario's field checks: each failure is one InputError naming the field, the value
and what is allowed."""

from __future__ import annotations

import math

from vfm_drake.errors import InputError


def require(condition: bool, field: str, allowed: str, value) -> None:
    if not condition:
        raise InputError(f"{field} = {value!r} is not allowed: must be {allowed}")


def positive(value, field):
    require(isinstance(value, (int, float)) and math.isfinite(value) and value > 0,
             field, "a finite number > 0", value)


def finite(value, field):
    require(isinstance(value, (int, float)) and math.isfinite(value), field,
             "a finite number", value)
