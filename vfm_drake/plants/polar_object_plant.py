"""PolarObjectPlant: the thin object's planar rigid-body dynamics (eqs. 11-13)."""

from __future__ import annotations

from pydrake.systems.framework import BasicVector, LeafSystem

from vfm_drake.config import InitialState
from vfm_drake.physics.planar_body import cartesian_state, polar_state, step_planar_body
from vfm_drake.physics.thin_object import ThinObject


class PolarObjectPlant(LeafSystem):
    """The object in the plane of frame O, integrated in Cartesian coordinates.

    .. pydrake_system::

        name: PolarObjectPlant
        input_ports:
        - contact_wrench
        output_ports:
        - object_state
        - object_cartesian_state

    - ``contact_wrench`` (3): mean (F_x, F_y) [N] in O and torque about the COM [N m] over
      the coming step.
    - ``object_state`` (6): (r [m], phi [rad], psi [rad], rdot [m/s], phidot [rad/s],
      psidot [rad/s]), the paper's polar state of the COM in O; at r = 0, phi = phidot = 0.
    - ``object_cartesian_state`` (6): the discrete state (x, y, psi, vx, vy, psidot).

    Eqs. 11-12 are Newton's law for the COM in polar form; the plant integrates it in
    Cartesian form, which has no singularity at r = 0, by symplectic Euler with step
    ``time_step_s`` (vfm_drake.physics.planar_body, which also explains eq. 13's sign).
    """

    def __init__(self, thin_object: ThinObject, time_step_s: float,
                 initial_state: InitialState = InitialState()):
        LeafSystem.__init__(self)
        self._h = time_step_s
        self._mass = thin_object.mass_kg
        self._inertia = thin_object.rotational_inertia_kg_m2
        self._wrench_port = self.DeclareVectorInputPort("contact_wrench", 3)
        s = initial_state
        self._state_index = self.DeclareDiscreteState(BasicVector(list(cartesian_state(
            s.r_m, s.phi_rad, s.psi_rad, s.rdot_m_s, s.phidot_rad_s, s.psidot_rad_s))))
        self.DeclarePeriodicDiscreteUpdateEvent(time_step_s, 0.0, self._update)
        self._polar_port = self.DeclareVectorOutputPort(
            "object_state", 6, self._calc_polar,
            prerequisites_of_calc={self.discrete_state_ticket(self._state_index)})
        self._cartesian_port = self.DeclareStateOutputPort(
            "object_cartesian_state", self._state_index)

    def _update(self, context, discrete_state):
        state = context.get_discrete_state(self._state_index).value().tolist()
        fx, fy, tau = self._wrench_port.Eval(context).tolist()
        discrete_state.set_value(self._state_index, step_planar_body(
            *state, fx, fy, tau, self._h, self._mass, self._inertia))

    def _calc_polar(self, context, output):
        output.SetFromVector(polar_state(*context.get_discrete_state(self._state_index).value()))
