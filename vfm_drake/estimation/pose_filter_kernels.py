"""PoseFilter's arithmetic (estimation/pose_filter.py): one update, and the estimate and
the covariance predicted to an evaluation's time, on the filter's state vector.

The kernels are plain Python on floats and indexable sequences: PoseFilter calls the
entry points ``update``, ``estimate`` and ``covariance`` interpreted on lists (the
reference, ``simulation.kernels: python``) or compiled by numba on arrays
(vfm_drake.physics.jit.compile_kernel), and they call the ``@jitable`` rest: the same
code. Frame O; SI units.

The state (``SIZE`` floats): from 0 the mean (x, y, psi, vx, vy, psidot) [m, m, rad, m/s,
m/s, rad/s]; the covariance, block-diagonal (the axes are independent: per-axis model, noises
and start), as axis k's 2 x 2 block (P_k,k, P_k,k+3, P_k+3,k+3) of (pose k, rate k) from
``COVARIANCE + 3 k``; the clock (capture time of the last taken frame [s], frames rejected
in all, rejected in a row); the drive's record (drive_gain.py) from ``DRIVE``.

``params`` (``kernel_params``): the white accelerations' spectral
densities (x, y, psi), the measurement variances (x, y, psi), the start's variances (pose
x, y, psi, then rates), the squared spin and position bounds, the gate, the rejections
before a restart and the rotor's spin-up and spin-down time constants.
"""

from __future__ import annotations

import math

import numpy as np

from vfm_drake.estimation import drive_gain
from vfm_drake.physics import angles
from vfm_drake.physics.jit import jitable

COVARIANCE, CLOCK, DRIVE = 6, 15, 18
SIZE = DRIVE + drive_gain.RECORD_SIZE
_DENSITY, _NOISE, _START, _SPIN_BOUND2, _POSITION_BOUND2 = 0, 3, 6, 12, 13
_GATE, _MAX_REJECTED, _SPIN_UP, _SPIN_DOWN = 14, 15, 16, 17
_PSIDOT_VARIANCE = COVARIANCE + 8  # P_5,5
wrap_to_pi = jitable(angles.wrap_to_pi)


def initial_state() -> np.ndarray:
    """The state before the first frame: no frame taken (capture time -inf)."""
    state = np.zeros(SIZE)
    state[CLOCK] = -math.inf
    return state


def kernel_params(params) -> np.ndarray:
    """``params`` (a PoseFilterParams) as the kernels' float array."""
    starts = np.square([params.position_sigma_m, params.position_sigma_m,
                        params.orientation_sigma_rad, params.initial_speed_sigma_m_s,
                        params.initial_speed_sigma_m_s, params.initial_spin_sigma_rad_s])
    return np.array([
        params.acceleration_density_m2_s3, params.acceleration_density_m2_s3,
        params.angular_acceleration_density_rad2_s3, params.position_sigma_m ** 2,
        params.position_sigma_m ** 2, params.orientation_sigma_rad ** 2, *starts,
        params.spin_sigma_bound_rad_s ** 2, params.position_sigma_bound_m ** 2,
        params.gate_chi2, params.max_rejected_frames, params.spin_up_time_constant_s,
        params.spin_down_time_constant_s])


@jitable
def _predict_axis(state, k: int, dt: float, tau: float, moved: float, added: float,
                  q: float):
    """Axis k of (x, y, psi) predicted over dt [s], its rate acting for tau [s], moved
    [m or rad] and its variance ``added`` besides: (position, rate, P_kk, P_k,k+3,
    P_k+3,k+3), the step F P F^T + Q of its 2 x 2 block, Q the white acceleration's of
    density q over dt."""
    a, b, c = state[COVARIANCE + 3 * k], state[COVARIANCE + 3 * k + 1], state[
        COVARIANCE + 3 * k + 2]
    return (state[k] + tau * state[k + 3] + moved, state[k + 3],
            a + tau * (2.0 * b + tau * c) + q * dt ** 3.0 / 3.0 + added,
            b + tau * c + q * dt ** 2.0 / 2.0, c + q * dt)


