"""The station's block loop: ERM, shaft, contact and plant stepped together.

``run_block`` advances the whole station by ``steps`` contact steps with the inputs held,
in the order Drake runs the separate systems' simultaneous discrete updates (every step
uses the states at its start), and writes the outputs. It is the loop of
vfm_drake.systems.fused_dynamics.FusedVfmDynamics, interpreted with lists (the reference)
or compiled by numba with arrays (vfm_drake.physics.jit.compile_kernel): the same code.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from vfm_drake.physics.averaged import averaged_wrench
from vfm_drake.physics.contact import ContactParams, compliant_cycle_wrench, cycle_wrench
from vfm_drake.physics.erm import (
    RotorLagParams,
    motor_command_error,
    rotor_lag_step,
    target_rotor_speed,
    vibration_forces,
)
from vfm_drake.physics.normal_contact import COMPLIANT, pad_motion
from vfm_drake.physics.planar_body import polar_state, step_planar_body
from vfm_drake.physics.steering import SteeringParams, measured_angle, steering_ticks

# The block state: x, y, psi, vx, vy, psidot (the COM in O), rotor speed and phase, shaft
# angle, rate and integral term, and the normal law's gap and gap rate
# (vfm_drake.physics.normal_contact; unused by the quasi-static law).
STATE_SIZE = 13


class BlockParams(NamedTuple):
    """Everything ``run_block`` needs besides the averaged law's table."""

    contact: ContactParams
    lag: RotorLagParams
    loop: SteeringParams
    eccentric_moment: float   # m l [kg m]
    normal_force_ratio: float
    # The steering loop ticks once every steps_per_tick contact steps (cycle model) or
    # ticks_per_step times per contact step (averaged model).
    steps_per_tick: int
    ticks_per_step: int


# run_block's return value when the encoder reading has not changed over the block.
READING_UNCHANGED = math.inf


def run_block(state, object_state, steering_command, motor_command, t0, steps, p, averaged):
    """Advances ``state`` (STATE_SIZE values, overwritten) by ``steps`` steps of p.contact.h
    from time t0 [s] with the inputs held, the station's steering_angle_command (1 value
    [rad]) and motor_command (frequency [Hz], duty, pulse period [s]); writes object_state
    (r, phi, psi, rdot, phidot, psidot) at the block's end. Returns the encoder reading
    [rad] at the block's end (steering_angle_measured) if it differs from the one at its
    start, else READING_UNCHANGED (a shaft at rest: the caller need not write it again);
    NaN if motor_command_error rejects the motor command, nothing written.

    ``averaged`` is the AveragedParams of the averaged law, whose drive is the rotor's
    speed, or None for the cycle-resolved law, driven by the force of eqs. 3-4.
    """
    command = steering_command[0]
    frequency_hz, duty, period = motor_command[0], motor_command[1], motor_command[2]
    if motor_command_error(frequency_hz, duty, period) != 0:
        return math.nan
    x, y, psi, vx, vy, w = state[0], state[1], state[2], state[3], state[4], state[5]
    speed, phase, alpha, rate, integral = state[6], state[7], state[8], state[9], state[10]
    gap, gap_rate = state[11], state[12]
    start_reading = measured_angle(alpha, p.loop)
    c = p.contact
    h = c.h
    cos_alpha, sin_alpha = math.cos(alpha), math.sin(alpha)
    for i in range(steps):
        if averaged is None:
            f_v, f_n = vibration_forces(p.eccentric_moment, p.normal_force_ratio, speed,
                                        phase)
            if c.normal_model == COMPLIANT:
                pad_z, pad_rate = pad_motion(p.eccentric_moment, p.normal_force_ratio, speed,
                                             phase, c.mass)
                fx, fy, tau, gap, gap_rate = compliant_cycle_wrench(
                    x, y, psi, vx, vy, w, gap, gap_rate, f_v, f_n, pad_z, pad_rate,
                    cos_alpha, sin_alpha, rate, c)
            else:
                fx, fy, tau = cycle_wrench(x, y, psi, vx, vy, w, f_v, f_n, cos_alpha,
                                           sin_alpha, rate, c)
        else:
            fx, fy, tau = averaged_wrench(x, y, psi, vx, vy, w, speed, cos_alpha, sin_alpha,
                                          rate, c, averaged)
        x, y, psi, vx, vy, w = step_planar_body(x, y, psi, vx, vy, w, fx, fy, tau, h,
                                                c.mass, c.inertia)
        speed, phase = rotor_lag_step(speed, phase, target_rotor_speed(
            t0 + i * h, frequency_hz, duty, period), p.lag)
        if i % p.steps_per_tick == 0:
            previous = alpha
            alpha, rate, integral = steering_ticks(alpha, rate, integral, command,
                                                   p.ticks_per_step, p.loop)
            if alpha != previous:
                cos_alpha, sin_alpha = math.cos(alpha), math.sin(alpha)
    for k, value in enumerate((x, y, psi, vx, vy, w, speed, phase, alpha, rate, integral,
                               gap, gap_rate)):
        state[k] = value
    for k, value in enumerate(polar_state(x, y, psi, vx, vy, w)):
        object_state[k] = value
    reading = measured_angle(alpha, p.loop)
    return READING_UNCHANGED if reading == start_reading else reading
