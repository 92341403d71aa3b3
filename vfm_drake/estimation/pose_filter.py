"""PoseFilter: a Kalman filter over the object's planar pose and its rates, on the
controller side of either station, behind the pose estimator."""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from vfm_drake.physics.angles import wrap_to_pi

# Filter state: (x, y, psi, vx, vy, psidot), pose first, in frame O [m, m, rad, m/s, m/s,
# rad/s]; the measurement is the pose.
_N = 6
# The discrete state's layout: the mean, the covariance (row-major) from _COVARIANCE, the
# clock from _CLOCK.
_COVARIANCE = _N
_CLOCK = _N + _N * _N
# The axes are independent (per-axis model, noises and start), so the covariance stays
# block-diagonal: axis k's 2 x 2 block of (pose k, rate k) is at these slots of the state,
# (P_k,k, P_k,k+3, P_k+3,k, P_k+3,k+3), and the filter runs on the three blocks.
_BLOCKS = tuple(tuple(_COVARIANCE + 7 * k + offset for offset in (0, 3, 18, 21))
                for k in range(3))


@dc.dataclass
class PoseFilterParams:
    """Noise model, gate and validity bound of PoseFilter (SI units; angles in rad).

    - ``position_sigma_m``, ``orientation_sigma_rad``: standard deviation of one frame's
      error on the COM's x and y in O and on psi; the scenario's
      ``camera.pose_noise`` (0.56 mm, 0.47 deg: the rendered estimator's measured error
      with the default image degradation; see ``pose_filter_params``).
    - ``acceleration_density_m2_s3``, ``angular_acceleration_density_rad2_s3``: spectral
      densities q of the white acceleration that drives the constant-velocity model, per
      axis. Each balances the filter's steady bias under the manoeuvre the controller
      steers from, the cyclic motion, against its noise: for a constant acceleration A
      and a frame noise sigma at frame period T the continuous-time filter's bias
      A sqrt(sigma^2 T / q) equals its noise (sqrt(2) q^(1/4) (sigma^2 T)^(3/4))^(1/2)
      at q = (A^2 / sqrt(2))^(4/5) (sigma^2 T)^(1/5). The COM on the circle of r_c = 11 mm
      at 40 deg/s has A = r_c psidot^2 = 5 mm/s^2: 3.5e-6 m^2/s^3 at 60 Hz; the spin
      changes by about 0.15 rad/s^2 while rotating (in 2-3 s it goes from 40 to 55 deg/s):
      2e-3 rad^2/s^3.
    - ``initial_speed_sigma_m_s``, ``initial_spin_sigma_rad_s``: the rates' standard
      deviation when the filter starts from one frame: the fastest drift of a translation
      (tens of mm/s at 240 Hz) and the rotation's spin (up to about 90 deg/s).
    - ``gate_chi2``: a frame whose innovation has a squared Mahalanobis distance above
      this is rejected as an outlier; 16.27 is the chi-square quantile of 3 degrees of
      freedom at 99.9 %, so one good frame in a thousand is lost.
    - ``max_rejected_frames``: after this many consecutive rejections the object has
      really moved where the model did not follow (a kick, a slew's drag), and the filter
      restarts from the frame; 6 frames at 60 Hz is the kick's 0.1 s.
    - ``position_sigma_bound_m``: the output is invalid once the largest standard
      deviation of the predicted COM position exceeds this: the paper's eps_r of 1 mm,
      beyond which the estimate cannot tell a reached position from a missed one.
    - ``spin_sigma_bound_rad_s``: psidot is reported unknown (nan) while its standard
      deviation exceeds this (after a start or a restart: 5.3 deg/s after 6 frames, 2.2
      after 12, 1.2 in the steady state at the defaults); the controller sets it to half
      its settle rate, so that a still object is told from a turning one at two sigma.
    """

    position_sigma_m: float = 0.00056
    orientation_sigma_rad: float = math.radians(0.47)
    acceleration_density_m2_s3: float = 3.5e-6
    angular_acceleration_density_rad2_s3: float = 2.0e-3
    initial_speed_sigma_m_s: float = 0.03
    initial_spin_sigma_rad_s: float = 1.5
    gate_chi2: float = 16.27
    max_rejected_frames: int = 6
    position_sigma_bound_m: float = 0.001
    spin_sigma_bound_rad_s: float = math.radians(2.5)


