"""FusedVfmDynamics: the station's ERM, shaft, contact and plant in one LeafSystem.

Python LeafSystems cost microseconds per callback, and the cycle model steps at 20 kHz, so
the separate systems (ErmForceSource, SteeringActuator, StickSlipContact or
AveragedVibrationContact, PolarObjectPlant) run only about twice real time. This system
calls the very same kernels (vfm_drake.physics) in one loop per block of steps, behind the
station's ports, in the order Drake runs the separate systems' simultaneous discrete
updates: every step uses the states at its start. The inputs are sampled once per block
(``simulation.fused_block_period_s``); tests/test_station.py checks that both stations give
the same trajectory.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from vfm_drake.physics.erm import (
    RotorLag,
    check_motor_command,
    target_rotor_speed,
    vibration_forces,
)
from vfm_drake.physics.planar_body import cartesian_state, polar_state, step_planar_body
from vfm_drake.physics.steering import SteeringLoop

# Layout of the discrete state vector.
_OBJECT = slice(0, 6)       # x, y, psi, vx, vy, psidot
_ROTOR_SPEED, _ROTOR_PHASE = 6, 7
_SHAFT = slice(8, 11)       # alpha, alphadot, integral term


class FusedVfmDynamics(LeafSystem):
    """The simulation station's dynamics, fused for speed.

    .. pydrake_system::

        name: FusedVfmDynamics
        input_ports:
        - steering_angle_command
        - motor_command
        output_ports:
        - steering_angle_measured
        - object_state

    Ports as in vfm_drake.station. ``contact_law`` is a CycleContactLaw (the rotor's force
    of eqs. 3-4 drives it) or an AveragedContactLaw (the rotor's speed drives it); its step
    ``contact_law.h`` is the inner step, and the steering loop ticks every
    ``steering.control_period_s``; one is a whole multiple of the other.
    """

    def __init__(self, *, contact_law, erm, steering, initial_state, block_period_s: float):
        LeafSystem.__init__(self)
        h = contact_law.h
        self._law = contact_law
        self._cycle_resolved = hasattr(contact_law, "normal_load")
        self._erm = erm
        self._lag = RotorLag(h, erm.spin_up_time_constant_s, erm.spin_down_time_constant_s)
        self._loop = SteeringLoop(steering)
        self._h = h
        self._steps = int(round(block_period_s / h))
        # The steering loop ticks once every few contact steps (cycle model) or a few
        # times per contact step (averaged model).
        self._steps_per_tick = max(1, int(round(steering.control_period_s / h)))
        self._ticks_per_step = max(1, int(round(h / steering.control_period_s)))
        s = initial_state
        x0 = np.zeros(11)
        x0[_OBJECT] = cartesian_state(s.r_m, s.phi_rad, s.psi_rad, s.rdot_m_s,
                                      s.phidot_rad_s, s.psidot_rad_s)
        x0[_SHAFT.start] = s.shaft_angle_rad
        self._state_index = self.DeclareDiscreteState(BasicVector(x0))
        self._steering_port = self.DeclareVectorInputPort("steering_angle_command", 1)
        self._motor_port = self.DeclareVectorInputPort("motor_command", 3)
        self.DeclarePeriodicDiscreteUpdateEvent(block_period_s, 0.0, self._update)
        ticket = {self.discrete_state_ticket(self._state_index)}
        self._measured_port = self.DeclareVectorOutputPort(
            "steering_angle_measured", 1, self._calc_measured, prerequisites_of_calc=ticket)
        self._object_state_port = self.DeclareVectorOutputPort(
            "object_state", 6, self._calc_object_state, prerequisites_of_calc=ticket)

    def _update(self, context, discrete_state):
        # Python floats: arithmetic on numpy scalars is several times slower.
        command = float(self._steering_port.Eval(context)[0])
        frequency_hz, duty, period = self._motor_port.Eval(context).tolist()
        check_motor_command(frequency_hz, duty, period)
        (x, y, psi, vx, vy, w, speed, phase, alpha, rate,
         integral) = context.get_discrete_state(self._state_index).value().tolist()
        law, lag, loop, h = self._law, self._lag, self._loop, self._h
        wrench, lag_step, loop_step = law.wrench, lag.step, loop.step
        mass, inertia = law.mass, law.inertia
        moment, ratio = self._erm.eccentric_moment_kg_m, self._erm.normal_force_ratio
        steps_per_tick, ticks_per_step = self._steps_per_tick, self._ticks_per_step
        cycle_resolved = self._cycle_resolved
        t0 = context.get_time()
        for i in range(self._steps):
            if cycle_resolved:
                f_v, f_n = vibration_forces(moment, ratio, speed, phase)
                fx, fy, tau = wrench(x, y, psi, vx, vy, w, f_v, f_n, alpha, rate)
            else:
                fx, fy, tau = wrench(x, y, psi, vx, vy, w, speed, alpha, rate)
            x, y, psi, vx, vy, w = step_planar_body(x, y, psi, vx, vy, w, fx, fy, tau, h,
                                                    mass, inertia)
            speed, phase = lag_step(speed, phase, target_rotor_speed(
                t0 + i * h, frequency_hz, duty, period))
            if i % steps_per_tick == 0:
                alpha, rate, integral = loop_step(alpha, rate, integral, command,
                                                  ticks_per_step)
        discrete_state.set_value(self._state_index, [
            x, y, psi, vx, vy, w, speed, phase, alpha, rate, integral])

    def _calc_measured(self, context, output):
        alpha = context.get_discrete_state(self._state_index).GetAtIndex(_SHAFT.start)
        output.SetAtIndex(0, self._loop.measured_angle(alpha))

    def _calc_object_state(self, context, output):
        state = context.get_discrete_state(self._state_index).value().tolist()
        output.SetFromVector(polar_state(*state[_OBJECT]))
