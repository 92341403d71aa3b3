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
        - deadband (optional)
        output_ports:
        - steering_angle_command

    - ``theta`` (1): steering angle relative to r-hat [rad].
    - ``estimated_state`` (3): (r [m], phi [rad], psi [rad]) of the object in O.
    - ``steering_angle_measured`` (1): the shaft's encoder angle [rad]; read only at
      initialisation, where the command starts (the estimate may not be valid yet).
    - ``deadband`` (1, optional) [rad]: the command moves only when phi_hat + theta has
      left the deadband about it; infinite holds the shaft, 0 (or unconnected) follows
      every sample. The supervisor holds the shaft while the motor is off (a shaft that
      kept following a turning object would drag it on through the patch's static
      friction) and gives the translations a deadband.
    - ``steering_angle_command`` (1): absolute shaft direction alpha [rad], the 2 pi
      multiple of phi_hat + theta nearest the previous command, so the shaft never takes a
      full turn when phi wraps.

    Sampled every ``period_s`` (and at initialisation); the command is held in between.
    Discrete state: alpha [rad].
    """

    def __init__(self, period_s: float):
        LeafSystem.__init__(self)
        self._theta_port = self.DeclareVectorInputPort("theta", 1)
        self._state_port = self.DeclareVectorInputPort("estimated_state", 3)
        self._measured_port = self.DeclareVectorInputPort("steering_angle_measured", 1)
        self._deadband_port = self.DeclareVectorInputPort("deadband", 1)
        self._alpha_index = self.DeclareDiscreteState(BasicVector([0.0]))
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)
        self._command_port = self.DeclareVectorOutputPort(
            "steering_angle_command", 1, self._calc_command,
            prerequisites_of_calc={self.discrete_state_ticket(self._alpha_index)})

    def _calc_command(self, context, output):
        output.SetAtIndex(0, context.get_discrete_state(self._alpha_index).GetAtIndex(0))

    def _update(self, context, discrete_state):
        deadband = 0.0
        if self._deadband_port.HasValue(context):
            deadband = self._deadband_port.Eval(context)[0]
        alpha = context.get_discrete_state(self._alpha_index).GetAtIndex(0)
        wanted = self._nearest(context, alpha)
        if abs(wanted - alpha) > deadband:
            discrete_state.set_value(self._alpha_index, [wanted])

    def _initialize(self, context, discrete_state):
        # Where the shaft is: the estimate may not be valid yet.
        discrete_state.set_value(self._alpha_index,
                                 [self._measured_port.Eval(context)[0]])

    def _nearest(self, context, reference):
        """phi_hat + theta [rad] on the 2 pi branch nearest ``reference``."""
        alpha = self._state_port.Eval(context)[1] + self._theta_port.Eval(context)[0]
        return alpha + 2.0 * math.pi * round((reference - alpha) / (2.0 * math.pi))
