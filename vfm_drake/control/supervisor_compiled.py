"""CompiledDecisions: Algorithm1Supervisor's three callbacks (its update, its steering
sampler's update and its ``steering_aim`` output) running supervisor_kernel.py's compiled
entry points in place of the Python methods (``simulation.kernels: compiled``): the same
decisions, on the state vector in place, with the estimate predicted inside the kernel.
One Python callback a period either way; the kernels spare the record's unpacking and
packing, the readings and the decisions' Python arithmetic."""

from __future__ import annotations

import math

import numpy as np

from vfm_drake.control import supervisor_kernel as kernel
from vfm_drake.control.phases import Phase
from vfm_drake.control.supervisor_kernel_params import supervisor_kernel_params
from vfm_drake.control.supervisor_ports import COPIED_OUTPUTS
from vfm_drake.control.supervisor_slots import DEADBAND, PHASE, SIZE
from vfm_drake.physics.jit import compile_kernel

# The output group copying the phase (its bit in the update's result), and DONE: the
# phases from it on stop the run.
_PHASE_GROUP = [name for name, _, _ in COPIED_OUTPUTS].index("phase")
_DONE = float(Phase.DONE)


class CompiledDecisions:
    """The compiled callbacks of the supervisor whose state group is ``state_index``, its
    inputs ``inputs`` (SupervisorInputs) and its parameters ``params`` (a
    SupervisorKernelParams); ``entries``:
    the compiled (update, steer, aim). ``connect_outputs`` and ``connect_steering`` give it
    the output groups and the alpha group once the supervisor has declared them."""

    def __init__(self, entries, params, inputs, state_index: int):
        self._update_entry, self._steer_entry, self._aim_entry = entries
        self._params = params
        self._port, self._from_filter, self._filter_params = inputs.estimate_source()
        self._shaft = inputs.shaft
        self._state_index = state_index
        self._scratch = np.full(kernel.SCRATCH, math.nan)  # the last state: none yet
        self._groups, self._alpha_index, self._on_stop = (), None, None

    def connect_outputs(self, groups) -> None:
        """``groups``: the output groups as (state group index, first slot, size), in
        COPIED_OUTPUTS' order (SupervisorOutputs.groups)."""
        self._groups = tuple((index, start, start + size) for index, start, size in groups)

    def call_on_stop(self, callback) -> None:
        """Algorithm1Supervisor.call_on_stop."""
        self._on_stop = callback

    def connect_steering(self, alpha_index: int):
        """The steering sampler's update callback for the alpha group ``alpha_index``."""
        self._alpha_index = alpha_index
        return self.steer

    def update(self, context, discrete_state):
        # The next state arrives initialised to the current one: the kernel updates it.
        state = discrete_state.get_mutable_value(self._state_index)
        stopped = state[PHASE] >= _DONE
        shaft = self._shaft.Eval(context)[0] if self._shaft.HasValue(context) else math.nan
        changed = self._update_entry(state, self._port.Eval(context), self._from_filter,
                                     context.get_time(), shaft, self._params,
                                     self._filter_params, self._scratch)
        if changed:
            for bit, (index, start, end) in enumerate(self._groups):
                if changed >> bit & 1:
                    discrete_state.set_value(index, state[start:end])
            if (changed >> _PHASE_GROUP & 1 and state[PHASE] >= _DONE and not stopped
                    and self._on_stop is not None):
                self._on_stop()

    def steer(self, context, discrete_state):
        # Only the alpha group written; nothing evaluated while the deadband holds.
        # (DiscreteValues.value(i): the same view, a quarter of a microsecond sooner.)
        state = context.get_discrete_state().value(self._state_index)
        if state[DEADBAND] == math.inf:
            return
        self._steer_entry(state, discrete_state.get_mutable_value(self._alpha_index),
                          self._port.Eval(context), self._from_filter, context.get_time(),
                          self._params, self._filter_params, self._scratch)

    def calc_aim(self, context, output):
        output.SetAtIndex(0, self._aim_entry(
            context.get_discrete_state().value(self._state_index), self._port.Eval(context),
            self._from_filter, context.get_time(), self._params, self._filter_params,
            self._scratch))


def compile_decisions(params, inputs, state_index: int) -> CompiledDecisions | None:
    """CompiledDecisions for a supervisor (CompiledDecisions' arguments), or None (after
    one line on stderr, physics/jit.py) when numba cannot compile the kernels: the
    supervisor then runs its Python methods."""
    state, read_only, alpha = np.zeros(SIZE), np.zeros(SIZE), np.zeros(1)
    read_only.flags.writeable = False
    scratch = np.zeros(kernel.SCRATCH)
    port, from_filter, filter_params = inputs.estimate_source()
    source = np.zeros(port.size())
    p = supervisor_kernel_params(params)
    entries = (
        compile_kernel(kernel.update, (state, source, from_filter, 0.0, 0.0, p,
                                       filter_params, scratch), name="supervisor update"),
        compile_kernel(kernel.steer, (read_only, alpha, source, from_filter, 0.0, p,
                                      filter_params, scratch), name="supervisor steering"),
        compile_kernel(kernel.aim, (read_only, source, from_filter, 0.0, p, filter_params,
                                    scratch), name="supervisor aim"))
    if None in entries:
        return None
    return CompiledDecisions(entries, p, inputs, state_index)
