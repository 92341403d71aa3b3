"""ControllerParams' validation: every field has a range, and a bad value is one
InputError naming the field."""

import dataclasses as dc
import math

import pytest

from vfm_drake.config import ControllerParams
from vfm_drake.config.controller import validate_controller
from vfm_drake.errors import InputError

BAD = {"kick_angle_rad": math.pi, "kick_spin_sign": 0.5, "translation": "pulsed",
       "duty_cycle": 1.5, "kick_short_way": 1, "fine_alignment": "yes",
       "max_rotations": 2.5, "max_alignment_strokes": 0, "max_aims_per_pause": True,
       "cyclic_radius_m": "automatic"}


@pytest.mark.parametrize("field", [f.name for f in dc.fields(ControllerParams)])
def test_every_field_is_checked(field):
    default = getattr(ControllerParams(), field)
    bad = BAD.get(field, -abs(default) if isinstance(default, float) else None)
    assert bad is not None, f"no bad value for {field}"
    with pytest.raises(InputError, match=f"controller.{field} = "):
        validate_controller(dc.replace(ControllerParams(), **{field: bad}))


def test_the_defaults_are_valid():
    validate_controller(ControllerParams())
