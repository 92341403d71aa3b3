"""ErmForceSource: the VFM's vibration motor as a discrete-time Drake system."""

from __future__ import annotations

from pydrake.systems.framework import BasicVector, LeafSystem

from vfm_drake.config import ErmParams
from vfm_drake.physics.erm import (
    RotorLag,
    check_motor_command,
    target_rotor_speed,
    vibration_forces,
)


class ErmForceSource(LeafSystem):
    """The ERM motor: rotor-speed lag, duty-cycle pulses and the force of eqs. 3-4.

    .. pydrake_system::

        name: ErmForceSource
        input_ports:
        - motor_command
        output_ports:
        - vibration_force
        - rotor_speed

    - ``motor_command`` (3): frequency_hz [Hz] (0 = off), duty_cycle in [0, 1],
      pulse_period_s [s]. The motor is powered during the first duty_cycle of every pulse
      period counted from t = 0 (the pulse train Omega(t)); otherwise it coasts down.
    - ``vibration_force`` (2): (f_v, f_n) [N], the in-plane force along the shaft and the
      normal force into the object, with the spin sense of vfm_drake.physics.erm (the object
      drifts along +theta-hat).
    - ``rotor_speed`` (1): w [rad/s].

    Discrete state (rotor speed [rad/s], rotor phase [rad]) updated every ``time_step_s``
    with the exact solution of the first-order lag under a held target speed. A command out
    of range raises ValueError naming the field.
    """

    def __init__(self, erm: ErmParams, time_step_s: float):
        LeafSystem.__init__(self)
        self._erm = erm
        self._lag = RotorLag(time_step_s, erm.spin_up_time_constant_s,
                             erm.spin_down_time_constant_s)
        self._motor_command_port = self.DeclareVectorInputPort("motor_command", 3)
        self._state_index = self.DeclareDiscreteState(BasicVector([0.0, 0.0]))
        self.DeclarePeriodicDiscreteUpdateEvent(time_step_s, 0.0, self._update)
        ticket = {self.discrete_state_ticket(self._state_index)}
        self._force_port = self.DeclareVectorOutputPort(
            "vibration_force", 2, self._calc_force, prerequisites_of_calc=ticket)
        self._rotor_speed_port = self.DeclareVectorOutputPort(
            "rotor_speed", 1, self._calc_rotor_speed, prerequisites_of_calc=ticket)

    def _update(self, context, discrete_state):
        frequency_hz, duty, period = self._motor_command_port.Eval(context).tolist()
        check_motor_command(frequency_hz, duty, period)
        speed, phase = context.get_discrete_state(self._state_index).value().tolist()
        target = target_rotor_speed(context.get_time(), frequency_hz, duty, period)
        discrete_state.set_value(self._state_index, self._lag.step(speed, phase, target))

    def _calc_force(self, context, output):
        speed, phase = context.get_discrete_state(self._state_index).value().tolist()
        output.SetFromVector(vibration_forces(self._erm.eccentric_moment_kg_m,
                                              self._erm.normal_force_ratio, speed, phase))

    def _calc_rotor_speed(self, context, output):
        output.SetAtIndex(0, context.get_discrete_state(self._state_index).GetAtIndex(0))