@jitable
def _orbit_spin(state, params):
    """(the spin [rad/s] the orbit k x p moves the COM by, its variance): the filter's
    psidot once known, else 0 (after a restart it is noise, which the orbit multiplies by
    r, far from O by millimetres)."""
    if state[_PSIDOT_VARIANCE] <= params[_SPIN_BOUND2]:
        return state[5], state[_PSIDOT_VARIANCE]
    return 0.0, 0.0


@jitable
def _predict_position(state, k: int, dt: float, drive_time: float, params):
    """Axis k (x or y) predicted over dt [s] (``_predict_axis``): the drift velocity acts
    for the drive time [s], the orbit for the rest, its spin's variance added."""
    spin, spin_variance = _orbit_spin(state, params)
    stuck = dt - drive_time
    orbit = -state[1] * spin if k == 0 else state[0] * spin  # omega k x p [m/s]
    lever = stuck * state[1 - k]
    return _predict_axis(state, k, dt, drive_time, stuck * orbit,
                         lever * lever * spin_variance, params[_DENSITY + k])


@jitable
def _predict_spin(state, dt: float, params):
    """psi predicted over dt [s] (``_predict_axis``): constant rate."""
    return _predict_axis(state, 2, dt, dt, 0.0, 0.0, params[_DENSITY + 2])


@jitable
def _restart(state, x: float, y: float, psi: float, frame_time: float, rejected: float,
             params) -> None:
    """Starts again from one frame's pose, the rates unknown (the start's variances)."""
    state[0], state[1], state[2] = x, y, psi
    state[3], state[4], state[5] = 0.0, 0.0, 0.0
    for k in range(3):
        state[COVARIANCE + 3 * k] = params[_START + k]
        state[COVARIANCE + 3 * k + 1] = 0.0
        state[COVARIANCE + 3 * k + 2] = params[_START + 3 + k]
    state[CLOCK], state[CLOCK + 1], state[CLOCK + 2] = frame_time, rejected, 0.0


@jitable
def _correct(state, k: int, predicted, innovation: float, s: float) -> None:
    """Axis k's mean and block corrected by a frame: ``predicted`` (``_predict_axis``'s),
    the innovation, its variance s."""
    p, v, a, b, c = predicted
    gain_p, gain_v = a / s, b / s  # the Kalman gain K = P H^T / s of the axis
    state[k], state[k + 3] = p + gain_p * innovation, v + gain_v * innovation
    state[COVARIANCE + 3 * k] = a - gain_p * a  # P - K s K^T
    state[COVARIANCE + 3 * k + 1] = b - gain_p * b
    state[COVARIANCE + 3 * k + 2] = c - gain_v * b


def update(state, now: float, command, driven: bool, drift_x: float, drift_y: float,
           drift_variance: float, frame_valid: float, frame_time: float, measured,
           params) -> None:
    """PoseFilter's update at ``now`` [s] (its class docstring), ``state`` overwritten.

    ``command`` is the motor command held since the last update, read when ``driven``
    (the filter has one; else the constant-velocity model). A drive it starts begins from
    the drift velocity (drift_x, drift_y) [m/s], each component of variance
    ``drift_variance`` [m^2/s^2] (PoseFilter's prior). The frame: valid (1) or not (0),
    its capture time [s] and ``measured`` (r [m], phi [rad], psi [rad])."""
    if driven and drive_gain.record(state, DRIVE, now, command, params[_SPIN_UP],
                                    params[_SPIN_DOWN]):
        state[3], state[4] = drift_x, drift_y
        for k in range(2):
            state[COVARIANCE + 3 * k + 1] = 0.0
            state[COVARIANCE + 3 * k + 2] = drift_variance
    last_time, rejected, in_a_row = state[CLOCK], state[CLOCK + 1], state[CLOCK + 2]
    if frame_valid < 0.5 or not frame_time > last_time:
        return
    r, phi, z_psi = measured[0], measured[1], measured[2]
    z_x, z_y = r * math.cos(phi), r * math.sin(phi)
    frame_drive = drive_gain.drive_time_at(state, DRIVE, frame_time) if driven else 0.0
    if math.isinf(last_time):
        _restart(state, z_x, z_y, z_psi, frame_time, rejected, params)
    else:
        dt = frame_time - last_time
        drive_time = (frame_drive - state[DRIVE + drive_gain.FRAME_DRIVE_TIME] if driven
                      else dt)
        x = _predict_position(state, 0, dt, drive_time, params)
        y = _predict_position(state, 1, dt, drive_time, params)
        psi = _predict_spin(state, dt, params)
        e_x, e_y, e_psi = z_x - x[0], z_y - y[0], wrap_to_pi(z_psi - psi[0])
        s_x, s_y, s_psi = (x[2] + params[_NOISE], y[2] + params[_NOISE + 1],
                           psi[2] + params[_NOISE + 2])
        if e_x * e_x / s_x + e_y * e_y / s_y + e_psi * e_psi / s_psi > params[_GATE]:
            if in_a_row + 1 >= params[_MAX_REJECTED]:
                _restart(state, z_x, z_y, psi[0] + e_psi, frame_time, rejected + 1, params)
            else:
                state[CLOCK + 1], state[CLOCK + 2] = rejected + 1, in_a_row + 1
                return
        else:
            _correct(state, 0, x, e_x, s_x)
            _correct(state, 1, y, e_y, s_y)
            _correct(state, 2, psi, e_psi, s_psi)
            state[CLOCK], state[CLOCK + 2] = frame_time, 0.0
    if driven:
        state[DRIVE + drive_gain.FRAME_DRIVE_TIME] = frame_drive


