"""AveragedVibrationContact: the cycle-averaged drive and resistance at the VFM contact."""

from __future__ import annotations

from pydrake.systems.framework import BasicVector, LeafSystem

from vfm_drake.physics.averaged import AveragedContactLaw


class AveragedVibrationContact(LeafSystem):
    """The averaged contact law of vfm_drake.physics.averaged, one step at a time.

    .. pydrake_system::

        name: AveragedVibrationContact
        input_ports:
        - rotor_speed
        - shaft_state
        - object_cartesian_state
        output_ports:
        - contact_wrench

    - ``rotor_speed`` (1): ERM rotor speed w [rad/s] from ErmForceSource.
    - ``shaft_state`` (2): (alpha [rad], alphadot [rad/s]) from SteeringActuator.
    - ``object_cartesian_state`` (6): (x, y, psi, vx, vy, psidot) from PolarObjectPlant.
    - ``contact_wrench`` (3): mean (F_x, F_y) [N] in O and torque about the COM [N m] over
      the step; PolarObjectPlant steps with the same period.

    Discrete state: whether the contact stuck in the last step (for the sub-threshold and
    vibration-off stick, as in StickSlipContact).
    """

    def __init__(self, law: AveragedContactLaw):
        LeafSystem.__init__(self)
        self._law = law
        self._rotor_speed_port = self.DeclareVectorInputPort("rotor_speed", 1)
        self._shaft_port = self.DeclareVectorInputPort("shaft_state", 2)
        self._object_port = self.DeclareVectorInputPort("object_cartesian_state", 6)
        self._stuck_index = self.DeclareDiscreteState(BasicVector([1.0]))
        self.DeclarePeriodicDiscreteUpdateEvent(law.h, 0.0, self._update)
        self._wrench_port = self.DeclareVectorOutputPort("contact_wrench", 3,
                                                         self._calc_wrench)

    def _solve(self, context):
        speed = float(self._rotor_speed_port.Eval(context)[0])
        alpha, rate = self._shaft_port.Eval(context).tolist()
        stuck = context.get_discrete_state(self._stuck_index).GetAtIndex(0) > 0.5
        return self._law.wrench(*self._object_port.Eval(context).tolist(), speed, alpha, rate, stuck)

    def _update(self, context, discrete_state):
        discrete_state.set_value(self._stuck_index, [float(self._solve(context)[3])])

    def _calc_wrench(self, context, output):
        output.SetFromVector(self._solve(context)[:3])
