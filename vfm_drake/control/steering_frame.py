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
    - ``steering_angle_measured`` (1): the shaft's encoder angle [rad]: where the command
      starts at initialisation (the estimate may not be valid yet), and what the command
      leads by at most ``max_lead_rad``.
    - ``deadband`` (1, optional) [rad]: the command moves only when phi_hat + theta has
      left the deadband about it; infinite holds the shaft, 0 (or unconnected) follows
      every sample. The supervisor holds the shaft while the motor is off (a shaft that
      kept following a turning object would drag it on through the patch's static
      friction) and gives the translations a deadband.
    - ``steering_angle_command`` (1): absolute shaft direction alpha [rad], the 2 pi
      multiple of phi_hat + theta nearest the previous command, so the shaft never takes a
      full turn when phi wraps; but never more than ``max_lead_rad`` from the measured
      angle (direct feedthrough from it).

    The lead limit is for the firmware's position loop (DESIGN.md section 1): its PI law
    saturates at 72 counts (9 degrees) of error, so a command further ahead does not turn
    the shaft faster, but its integral term, clipped only at the output limit, goes on
    growing with the error: a 180 degree step leaves it wound so far that the shaft then
    sits some 3 degrees off its command and creeps back over seconds, and an object stuck
    to the patch (motor off, or between pulses) turns with it. A lead of a little more than
    the saturation plus a command period's travel at full speed keeps the shaft at full
    speed with the integral a fraction of that.

    Sampled every ``period_s`` (and at initialisation); alpha is held in between.
    Discrete state: alpha [rad].
    """

    def __init__(self, period_s: float, max_lead_rad: float = math.inf):
        LeafSystem.__init__(self)
        self._max_lead = max_lead_rad
        self._theta_port = self.DeclareVectorInputPort("theta", 1)
        self._state_port = self.DeclareVectorInputPort("estimated_state", 3)
        self._measured_port = self.DeclareVectorInputPort("steering_angle_measured", 1)
        self._deadband_port = self.DeclareVectorInputPort("deadband", 1)
        self._alpha_index = self.DeclareDiscreteState(BasicVector([0.0]))
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)
        self._command_port = self.DeclareVectorOutputPort(
            "steering_angle_command", 1, self._calc_command,
            prerequisites_of_calc={self.discrete_state_ticket(self._alpha_index),
                                   self._measured_port.ticket()})

    def _calc_command(self, context, output):
        alpha = context.get_discrete_state(self._alpha_index).GetAtIndex(0)
        measured = self._measured_port.Eval(context)[0]
        lead = min(self._max_lead, max(-self._max_lead, alpha - measured))
        output.SetAtIndex(0, measured + lead)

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
