"""GraspDrive: what drives the multibody grasp (vfm_drake.plants.multibody_reference).

The ERM's rotor (speed lag and phase, vfm_drake.physics.erm) drives the pad, the shaft
follows the steering actuator, the tilt couple of eq. 7 presses the object, and the
plant's state is read back as the station's object_state.

The rotor's force on its housing, at rotor phase vartheta and speed w,

    F_x = -m l w^2 cos(vartheta)        along the shaft direction alpha,
    F_z = -k_n m l w^2 sin(vartheta)    along the grasp axis (+z: into the object),

is eqs. 3-4 with the rotor sense of vfm_drake.physics.erm: a housing of mass M_h free in
space accelerates at F / M_h, and an object held by it feels, in the housing's frame,
(f_v, f_n) (M / M_h) in-plane and into its face. Two drives (``simulation.multibody_drive``):

- ``force``: F is the pad's slides' feedforward effort, on the housing's mass
  (erm.housing_mass_kg) hung on the compliant mount (erm.mount_*, the slides' PD gains,
  desired state zero); the z slide's effort also carries the mount's preload, the jaw's
  f_b + M g and the housing's weight, so that the grasp rests at the slides' zero.
- ``orbit``: the pad moved by stiff slides on

      x_p = (m l / M) cos(vartheta),    z_p = k_n (m l / M) sin(vartheta),

  whose acceleration is F / M at a steady speed: the orbit of a housing of the object's
  own mass M, the cycle law's reading of eqs. 3-4 (the force on the object in the pad's
  frame is exactly (f_v, f_n)). Its radius does not depend on the rotor speed; its phase
  turns with the rotor.
"""

from __future__ import annotations

import math

from pydrake.common.value import Value
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import BasicVector, LeafSystem

from vfm_drake.physics.erm import RotorLag, target_rotor_speed
from vfm_drake.physics.planar_body import polar_state
from vfm_drake.physics.thin_object import STANDARD_GRAVITY_M_S2


