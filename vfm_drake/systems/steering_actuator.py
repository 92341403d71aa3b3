"""SteeringActuator: the VFM shaft under the firmware's position loop."""

from __future__ import annotations

from pydrake.systems.framework import BasicVector, LeafSystem

from vfm_drake.config import SteeringParams
from vfm_drake.physics.steering import SteeringLoop


class SteeringActuator(LeafSystem):
    """Geared shaft, encoder and firmware PI loop (vfm_drake.physics.steering).

    .. pydrake_system::

        name: SteeringActuator
        input_ports:
        - steering_angle_command
        output_ports:
        - steering_angle_measured
        - shaft_state

    - ``steering_angle_command`` (1): absolute shaft direction alpha in O [rad], not wrapped.
    - ``steering_angle_measured`` (1): the encoder reading [rad], whole counts of
      2 pi / counts_per_rev (2800 per rev by default); zero at the homing switch, which is
      aligned with O's +x axis.
    - ``shaft_state`` (2): true (alpha [rad], alphadot [rad/s]) for the contact law.

    Discrete state (alpha, alphadot, error integral [count s]) updated every control tick.
    """

    def __init__(self, steering: SteeringParams, initial_angle_rad: float = 0.0):
        LeafSystem.__init__(self)
        self._loop = SteeringLoop(steering)
        self._command_port = self.DeclareVectorInputPort("steering_angle_command", 1)
        self._state_index = self.DeclareDiscreteState(
            BasicVector([initial_angle_rad, 0.0, 0.0]))
        self.DeclarePeriodicDiscreteUpdateEvent(steering.control_period_s, 0.0, self._update)
        ticket = {self.discrete_state_ticket(self._state_index)}
        self._measured_port = self.DeclareVectorOutputPort(
            "steering_angle_measured", 1, self._calc_measured, prerequisites_of_calc=ticket)
        self._shaft_port = self.DeclareVectorOutputPort(
            "shaft_state", 2, self._calc_shaft_state, prerequisites_of_calc=ticket)

    def _update(self, context, discrete_state):
        command = float(self._command_port.Eval(context)[0])
        alpha, rate, integral = context.get_discrete_state(self._state_index).value().tolist()
        discrete_state.set_value(self._state_index,
                                 self._loop.step(alpha, rate, integral, command))

    def _calc_measured(self, context, output):
        alpha = context.get_discrete_state(self._state_index).GetAtIndex(0)
        output.SetAtIndex(0, self._loop.measured_angle(alpha))

    def _calc_shaft_state(self, context, output):
        output.SetFromVector(context.get_discrete_state(self._state_index).value()[:2])
