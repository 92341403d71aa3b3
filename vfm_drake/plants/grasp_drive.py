"""GraspDrive: what drives the multibody grasp (vfm_drake.plants.multibody_reference).

The ERM's rotor (speed lag and phase, vfm_drake.physics.erm) sets the pad's orbit, the
shaft follows the steering actuator, the tilt couple of eq. 7 presses the object, and the
plant's state is read back as the station's object_state.

The pad's orbit. The cycle law reads eqs. 3-4 as the force the vibration puts on the object
in the pad's frame: the pad's acceleration times the object's mass M. A pad moving on

    x_p = (m l / M) cos(vartheta)          along the shaft direction alpha,
    z_p = k_n (m l / M) sin(vartheta)      towards the object,

accelerates at -(f_v, -f_n) / M at a steady rotor speed, which is exactly that: the orbit of
an ERM's housing shaking a free body of mass M (momentum balance m l = M |x_p|), the rotor
sense of vfm_drake.physics.erm. Its radius does not depend on the rotor speed; its phase
turns with the rotor, which spins up and down with the motor's lag.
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
      actuators of the shaft and the pad's two slides.
    - ``vfm_feedforward`` (3): the actuators' feedforward efforts: the pad's orbit
      acceleration times the masses the slides carry, and the pad's weight.
    - ``applied_forces``: eq. 7's tilt force f_d = M g r / r_d on the object, along -z.
    - ``object_state`` (6): (r, phi, psi, rdot, phidot, psidot) of the object's planar joint.

    ``layout`` is the MultibodyReference's: joint state indices and body masses.
    """

    def __init__(self, *, erm, thin_object, finger_radius_m: float, layout, time_step_s: float):
        LeafSystem.__init__(self)
        self._lag = RotorLag(time_step_s, erm.spin_up_time_constant_s,
                             erm.spin_down_time_constant_s)
        self._radius = erm.eccentric_moment_kg_m / thin_object.mass_kg  # m l / M [m]
        self._k_n = erm.normal_force_ratio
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

    def _orbit(self, context):
        """The pad's (x_p, z_p) [m], rates [m/s] and accelerations [m/s^2]."""
        speed, phase = context.get_discrete_state(self._rotor_index).value().tolist()
        c, s = math.cos(phase), math.sin(phase)
        a, b = self._radius, self._k_n * self._radius
        return (a * c, b * s), (-a * speed * s, b * speed * c), (
            -a * speed * speed * c, -b * speed * speed * s)

    def _calc_desired(self, context, output):
        alpha, rate = self._shaft_port.Eval(context).tolist()
        (x, z), (vx, vz), _ = self._orbit(context)
        output.SetFromVector([alpha, x, z, rate, vx, vz])

    def _calc_feedforward(self, context, output):
        _, _, (ax, az) = self._orbit(context)
        layout = self._layout
        output.SetFromVector([0.0, layout.slide_mass_kg * ax,
                              layout.pad_mass_kg * (az + STANDARD_GRAVITY_M_S2)])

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
