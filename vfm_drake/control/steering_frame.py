"""SteeringFrame: the shaft command from an absolute aim, continuous, with a deadband and a
lead limit."""

from __future__ import annotations

import math

from pydrake.systems.framework import BasicVector, LeafSystem

_TWO_PI = 2.0 * math.pi


class SteeringFrame(LeafSystem):
    """The station's steering_angle_command from the aim alpha, kept continuous across the
    aim's 2 pi wraps.

    .. pydrake_system::

        name: SteeringFrame
        input_ports:
        - steering_aim
        - steering_angle_measured
        - deadband (optional)
        output_ports:
        - steering_angle_command

    - ``steering_aim`` (1): the shaft's wanted absolute direction alpha [rad] in O, on any
      2 pi branch.
    - ``steering_angle_measured`` (1): the shaft's encoder angle [rad]: where the command
      starts at initialisation (the estimate may not be valid yet), and what the command
      leads by at most ``max_lead_rad``.
    - ``deadband`` (1, optional) [rad]: the command moves only when the aim has left the
      deadband about it; infinite holds the shaft, 0 (or unconnected) follows every sample.
    - ``steering_angle_command`` (1): the absolute shaft direction [rad]: the 2 pi multiple
      of the aim nearest the previous command, so that the shaft never takes a full turn
      when the aim wraps; but never more than ``max_lead_rad`` from the measured angle
      (direct feedthrough from it).

    The lead limit is for the firmware's position loop (docs/design.md, "Steering
    actuator", "Controller additions"): its PI law saturates at 72 counts (9 degrees) of
    error, so a command further ahead does not turn the shaft faster, but winds up the
    integral term, which then leaves the shaft off its command for seconds.

    Sampled every ``period_s`` [s] (and at initialisation); the command is held in between.
    Discrete state: the command before the lead limit [rad].
    """

    def __init__(self, period_s: float, max_lead_rad: float = math.inf):
        LeafSystem.__init__(self)
        self._max_lead = max_lead_rad
        self._aim_port = self.DeclareVectorInputPort("steering_aim", 1)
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
        # Called at every steering period: the state read and written in place (the next
        # state arrives initialised to the current one), the aim's branch inline.
        deadband = (self._deadband_port.Eval(context)[0]
                    if self._deadband_port.HasValue(context) else 0.0)
        state = discrete_state.get_mutable_value(self._alpha_index)
        alpha = float(state[0])
        aim = self._aim_port.Eval(context)[0]
        wanted = aim + _TWO_PI * round((alpha - aim) / _TWO_PI)
        if abs(wanted - alpha) > deadband:
            state[0] = wanted

    def _initialize(self, context, discrete_state):
        # Where the shaft is: the estimate may not be valid yet.
        discrete_state.set_value(self._alpha_index,
                                 [self._measured_port.Eval(context)[0]])
