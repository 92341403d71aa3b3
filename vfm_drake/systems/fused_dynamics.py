"""FusedVfmDynamics: the station's ERM, shaft, contact and plant in one LeafSystem.

Python LeafSystems cost microseconds per callback, and the cycle model steps at 16 kHz, so
the separate systems (ErmForceSource, SteeringActuator, StickSlipContact or
AveragedVibrationContact, PolarObjectPlant) run only about twice real time. This system
runs the same kernels (vfm_drake.physics) in one loop per block of steps,
vfm_drake.physics.fused_block.run_block, behind the station's ports, in the order Drake
runs the separate systems' simultaneous discrete updates: every step uses the states at
its start. The inputs are sampled once per block (``simulation.fused_block_period_s``);
tests/test_station.py checks that both stations give the same trajectory.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

from vfm_drake.physics.erm import RotorLag, check_motor_command
from vfm_drake.physics.fused_block import (
    READING_UNCHANGED,
    STATE_SIZE,
    BlockParams,
    run_block,
)
from vfm_drake.physics.jit import compile_kernel
from vfm_drake.physics.planar_body import cartesian_state, polar_state
from vfm_drake.physics.steering import SteeringLoop
from vfm_drake.physics.workspace import object_has_contact
from vfm_drake.systems.state_view import state_view

KERNELS = ("compiled", "python")
_FIDELITIES = ("cycle", "averaged")


def with_arrays(params):
    """``params`` (a NamedTuple) with every plain tuple in it, at any depth, as a float64
    array: what the compiled kernels take."""
    values = []
    for value in params:
        if hasattr(value, "_fields"):
            value = with_arrays(value)
        elif isinstance(value, tuple):
            value = np.array(value, dtype=float)
        values.append(value)
    return type(params)(*values)


class FusedVfmDynamics(LeafSystem):
    """The simulation station's dynamics, fused for speed.

    .. pydrake_system::

        name: FusedVfmDynamics
        input_ports:
        - steering_angle_command
        - motor_command
        output_ports:
        - steering_angle_measured
        - object_state

    Ports as in vfm_drake.station. ``contact_law`` is a CycleContactLaw (the rotor's force
    of eqs. 3-4 drives it) or an AveragedContactLaw (the rotor's speed drives it), told
    apart by its ``fidelity``; its step ``contact_law.h`` is the inner step, and the
    steering loop ticks every ``steering.control_period_s``; one is a whole multiple of
    the other. ``kernels`` is "compiled" (numba; vfm_drake.physics.jit says what happens
    when numba cannot be used) or "python" (the same loop interpreted, the reference).
    Both outputs are discrete state, written at the end of each block.

    With ``outline`` (the object's ThinObject), a context in which ``end_on_drop`` was
    called ends the simulation (EventStatus.ReachedTermination, "object dropped") at the
    update after the block that took the contact outside the outline, that block's state
    kept: where and when a simulator monitor testing the drop after every step ends it
    (trial.RunMonitor), without the monitor's cost at every step.
    """

    def __init__(self, *, contact_law, erm, steering, initial_state, block_period_s: float,
                 kernels: str = "compiled", outline=None):
        LeafSystem.__init__(self)
        if contact_law.fidelity not in _FIDELITIES:
            raise ValueError(f"contact_law.fidelity = {contact_law.fidelity!r} is not "
                             f"allowed: must be one of {', '.join(_FIDELITIES)}")
        if kernels not in KERNELS:
            raise ValueError(f"kernels = {kernels!r} is not allowed: must be one of "
                             f"{', '.join(KERNELS)}")
        h = contact_law.h
        loop = SteeringLoop(steering)
        self._params = BlockParams(
            contact=contact_law.params,
            lag=RotorLag(h, erm.spin_up_time_constant_s, erm.spin_down_time_constant_s).params,
            loop=loop.params, eccentric_moment=erm.eccentric_moment_kg_m,
            normal_force_ratio=erm.normal_force_ratio,
            steps_per_tick=max(1, int(round(steering.control_period_s / h))),
            ticks_per_step=max(1, int(round(h / steering.control_period_s))))
        self._averaged = contact_law.averaged if contact_law.fidelity == "averaged" else None
        self._steps = int(round(block_period_s / h))
        s = initial_state
        x0 = [*cartesian_state(s.r_m, s.phi_rad, s.psi_rad, s.rdot_m_s, s.phidot_rad_s,
                               s.psidot_rad_s), 0.0, 0.0, s.shaft_angle_rad, 0.0, 0.0,
              contact_law.params.rest_gap, 0.0]
        state_index = self.DeclareDiscreteState(BasicVector(x0))
        object_index = self.DeclareDiscreteState(BasicVector(polar_state(*x0[:6])))
        measured_index = self.DeclareDiscreteState(BasicVector(
            [loop.measured_angle(s.shaft_angle_rad)]))
        # The groups' indices as plain ints: the bindings take an int in a fifth of a
        # microsecond less than a DiscreteStateIndex (three calls at every block).
        self._state_index, self._object_index, self._measured_index = (
            int(state_index), int(object_index), int(measured_index))
        self._outline, self._on_drop = outline, None
        # 1 where the run ends at a drop (end_on_drop), else 0.
        self._end_on_drop_index = self.DeclareNumericParameter(BasicVector([0.0]))
        self._steering_port = self.DeclareVectorInputPort("steering_angle_command", 1)
        self._motor_port = self.DeclareVectorInputPort("motor_command", 3)
        self._entry = None
        if kernels == "compiled":
            self._compiled_params = with_arrays(self._params)
            self._compiled_averaged = (None if self._averaged is None
                                       else with_arrays(self._averaged))
            self._entry = compile_kernel(run_block, (
                np.zeros(STATE_SIZE), np.zeros(6), np.zeros(1), np.zeros(3), 0.0, self._steps,
                self._compiled_params, self._compiled_averaged),
                name=f"run_block ({contact_law.fidelity})")
        update = self._update_python if self._entry is None else self._update_compiled
        self.DeclarePeriodicDiscreteUpdateEvent(block_period_s, 0.0, update)
        self._measured_port = self.DeclareStateOutputPort("steering_angle_measured",
                                                          measured_index)
        self._object_state_port = self.DeclareStateOutputPort("object_state", object_index)

    @property
    def kernels(self) -> str:
        """The kernels the system runs: "compiled", or "python" (asked for, or numba
        unavailable)."""
        return "python" if self._entry is None else "compiled"

    def end_on_drop(self, context) -> None:
        """Makes the simulation of ``context`` (this system's) end at a drop (the class
        docstring); ValueError without an outline."""
        if self._outline is None:
            raise ValueError("FusedVfmDynamics.end_on_drop needs the object's outline")
        context.get_mutable_numeric_parameter(self._end_on_drop_index).SetAtIndex(0, 1.0)

    def call_on_drop(self, callback) -> None:
        """Has each block update whose block ends with the contact outside the outline call
        ``callback()`` (a run arms its monitor there, trial.RunMonitor: Drake calls it at
        the end of that step, where a monitor called after every step finds the drop);
        ValueError without an outline."""
        if self._outline is None:
            raise ValueError("FusedVfmDynamics.call_on_drop needs the object's outline")
        self._on_drop = callback

    def object_state_view(self, context) -> np.ndarray:
        """The ``object_state`` output in ``context`` (this system's) as a read-only numpy
        view of the state behind it, current as long as ``context`` lives
        (systems.state_view)."""
        return state_view(context, self._object_index)

    def _dropped(self, context, object_state) -> bool:
        """Whether ``context`` ends at a drop and ``object_state``, its object state (the
        last block's end), has dropped."""
        return (self._outline is not None and not object_has_contact(self._outline, object_state)
                and self._ends_on_drop(context))

    def _ends_on_drop(self, context) -> bool:
        """Whether end_on_drop was called for ``context``."""
        return context.get_numeric_parameter(self._end_on_drop_index).GetAtIndex(0) > 0.5

    def set_object_state(self, context, state) -> None:
        """Places the object in ``context`` (this system's) at ``state`` = (x [m], y [m],
        psi [rad], vx [m/s], vy [m/s], psidot [rad/s]) in O, and its ``object_state``
        output with it, leaving the rotor, the shaft and the contact's normal state."""
        block = context.get_mutable_discrete_state(self._state_index)
        value = block.get_value().copy()
        value[:6] = state
        block.SetFromVector(value)
        context.get_mutable_discrete_state(self._object_index).SetFromVector(
            polar_state(*state))

    def _update_compiled(self, context, discrete_state):
        # The next state arrives initialised to the current one (the drop test reads the
        # last block's end there; the encoder reading stays while the shaft is at rest):
        # run_block updates it in place. Called at every block: the drop test (_dropped)
        # inline, its geometry first (in contact, mostly at once).
        object_state = discrete_state.get_mutable_value(self._object_index)
        outline = self._outline
        if (outline is not None and not object_has_contact(outline, object_state)
                and self._ends_on_drop(context)):
            return EventStatus.ReachedTermination(self, "object dropped")
        motor = self._motor_port.Eval(context)
        reading = self._entry(discrete_state.get_mutable_value(self._state_index), object_state,
                              self._steering_port.Eval(context), motor, context.get_time(),
                              self._steps, self._compiled_params, self._compiled_averaged)
        if reading != READING_UNCHANGED:
            self._write_reading(discrete_state, reading, motor)
        if self._on_drop is not None and not object_has_contact(outline, object_state):
            self._on_drop()
        return None

    def _update_python(self, context, discrete_state):
        if self._dropped(context, context.get_discrete_state(self._object_index).value()):
            return EventStatus.ReachedTermination(self, "object dropped")
        # Python floats: arithmetic on numpy scalars is several times slower.
        state = context.get_discrete_state(self._state_index).value().tolist()
        object_state = [0.0] * 6
        motor = self._motor_port.Eval(context).tolist()
        reading = run_block(state, object_state, self._steering_port.Eval(context).tolist(),
                            motor, context.get_time(), self._steps, self._params,
                            self._averaged)
        if reading != READING_UNCHANGED:  # first: a rejected command raises, nothing written
            self._write_reading(discrete_state, reading, motor)
        discrete_state.set_value(self._state_index, state)
        discrete_state.set_value(self._object_index, object_state)
        if self._on_drop is not None and not object_has_contact(self._outline, object_state):
            self._on_drop()
        return None

    def _write_reading(self, discrete_state, reading: float, motor) -> None:
        """Writes run_block's new encoder ``reading`` [rad] into ``discrete_state``; for NaN
        (the motor command ``motor`` rejected), raises check_motor_command's ValueError."""
        if math.isnan(reading):
            check_motor_command(*(float(value) for value in motor))
        discrete_state.get_mutable_value(self._measured_index)[0] = reading
