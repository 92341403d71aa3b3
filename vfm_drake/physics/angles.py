"""Angles."""

from __future__ import annotations

import math


def wrap_to_pi(angle: float) -> float:
    """angle [rad] wrapped to [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi
