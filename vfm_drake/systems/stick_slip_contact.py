"""StickSlipContact: the cycle-resolved friction law at the VFM contact."""

from __future__ import annotations

from pydrake.systems.framework import BasicVector, LeafSystem

from vfm_drake.objects import ThinObject
from vfm_drake.physics.contact import CycleContactLaw
from vfm_drake.scenario import ContactParams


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

    Choice (DESIGN.md section 3): the plant cannot be handed a stick force, so this system
    solves the discrete Coulomb problem of one step at the velocity level, with the
    object's mass and inertia (vfm_drake.physics.contact), and keeps one bit of discrete
    state, whether the contact stuck in the last step, which selects mu_s or mu_k for the
    stick test. Zero wrench once the contact point has left the outline (a drop).
    """

    def __init__(self, thin_object: ThinObject, contact: ContactParams, time_step_s: float):
        LeafSystem.__init__(self)
        self._law = CycleContactLaw(thin_object, contact, time_step_s)
        self._force_port = self.DeclareVectorInputPort("vibration_force", 2)
        self._shaft_port = self.DeclareVectorInputPort("shaft_state", 2)
        self._object_port = self.DeclareVectorInputPort("object_cartesian_state", 6)
        self._stuck_index = self.DeclareDiscreteState(BasicVector([1.0]))
        self.DeclarePeriodicDiscreteUpdateEvent(time_step_s, 0.0, self._update)
        self._wrench_port = self.DeclareVectorOutputPort("contact_wrench", 3,
                                                         self._calc_wrench)

    def _solve(self, context):
        f_v, f_n = self._force_port.Eval(context).tolist()
        alpha, rate = self._shaft_port.Eval(context).tolist()
        stuck = context.get_discrete_state(self._stuck_index).GetAtIndex(0) > 0.5
        return self._law.wrench(*self._object_port.Eval(context).tolist(), f_v, f_n, alpha, rate,
                                stuck)

    def _update(self, context, discrete_state):
        discrete_state.set_value(self._stuck_index, [float(self._solve(context)[3])])

    def _calc_wrench(self, context, output):
        output.SetFromVector(self._solve(context)[:3])
