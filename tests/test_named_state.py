"""StateLayout alone: named fields over a flat float vector."""

import dataclasses as dc
import enum
import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from vfm_drake.config import ControllerParams
from vfm_drake.control.named_state import StateLayout
from vfm_drake.control.phases import Phase
from vfm_drake.control.supervisor import Algorithm1Supervisor


class Colour(enum.IntEnum):
    RED = 0
    GREEN = 3


@dc.dataclass
class Inner:
    count: int = 2
    flag: bool = True


@dc.dataclass
class Outer:
    angle: float = 0.25
    inner: Inner = dc.field(default_factory=Inner)
    colour: Colour = Colour.GREEN
    limit: float = math.inf


def test_every_kind_of_field_round_trips_exactly():
    layout = StateLayout(Outer)
    record = Outer(angle=-1.0 / 3.0, inner=Inner(count=7, flag=False), colour=Colour.RED)
    vector = layout.pack(record)
    assert vector.dtype == np.float64 and layout.size == len(vector) == 5
    back = layout.unpack(vector)
    assert back == record
    assert type(back.inner.count) is int and type(back.colour) is Colour
    assert type(back.inner.flag) is bool


def test_slots_are_in_field_order_with_nested_fields_in_place():
    layout = StateLayout(Outer)
    assert [layout.index(name) for name in
            ("angle", "inner.count", "inner.flag", "colour", "limit")] == [0, 1, 2, 3, 4]
    assert layout.pack(Outer())[layout.index("colour")] == 3.0


def test_a_field_of_another_type_is_refused():
    @dc.dataclass
    class Bad:
        name: str = "x"

    with pytest.raises(TypeError, match="name"):
        StateLayout(Bad)


def test_a_cloned_context_keeps_its_own_supervisor_state():
    """The supervisor's named state lives in the context's discrete state: a clone taken
    before a run still starts in MOVE_TO_COM after the original has failed."""
    system = Algorithm1Supervisor(ControllerParams(timeout_s=0.1, cyclic_radius_m=0.01))
    context = system.CreateDefaultContext()
    for name, value in (("estimate", [0.02, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]),
                        ("goal", [0.02, 0.5, 1.0])):
        system.GetInputPort(name).FixValue(context, value)
    clone = context.Clone()
    Simulator(system, context).AdvanceTo(0.2)
    phase = system.GetOutputPort("phase")
    assert phase.Eval(context)[0] == Phase.FAILED
    assert phase.Eval(clone)[0] == Phase.MOVE_TO_COM