def pose_filter_params(camera_params, **changes) -> PoseFilterParams:
    """PoseFilterParams with the measurement noise of a scenario's ``camera`` (its
    ``pose_noise`` sigmas), then the fields given in ``changes``."""
    noise = camera_params.pose_noise
    fields = dict(position_sigma_m=noise.position_sigma_m,
                  orientation_sigma_rad=math.radians(noise.orientation_sigma_deg))
    fields.update(changes)
    return PoseFilterParams(**fields)


def transition(dt: float) -> np.ndarray:
    """The constant-velocity model's 6 x 6 state transition over dt [s]."""
    f = np.eye(_N)
    f[0:3, 3:6] = dt * np.eye(3)
    return f


def process_noise(dt: float, densities: np.ndarray) -> np.ndarray:
    """The 6 x 6 covariance a white acceleration of spectral densities ``densities``
    (3: x, y, psi) adds over dt [s] (the continuous white-noise acceleration model)."""
    d = np.diag(densities)
    return np.block([[dt ** 3 / 3.0 * d, dt ** 2 / 2.0 * d], [dt ** 2 / 2.0 * d, dt * d]])


class PoseFilter(LeafSystem):
    """A constant-velocity Kalman filter over (x, y, psi) of the COM in O and their rates,
    updated at the camera's frame rate from a pose estimator's outputs.

    .. pydrake_system::

        name: PoseFilter
        input_ports:
        - estimated_state
        - measurement_valid
        - measurement_time
        output_ports:
        - estimate
        - pose
        - rates
        - estimated_state
        - valid
        - covariance
        - rejected_frames

    Inputs, from a pose estimator (vfm_drake.estimation.sampled_pose_estimator):

    - ``estimated_state`` (3): (r [m], phi [rad], psi [rad]) of the latest valid frame.
    - ``measurement_valid`` (1): 1 when the latest released frame gave an estimate.
    - ``measurement_time`` (1): that frame's capture time [s].

    Each update (period 1 / ``frame_rate_hz``, offset 0) takes a frame it has not seen
    yet (valid, and captured after the last one it took): it predicts its state from the
    last frame's capture time to this one's, tests the innovation against the gate
    (psi's wrapped to (-pi, pi], so the filter's psi is unwrapped), and either corrects or
    counts a rejection. Frames are taken by capture time, so the camera's latency and the
    update's own sampling cost no lag. Without new frames (marker lost) it only predicts.

    Outputs, all predicted from the last taken frame to the context's time (zeros before
    the first frame); the pose and rates from the mean alone (x + v dt: cheap, since the
    steering evaluates them every command period):

    - ``estimate`` (7): ``pose``, ``rates`` and ``valid`` in one vector, computed once
      per time (the supervisor reads them all at every update, and its aim the pose at
      every steering period): what the three ports below slice.
    - ``pose`` (3): (x [m], y [m], psi [rad]) now, psi unwrapped.
    - ``rates`` (3): (vx [m/s], vy [m/s], psidot [rad/s]); psidot nan while its standard
      deviation exceeds ``spin_sigma_bound_rad_s`` (zeros and nan before the first frame).
    - ``estimated_state`` (3): (r [m], phi [rad] in (-pi, pi], psi [rad] unwrapped), the
      pose in the estimator's layout.
    - ``valid`` (1): 1 once started and while the predicted position's largest standard
      deviation is within ``position_sigma_bound_m``, else 0.
    - ``covariance`` (36): the 6 x 6 covariance of (x, y, psi, vx, vy, psidot) now,
      row-major (infinite diagonal before the first frame).
    - ``rejected_frames`` (1): frames rejected by the gate so far.
    """

    def __init__(self, params: PoseFilterParams, frame_rate_hz: float):
        LeafSystem.__init__(self)
        self._params = params
        self._densities = (params.acceleration_density_m2_s3,
                           params.acceleration_density_m2_s3,
                           params.angular_acceleration_density_rad2_s3)
        self._measurement_noise = (params.position_sigma_m ** 2, params.position_sigma_m ** 2,
                                   params.orientation_sigma_rad ** 2)
        self._initial_covariance = tuple(np.diag(np.square(
            [params.position_sigma_m, params.position_sigma_m, params.orientation_sigma_rad,
             params.initial_speed_sigma_m_s, params.initial_speed_sigma_m_s,
             params.initial_spin_sigma_rad_s])).ravel().tolist())
        self._measured_port = self.DeclareVectorInputPort("estimated_state", 3)
        self._valid_in_port = self.DeclareVectorInputPort("measurement_valid", 1)
        self._time_in_port = self.DeclareVectorInputPort("measurement_time", 1)
        # One discrete state vector, read and written once per update: the mean (6), the
        # covariance (36, row-major) from _COVARIANCE, and from _CLOCK the capture time of
        # the last taken frame [s], the frames rejected in all and in a row.
        self._state_index = self.DeclareDiscreteState(BasicVector(
            [0.0] * (_N + _N * _N) + [-math.inf, 0.0, 0.0]))
        self.DeclarePeriodicDiscreteUpdateEvent(1.0 / frame_rate_hz, 0.0, self._update)
        depends = {self.time_ticket(), self.all_state_ticket()}
        self._estimate_port = self.DeclareVectorOutputPort(
            "estimate", 7, self._calc_estimate, prerequisites_of_calc=depends)
        for name, start, size in (("pose", 0, 3), ("rates", 3, 3), ("valid", 6, 1)):
            self.DeclareVectorOutputPort(name, size, self._estimate_slice(start, size),
                                         prerequisites_of_calc=depends)
        self._estimated_state_port = self.DeclareVectorOutputPort(
            "estimated_state", 3, self._calc_estimated_state, prerequisites_of_calc=depends)
        self._covariance_port = self.DeclareVectorOutputPort(
            "covariance", _N * _N, self._calc_covariance, prerequisites_of_calc=depends)
        self._rejected_port = self.DeclareVectorOutputPort(
            "rejected_frames", 1, self._calc_rejected,
            prerequisites_of_calc={self.discrete_state_ticket(self._state_index)})

    @property
    def params(self) -> PoseFilterParams:
        return self._params

    def _update(self, context, discrete_state):
        frame_time = float(self._time_in_port.Eval(context)[0])
        state = context.get_discrete_state(self._state_index).value().tolist()
        last_time, rejected, in_a_row = state[_CLOCK:]
        if self._valid_in_port.Eval(context)[0] < 0.5 or not frame_time > last_time:
            return
        r, phi, psi = self._measured_port.Eval(context).tolist()
        z = (r * math.cos(phi), r * math.sin(phi), psi)
        if math.isinf(last_time):
            self._restart(discrete_state, z, frame_time, rejected)
            return
        axes = self._predict(state, frame_time - last_time)
        innovation = [z[k] - axes[k][0] for k in range(3)]
        innovation[2] = wrap_to_pi(innovation[2])
        s = [a + noise for (_, _, a, _, _), noise in zip(axes, self._measurement_noise)]
        if sum(e * e / s_k for e, s_k in zip(innovation, s)) > self._params.gate_chi2:
            if in_a_row + 1 >= self._params.max_rejected_frames:
                self._restart(discrete_state, (z[0], z[1], axes[2][0] + innovation[2]),
                              frame_time, rejected + 1)
            else:
                discrete_state.get_mutable_value(self._state_index)[_CLOCK:] = [
                    last_time, rejected + 1, in_a_row + 1]
            return
        state = [0.0] * (_N + _N * _N) + [frame_time, rejected, 0.0]
        for k, ((p, v, a, b, c), e, s_k) in enumerate(zip(axes, innovation, s)):
            gain_p, gain_v = a / s_k, b / s_k  # the Kalman gain K = P H^T / s of the axis
            state[k], state[k + 3] = p + gain_p * e, v + gain_v * e
            pp, pv, vp, vv = _BLOCKS[k]
            state[pp] = a - gain_p * a  # P - K s K^T
            state[pv] = state[vp] = b - gain_p * b
            state[vv] = c - gain_v * b
        discrete_state.set_value(self._state_index, state)

    def _restart(self, discrete_state, pose, frame_time, rejected):
        """Starts again from one frame's pose (x, y, psi), the rates unknown."""
        discrete_state.set_value(self._state_index, [*pose, 0.0, 0.0, 0.0,
                                                     *self._initial_covariance,
                                                     frame_time, rejected, 0.0])

    def _predict(self, state: list, dt: float) -> list:
        """Each axis k of (x, y, psi) predicted from ``state`` (the discrete state's list)
        over dt [s]: (position, rate, P_kk, P_k,k+3, P_k+3,k+3), the constant-velocity
        step F P F^T + Q of its 2 x 2 block."""
        axes = []
        for k, q in enumerate(self._densities):
            pp, pv, _, vv = _BLOCKS[k]
            a, b, c = state[pp], state[pv], state[vv]
            axes.append((state[k] + dt * state[k + 3], state[k + 3],
                         a + dt * (2.0 * b + dt * c) + q * dt ** 3 / 3.0,
                         b + dt * c + q * dt ** 2 / 2.0, c + q * dt))
        return axes

    def _now(self, context):
        """(dt [s] since the last taken frame, the discrete state as a list, the mean
        predicted to the context's time: the constant-velocity step alone, no
        covariance), or None before the first frame."""
        state = context.get_discrete_state(self._state_index).value().tolist()
        if math.isinf(state[_CLOCK]):
            return None
        dt = context.get_time() - state[_CLOCK]
        x, y, psi, vx, vy, spin = state[:_N]
        return dt, state, [x + dt * vx, y + dt * vy, psi + dt * spin, vx, vy, spin]

    def _calc_estimate(self, context, output):
        now = self._now(context)
        if now is None:
            output.SetFromVector([0.0, 0.0, 0.0, 0.0, 0.0, math.nan, 0.0])
            return
        dt, state, mean = now
        c = state[_COVARIANCE:_CLOCK]
        known = c[_N * _N - 1] + self._densities[2] * dt <= self._params.spin_sigma_bound_rad_s ** 2
        # The predicted 2 x 2 position covariance and its largest eigenvalue.
        grown = self._densities[0] * dt ** 3 / 3.0
        xx = c[0] + dt * (c[3] + c[18]) + dt * dt * c[21] + grown
        xy = c[1] + dt * (c[4] + c[19]) + dt * dt * c[22]
        yy = c[7] + dt * (c[10] + c[25]) + dt * dt * c[28] + grown
        largest = 0.5 * (xx + yy) + math.hypot(0.5 * (xx - yy), xy)
        valid = largest <= self._params.position_sigma_bound_m ** 2
        output.SetFromVector([*mean[:5], mean[5] if known else math.nan, 1.0 if valid else 0.0])

    def _estimate_slice(self, start: int, size: int):
        def calc(context, output):
            output.SetFromVector(self._estimate_port.Eval(context)[start:start + size])
        return calc

    def _calc_estimated_state(self, context, output):
        now = self._now(context)
        x, y, psi = (0.0, 0.0, 0.0) if now is None else now[2][:3]
        output.SetFromVector([math.hypot(x, y), math.atan2(y, x), psi])

    def _calc_covariance(self, context, output):
        now = self._now(context)
        if now is None:
            output.SetFromVector(np.diag(np.full(_N, math.inf)).ravel())
            return
        dt, state, _ = now
        covariance = [0.0] * (_N * _N)
        for (pp, pv, vp, vv), (_, _, a, b, c) in zip(_BLOCKS, self._predict(state, dt)):
            covariance[pp - _COVARIANCE], covariance[pv - _COVARIANCE] = a, b
            covariance[vp - _COVARIANCE], covariance[vv - _COVARIANCE] = b, c
        output.SetFromVector(covariance)

    def _calc_rejected(self, context, output):
        output.SetAtIndex(0, context.get_discrete_state(self._state_index).GetAtIndex(
            _CLOCK + 1))