class GraspDrive(LeafSystem):
    """The multibody grasp's drive and its read-back.

    .. pydrake_system::

        name: GraspDrive
        input_ports:
        - motor_command
        - shaft_state
        - plant_state
        output_ports:
        - vfm_desired_state
        - vfm_feedforward
        - applied_forces
        - object_state

    - ``motor_command`` (3): the station's (frequency [Hz], duty, pulse period [s]).
    - ``shaft_state`` (2): (alpha [rad], alphadot [rad/s]) from SteeringActuator.
    - ``plant_state`` (the plant's whole state): q then v.
    - ``vfm_desired_state`` (6): (alpha, x_p, z_p, alphadot, x_p', z_p') for the PD
      actuators of the shaft and the pad's two slides: the mount's rest x_p = z_p = 0
      under the force drive, the orbit under the orbit drive.
    - ``vfm_feedforward`` (3): the actuators' feedforward efforts: the rotor's force, the
      pad's weight and the mount's preload (force drive), or the orbit's acceleration
      times the masses the slides carry and the pad's weight (orbit drive).
    - ``applied_forces``: eq. 7's tilt force f_d = M g r / r_d on the object, along -z.
    - ``object_state`` (6): (r, phi, psi, rdot, phidot, psidot) of the object's planar joint.

    ``layout`` is the multibody grasp's GraspLayout: the drive, joint state indices, body
    masses and the mount's preload.
    """

    def __init__(self, *, erm, thin_object, finger_radius_m: float, layout, time_step_s: float):
        LeafSystem.__init__(self)
        self._lag = RotorLag(time_step_s, erm.spin_up_time_constant_s,
                             erm.spin_down_time_constant_s)
        self._moment = erm.eccentric_moment_kg_m  # m l [kg m]
        self._k_n = erm.normal_force_ratio
        self._mass = thin_object.mass_kg
        self._tilt_gain = thin_object.mass_kg * STANDARD_GRAVITY_M_S2 / finger_radius_m
        self._layout = layout
        self._motor_port = self.DeclareVectorInputPort("motor_command", 3)
        self._shaft_port = self.DeclareVectorInputPort("shaft_state", 2)
        self._plant_port = self.DeclareVectorInputPort("plant_state", layout.state_size)
        self._rotor_index = self.DeclareDiscreteState(BasicVector([0.0, 0.0]))
        self.DeclarePeriodicDiscreteUpdateEvent(time_step_s, 0.0, self._update_rotor)
        rotor = {self.discrete_state_ticket(self._rotor_index)}
        self.DeclareVectorOutputPort("vfm_desired_state", 6, self._calc_desired,
                                     prerequisites_of_calc=rotor | {self._shaft_port.ticket()})
        self.DeclareVectorOutputPort("vfm_feedforward", 3, self._calc_feedforward,
                                     prerequisites_of_calc=rotor)
        self.DeclareAbstractOutputPort(
            "applied_forces", lambda: Value([ExternallyAppliedSpatialForce()]),
            self._calc_applied, prerequisites_of_calc={self._plant_port.ticket()})
        self.DeclareVectorOutputPort("object_state", 6, self._calc_object_state,
                                     prerequisites_of_calc={self._plant_port.ticket()})

    def _update_rotor(self, context, discrete_state):
        speed, phase = context.get_discrete_state(self._rotor_index).value().tolist()
        frequency_hz, duty, period = self._motor_port.Eval(context).tolist()
        target = target_rotor_speed(context.get_time(), frequency_hz, duty, period)
        discrete_state.set_value(self._rotor_index, self._lag.step(speed, phase, target))

    def _rotor_force(self, context):
        """The rotor's force (F_x, F_z) [N] on its housing, the rotor speed [rad/s] and
        the unit phasors (cos, sin) of its phase."""
        speed, phase = context.get_discrete_state(self._rotor_index).value().tolist()
        c, s = math.cos(phase), math.sin(phase)
        amplitude = self._moment * speed * speed
        return (-amplitude * c, -self._k_n * amplitude * s), speed, (c, s)

    def _calc_desired(self, context, output):
        alpha, rate = self._shaft_port.Eval(context).tolist()
        if self._layout.drive == "force":  # the mount's rest
            output.SetFromVector([alpha, 0.0, 0.0, rate, 0.0, 0.0])
            return
        _, speed, (c, s) = self._rotor_force(context)
        a, b = self._moment / self._mass, self._k_n * self._moment / self._mass
        output.SetFromVector([alpha, a * c, b * s, rate, -a * speed * s, b * speed * c])

    def _calc_feedforward(self, context, output):
        (fx, fz), _, _ = self._rotor_force(context)
        layout = self._layout
        weight = layout.pad_mass_kg * STANDARD_GRAVITY_M_S2
        if layout.drive == "force":
            output.SetFromVector([0.0, fx, fz + weight + layout.mount_preload_n])
            return
        # The orbit's acceleration F / M times the masses each slide carries.
        output.SetFromVector([0.0, layout.slide_mass_kg * fx / self._mass,
                              layout.pad_mass_kg * fz / self._mass + weight])

    def _object_planar(self, context):
        state = self._plant_port.Eval(context)
        q, v = self._layout.object_q, self._layout.object_v
        return [float(state[i]) for i in (q, q + 1, q + 2, v, v + 1, v + 2)]

    def _calc_applied(self, context, output):
        x, y = self._object_planar(context)[:2]
        force = ExternallyAppliedSpatialForce()
        force.body_index = self._layout.object_body_index
        force.F_Bq_W = SpatialForce([0.0, 0.0, 0.0],
                                    [0.0, 0.0, -self._tilt_gain * math.hypot(x, y)])
        output.set_value([force])

    def _calc_object_state(self, context, output):
        output.SetFromVector(polar_state(*self._object_planar(context)))
