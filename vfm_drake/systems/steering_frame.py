"""SteeringFrame: the relative steering angle theta turned into the absolute shaft angle."""

from __future__ import annotations

import math

from pydrake.systems.framework import BasicVector, LeafSystem


class SteeringFrame(LeafSystem):
    """alpha = phi_hat + theta (eq. 14's frame), kept continuous across phi's wrap.

    .. pydrake_system::

        name: SteeringFrame
        input_ports:
        - theta
        - estimated_state
        - steering_angle_measured
        output_ports:
        - steering_angle_command

    - ``theta`` (1): steering angle relative to r-hat [rad].
    - ``estimated_state`` (3): (r [m], phi [rad], psi [rad]) of the object in O.
    - ``steering_angle_measured`` (1): the shaft's encoder angle [rad]; read only at
      initialisation, to start on the 2 pi branch nearest the shaft.
    - ``steering_angle_command`` (1): absolute shaft direction alpha [rad], the 2 pi
      multiple of phi_hat + theta nearest the previous command, so the shaft never takes a
      full turn when phi wraps.

    Sampled every ``period_s`` (and at initialisation); the command is held in between.
    """

    def __init__(self, period_s: float):
        LeafSystem.__init__(self)
        self._theta_port = self.DeclareVectorInputPort("theta", 1)
        self._state_port = self.DeclareVectorInputPort("estimated_state", 3)
        self._measured_port = self.DeclareVectorInputPort("steering_angle_measured", 1)
        self._alpha_index = self.DeclareDiscreteState(BasicVector([0.0]))
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)
        self._command_port = self.DeclareStateOutputPort("steering_angle_command",
                                                         self._alpha_index)

    def _initialize(self, context, discrete_state):
        self._set_nearest(context, discrete_state, self._measured_port.Eval(context)[0])

    def _update(self, context, discrete_state):
        self._set_nearest(context, discrete_state,
                          context.get_discrete_state(self._alpha_index).GetAtIndex(0))

    def _set_nearest(self, context, discrete_state, reference):
        alpha = self._state_port.Eval(context)[1] + self._theta_port.Eval(context)[0]
        alpha += 2.0 * math.pi * round((reference - alpha) / (2.0 * math.pi))
        discrete_state.set_value(self._alpha_index, [alpha])
