"""StickSlipContact: the cycle-resolved friction law at the VFM contact."""

from __future__ import annotations

from pydrake.systems.framework import LeafSystem

from vfm_drake.config import ContactParams
from vfm_drake.physics.contact import CycleContactLaw
from vfm_drake.physics.thin_object import ThinObject


class StickSlipContact(LeafSystem):
    """Eqs. 6-10 with the patch torsion, solved at the velocity level for each step.

    .. pydrake_system::

        name: StickSlipContact
        input_ports:
        - vibration_force
        - shaft_state
        - object_cartesian_state
        output_ports:
        - contact_wrench

    - ``vibration_force`` (2): (f_v, f_n) [N] from ErmForceSource.
    - ``shaft_state`` (2): (alpha [rad], alphadot [rad/s]) from SteeringActuator.
    - ``object_cartesian_state`` (6): (x, y, psi, vx, vy, psidot) of the COM in O from
      PolarObjectPlant, at the start of the step.
    - ``contact_wrench`` (3): mean (F_x, F_y) [N] in O and torque about the COM [N m] over
      the step that starts now; PolarObjectPlant must step with the same ``time_step_s``.

    Stick at the velocity level (docs/design.md, "Contact law"): the plant cannot be handed
    a stick force, so this system solves the discrete Coulomb problem of one step with the
    object's mass and inertia (vfm_drake.physics.contact): the wrench it outputs is the one
    that, integrated by the plant over the step, makes the contact stick exactly or slide
    with maximum dissipation. It has no state of its own; its output feeds through from
    the other systems' states, which have no feedthrough, so there is no algebraic loop.
    Zero wrench once the contact point has left the outline (a drop).
    """

    def __init__(self, thin_object: ThinObject, contact: ContactParams, time_step_s: float):
        LeafSystem.__init__(self)
        self._law = CycleContactLaw(thin_object, contact, time_step_s)
        self._force_port = self.DeclareVectorInputPort("vibration_force", 2)
        self._shaft_port = self.DeclareVectorInputPort("shaft_state", 2)
        self._object_port = self.DeclareVectorInputPort("object_cartesian_state", 6)
        self._wrench_port = self.DeclareVectorOutputPort("contact_wrench", 3,
                                                         self._calc_wrench)

    def _calc_wrench(self, context, output):
        f_v, f_n = self._force_port.Eval(context).tolist()
        alpha, rate = self._shaft_port.Eval(context).tolist()
        state = self._object_port.Eval(context).tolist()
        output.SetFromVector(self._law.wrench(*state, f_v, f_n, alpha, rate))
