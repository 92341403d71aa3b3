"""SupervisorSteering: SteeringFrame's sampler (AimBranch) declared on the supervisor
itself, so that a steering period of the closed loop is one Python callback, reading the
aim and the deadband from the supervisor's state, instead of three (the sampler's update,
the supervisor's aim output and its deadband output)."""

from __future__ import annotations

import math

from pydrake.systems.framework import BasicVector, LeafSystem

from vfm_drake.control.steering_frame import branch_alpha


class SupervisorSteering:
    """Declares on ``system`` (Algorithm1Supervisor) a discrete state group alpha [rad],
    the shaft command before SteeringFrame's lead limit, and its state output port
    ``steering_alpha`` (1), for a LeadLimit (steering_frame.py) to take.

    Alpha is initialised to ``shaft``'s value (the measured shaft angle [rad], an input
    port of ``system``; 0 if unconnected) and updated every ``period_s`` [s] as an
    AimBranch fed by the supervisor's ``steering_aim`` and ``steering_deadband`` outputs
    would be (branch_alpha, the same operations on the same values): ``read(context)``
    gives the supervisor's state values (a list), ``deadband_slot`` the deadband's index
    in them, and ``aim(context, values)`` the aim [rad] those outputs give. The aim is not
    evaluated while an infinite deadband holds the shaft. At a time when the supervisor's
    own update is due too, both read the state before either update, as two systems
    would. With ``compiled`` (the supervisor's CompiledDecisions) the update is its
    compiled one, the same operations.
    """

    def __init__(self, system: LeafSystem, period_s: float, *, shaft, read,
                 deadband_slot: int, aim, compiled=None):
        self._shaft, self._read, self._deadband_slot, self._aim = (
            shaft, read, deadband_slot, aim)
        alpha_index = system.DeclareDiscreteState(BasicVector([0.0]))
        self.alpha_index = int(alpha_index)  # an int: cheaper to pass at every period
        system.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        update = (self._update if compiled is None
                  else compiled.connect_steering(self.alpha_index))
        system.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, update)
        system.DeclareStateOutputPort("steering_alpha", alpha_index)

    def _update(self, context, discrete_state):
        # Called at every steering period: only the alpha group written (the next state
        # arrives initialised to the current one).
        values = self._read(context)
        deadband = values[self._deadband_slot]
        if deadband == math.inf:
            return
        state = discrete_state.get_mutable_value(self.alpha_index)
        wanted = branch_alpha(float(state[0]), self._aim(context, values), deadband)
        if wanted is not None:
            state[0] = wanted

    def _initialize(self, context, discrete_state):
        # Where the shaft is: the estimate may not be valid yet.
        shaft = self._shaft.Eval(context)[0] if self._shaft.HasValue(context) else 0.0
        discrete_state.set_value(self.alpha_index, [shaft])