@jitable
def _elapsed(state, now: float, command, driven: bool, params):
    """(the time [s], the drive time [s]) from the last taken frame's capture to ``now``."""
    dt = now - state[CLOCK]
    if not driven:
        return dt, dt
    return dt, drive_gain.drive_time_since_frame(state, DRIVE, now, command,
                                                 params[_SPIN_UP], params[_SPIN_DOWN])


@jitable  # an entry point, and called by the compiled supervisor (control/)
def estimate(state, now: float, command, driven: bool, params, out) -> None:
    """PoseFilter's ``estimate`` at ``now`` [s] into ``out`` (7): the pose, the rates and
    valid (its class docstring), predicted from the last taken frame."""
    if math.isinf(state[CLOCK]):
        for k in range(7):
            out[k] = 0.0
        out[5] = math.nan
        return
    dt, tau = _elapsed(state, now, command, driven, params)
    x, y, psi, vx, vy, spin = state[0], state[1], state[2], state[3], state[4], state[5]
    stuck = dt - tau
    orbit = _orbit_spin(state, params)[0]
    x_now, y_now = x + tau * vx - stuck * orbit * y, y + tau * vy + stuck * orbit * x
    # Not known either while the gate rejects frames: the object moves where the model
    # does not follow (a slew's drag), while the rejecting filter holds psi_hat still.
    known = (state[CLOCK + 2] == 0.0 and state[_PSIDOT_VARIANCE] + params[_DENSITY + 2] * dt
             <= params[_SPIN_BOUND2])
    gain = drive_gain.mean_gain(command) if driven else 1.0
    orbit = spin if known else 0.0
    # The predicted position covariance is diagonal: its largest eigenvalue is the larger.
    variance = max(_predict_position(state, 0, dt, tau, params)[2],
                   _predict_position(state, 1, dt, tau, params)[2])
    out[0], out[1], out[2] = x_now, y_now, psi + dt * spin
    out[3] = gain * vx - (1.0 - gain) * orbit * y_now
    out[4] = gain * vy + (1.0 - gain) * orbit * x_now
    out[5] = spin if known else math.nan
    out[6] = 1.0 if variance <= params[_POSITION_BOUND2] else 0.0


def covariance(state, now: float, command, driven: bool, params, out) -> None:
    """The 6 x 6 covariance of (x, y, psi, vx, vy, psidot) predicted to ``now`` [s] into
    ``out`` (36, row-major; an infinite diagonal before the first frame)."""
    for k in range(36):
        out[k] = 0.0
    if math.isinf(state[CLOCK]):
        for k in range(6):
            out[7 * k] = math.inf
        return
    dt, tau = _elapsed(state, now, command, driven, params)
    for k in range(3):
        axis = (_predict_position(state, k, dt, tau, params) if k < 2
                else _predict_spin(state, dt, params))
        out[7 * k], out[7 * k + 21] = axis[2], axis[4]
        out[7 * k + 3], out[7 * k + 18] = axis[3], axis[3]
