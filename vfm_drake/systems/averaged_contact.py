"""AveragedVibrationContact: the cycle-averaged drive and resistance at the VFM contact."""

from __future__ import annotations

from pydrake.systems.framework import LeafSystem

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

    Stateless, like StickSlipContact: the sub-threshold and vibration-off stick is solved
    at the velocity level within each step.
    """

    def __init__(self, law: AveragedContactLaw):
        LeafSystem.__init__(self)
        self._law = law
        self._rotor_speed_port = self.DeclareVectorInputPort("rotor_speed", 1)
        self._shaft_port = self.DeclareVectorInputPort("shaft_state", 2)
        self._object_port = self.DeclareVectorInputPort("object_cartesian_state", 6)
        self._wrench_port = self.DeclareVectorOutputPort("contact_wrench", 3,
                                                         self._calc_wrench)

    def _calc_wrench(self, context, output):
        speed = float(self._rotor_speed_port.Eval(context)[0])
        alpha, rate = self._shaft_port.Eval(context).tolist()
        state = self._object_port.Eval(context).tolist()
        output.SetFromVector(self._law.wrench(*state, speed, alpha, rate))
