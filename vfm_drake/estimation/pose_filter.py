"""PoseFilter: a Kalman filter over the object's planar pose and its rates, on the
controller side of either station, behind the pose estimator."""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from vfm_drake.estimation import drive_gain
from vfm_drake.estimation.pose_filter_params import PoseFilterParams, pose_filter_params
from vfm_drake.physics.angles import wrap_to_pi

__all__ = ["PoseFilter", "PoseFilterParams", "pose_filter_params", "process_noise",
           "transition"]

# Filter state: (x, y, psi, vx, vy, psidot), pose first, in frame O [m, m, rad, m/s, m/s,
# rad/s]; the measurement is the pose.
_N = 6
_POSE = slice(0, 3)
# The axes are independent (per-axis model, noises and start), so the covariance stays
# block-diagonal: axis k's 2 x 2 block of (pose k, rate k) is at these row-major slots,
# (P_k,k, P_k,k+3, P_k+3,k, P_k+3,k+3), and the filter runs on the three blocks.
_BLOCKS = tuple((7 * k, 7 * k + 3, 7 * k + 18, 7 * k + 21) for k in range(3))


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
    """A Kalman filter over (x, y, psi) of the COM in O and their rates, updated at the
    camera's frame rate from a pose estimator's outputs, knowing the commanded drive.

    .. pydrake_system::

        name: PoseFilter
        input_ports:
        - estimated_state
        - measurement_valid
        - measurement_time
        - motor_command (optional)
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
    - ``motor_command`` (3, optional): the station's (frequency_hz, duty_cycle,
      pulse_period_s), read at each update as the command held since the last one (the
      supervisor's, updated on the same clock).

    The model. psi turns at a constant rate (white angular acceleration). The COM moves
    by the contact's slip, which only the drive makes: over an interval it moves by
    tau v + (dt - tau) omega_hat k x p_hat, tau the drive time (drive_gain.py: the integral
    of the rotor's speed fraction through the duty pulses) and v the drift velocity while
    driven (white acceleration). While the drive is off the contact sticks and the COM only
    orbits O as the object turns about it (the second term, the spin and position
    estimates taken as a known input); a drive started after the motor was commanded off
    has a drift of its own (the shaft re-aimed), so v starts again unknown. Without the
    motor command tau = dt: the constant-velocity model.

    Each update (period 1 / ``frame_rate_hz``, offset 0) records the drive, then takes a
    frame it has not seen yet (valid, and captured after the last one it took): it predicts
    its state from the last frame's capture time to this one's, tests the innovation
    against the gate (psi's wrapped to (-pi, pi], so the filter's psi is unwrapped), and
    either corrects or counts a rejection. Frames are taken by capture time, so the
    camera's latency and the update's own sampling cost no lag. Without new frames (marker
    lost) it only predicts.

    Outputs, all predicted from the last taken frame to the context's time (zeros before
    the first frame); the pose and rates from the mean alone (cheap, since the steering
    evaluates them every command period):

    - ``estimate`` (7): ``pose``, ``rates`` and ``valid`` in one vector, computed once
      per time (the supervisor reads them all at every update, and its aim the pose at
      every steering period): what the three ports below slice.
    - ``pose`` (3): (x [m], y [m], psi [rad]) now, psi unwrapped.
    - ``rates`` (3): (vx [m/s], vy [m/s], psidot [rad/s]): the COM's velocity averaged
      over the current command's pulses (the drift v times its duty, the orbit the rest);
      psidot nan while its standard deviation exceeds ``spin_sigma_bound_rad_s`` or the
      last frame was rejected (zeros and nan before the first frame).
    - ``estimated_state`` (3): (r [m], phi [rad] in (-pi, pi], psi [rad] unwrapped), the
      pose in the estimator's layout.
    - ``valid`` (1): 1 once started and while the predicted position's largest standard
      deviation is within ``position_sigma_bound_m``, else 0.
    - ``covariance`` (36): the 6 x 6 covariance of (x, y, psi, vx, vy, psidot) now,
      row-major (infinite diagonal before the first frame).
    - ``rejected_frames`` (1): frames rejected by the gate so far.
    """

    def __init__(self, params: PoseFilterParams, frame_rate_hz: float, drift_speed=None):
        LeafSystem.__init__(self)
        self._params = params
        self._drift_speed = drift_speed
        self._densities = np.array([params.acceleration_density_m2_s3,
                                    params.acceleration_density_m2_s3,
                                    params.angular_acceleration_density_rad2_s3])
        self._measurement_noise = (params.position_sigma_m ** 2, params.position_sigma_m ** 2,
                                   params.orientation_sigma_rad ** 2)
        self._initial_covariance = np.diag(np.square(
            [params.position_sigma_m, params.position_sigma_m, params.orientation_sigma_rad,
             params.initial_speed_sigma_m_s, params.initial_speed_sigma_m_s,
             params.initial_spin_sigma_rad_s]))
        self._lag = (params.spin_up_time_constant_s, params.spin_down_time_constant_s)
        self._measured_port = self.DeclareVectorInputPort("estimated_state", 3)
        self._valid_in_port = self.DeclareVectorInputPort("measurement_valid", 1)
        self._time_in_port = self.DeclareVectorInputPort("measurement_time", 1)
        self._motor_port = self.DeclareVectorInputPort("motor_command", 3)
        self._shaft_port = self.DeclareVectorInputPort("steering_angle_measured", 1)
        self._mean_index = self.DeclareDiscreteState(BasicVector(np.zeros(_N)))
        self._covariance_index = self.DeclareDiscreteState(BasicVector(np.zeros(_N * _N)))
        # (capture time of the last taken frame [s], rejected in all, rejected in a row).
        self._clock_index = self.DeclareDiscreteState(BasicVector([-math.inf, 0.0, 0.0]))
        self._drive_index = self.DeclareDiscreteState(BasicVector(
            np.zeros(drive_gain.RECORD_SIZE)))
        self.DeclarePeriodicDiscreteUpdateEvent(1.0 / frame_rate_hz, 0.0, self._update)
        depends = {self.time_ticket(), self.all_state_ticket(), self._motor_port.ticket()}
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
            prerequisites_of_calc={self.discrete_state_ticket(self._clock_index)})

    @property
    def params(self) -> PoseFilterParams:
        return self._params

    def _update(self, context, discrete_state):
        drive = self._record_drive(context, discrete_state)
        frame_time = self._time_in_port.Eval(context)[0]
        last_time, rejected, in_a_row = context.get_discrete_state(self._clock_index).value()
        if self._valid_in_port.Eval(context)[0] < 0.5 or not frame_time > last_time:
            return
        r, phi, psi = self._measured_port.Eval(context)
        z = (r * math.cos(phi), r * math.sin(phi), psi)
        frame_drive = None if drive is None else drive_gain.drive_time_at(drive, frame_time)
        if math.isinf(last_time):
            self._restart(discrete_state, z, frame_time, rejected, frame_drive)
            return
        drive_time = (frame_time - last_time if drive is None
                      else frame_drive - drive[drive_gain.FRAME_DRIVE_TIME])
        axes = self._predict(discrete_state, frame_time - last_time, drive_time)
        innovation = [z[k] - axes[k][0] for k in range(3)]
        innovation[2] = wrap_to_pi(innovation[2])
        s = [a + noise for (_, _, a, _, _), noise in zip(axes, self._measurement_noise)]
        if sum(e * e / s_k for e, s_k in zip(innovation, s)) > self._params.gate_chi2:
            if in_a_row + 1 >= self._params.max_rejected_frames:
                self._restart(discrete_state, (z[0], z[1], axes[2][0] + innovation[2]),
                              frame_time, rejected + 1, frame_drive)
            else:
                discrete_state.set_value(self._clock_index,
                                         [last_time, rejected + 1, in_a_row + 1])
            return
        mean, covariance = [0.0] * _N, [0.0] * (_N * _N)
        for k, ((p, v, a, b, c), e, s_k) in enumerate(zip(axes, innovation, s)):
            gain_p, gain_v = a / s_k, b / s_k  # the Kalman gain K = P H^T / s of the axis
            mean[k], mean[k + 3] = p + gain_p * e, v + gain_v * e
            pp, pv, vp, vv = _BLOCKS[k]
            covariance[pp] = a - gain_p * a  # P - K s K^T
            covariance[pv] = covariance[vp] = b - gain_p * b
            covariance[vv] = c - gain_v * b
        discrete_state.set_value(self._mean_index, mean)
        discrete_state.set_value(self._covariance_index, covariance)
        discrete_state.set_value(self._clock_index, [frame_time, rejected, 0.0])
        self._set_frame_drive_time(discrete_state, frame_drive)

    def _record_drive(self, context, discrete_state):
        """Advances the drive's record (drive_gain.record) under the command read now, the
        one held since the last update; on a drive started after the motor was off, the
        drift velocity starts again unknown. Returns the record, or None without a motor
        command."""
        if not self._motor_port.HasValue(context):
            return None
        command = self._motor_port.Eval(context).tolist()
        drive, started = drive_gain.record(
            context.get_discrete_state(self._drive_index).value().tolist(),
            context.get_time(), command, *self._lag)
        if started:
            self._start_drift(context, discrete_state, command[0])
        discrete_state.set_value(self._drive_index, drive)
        return drive

    def _set_frame_drive_time(self, discrete_state, frame_drive):
        if frame_drive is not None:
            discrete_state.get_mutable_vector(self._drive_index).SetAtIndex(
                drive_gain.FRAME_DRIVE_TIME, frame_drive)

    def _start_drift(self, context, discrete_state, frequency_hz):
        """The drift velocity (vx, vy) of a drive just started: with a drift-speed model and
        the shaft's angle, the model's speed at r_hat along the shaft, each component's
        sigma drift_prior_fraction of it; else unknown (mean 0, the initial variance)."""
        mean = discrete_state.get_mutable_vector(self._mean_index)
        covariance = discrete_state.get_mutable_vector(self._covariance_index)
        drift, sigma = (0.0, 0.0), self._params.initial_speed_sigma_m_s
        if self._drift_speed is not None and self._shaft_port.HasValue(context):
            shaft = self._shaft_port.Eval(context)[0]
            speed = self._drift_speed(frequency_hz,
                                      math.hypot(mean.GetAtIndex(0), mean.GetAtIndex(1)))
            drift = (speed * math.cos(shaft), speed * math.sin(shaft))
            # At least 1 mm/s: the drift of a vibration just above the slip threshold.
            sigma = max(self._params.drift_prior_fraction * abs(speed), 0.001)
        for k in range(2):
            pp, pv, vp, vv = _BLOCKS[k]
            mean.SetAtIndex(k + 3, drift[k])
            covariance.SetAtIndex(pv, 0.0)
            covariance.SetAtIndex(vp, 0.0)
            covariance.SetAtIndex(vv, sigma ** 2)

    def _restart(self, discrete_state, pose, frame_time, rejected, frame_drive):
        """Starts again from one frame's pose (x, y, psi), the rates unknown."""
        discrete_state.set_value(self._mean_index, [*pose, 0.0, 0.0, 0.0])
        discrete_state.set_value(self._covariance_index, self._initial_covariance.ravel())
        discrete_state.set_value(self._clock_index, [frame_time, rejected, 0.0])
        self._set_frame_drive_time(discrete_state, frame_drive)

    def _predict(self, state, dt, drive_time):
        """Each axis k of (x, y, psi) predicted over dt [s] from ``state`` (a context's or
        an update's discrete state), the drive time ``drive_time`` [s] of it (x and y):
        (position, rate, P_kk, P_k,k+3, P_k+3,k+3), the step F P F^T + Q of its 2 x 2 block
        (for x and y F's coupling is the drive time, the white acceleration's Q that of the
        whole dt, and the orbit's input adds its spin variance)."""
        mean = state.get_vector(self._mean_index).value().tolist()
        covariance = state.get_vector(self._covariance_index).value().tolist()
        stuck = dt - drive_time
        # The orbit's psidot only once known: after a restart it is noise, which the orbit
        # multiplies by r, far from O by millimetres.
        known = covariance[_N * _N - 1] <= self._params.spin_sigma_bound_rad_s ** 2
        spin, spin_variance = (mean[5], covariance[_N * _N - 1]) if known else (0.0, 0.0)
        orbit = (-mean[1] * spin, mean[0] * spin)  # omega k x p [m/s]
        axes = []
        for k, q in enumerate(self._densities.tolist()):
            pp, pv, _, vv = _BLOCKS[k]
            a, b, c = covariance[pp], covariance[pv], covariance[vv]
            if k == 2:
                axes.append((mean[k] + dt * mean[k + 3], mean[k + 3],
                             a + dt * (2.0 * b + dt * c) + q * dt ** 3 / 3.0,
                             b + dt * c + q * dt ** 2 / 2.0, c + q * dt))
                continue
            tau, lever = drive_time, stuck * mean[1 - k]
            axes.append((mean[k] + tau * mean[k + 3] + stuck * orbit[k], mean[k + 3],
                         a + tau * (2.0 * b + tau * c) + q * dt ** 3 / 3.0
                         + lever * lever * spin_variance,
                         b + tau * c + q * dt ** 2 / 2.0, c + q * dt))
        return axes

    def _elapsed(self, context):
        """(the time [s], the drive time [s]) from the last taken frame's capture to the
        context's, or None before the first frame."""
        last_time = context.get_discrete_state(self._clock_index).GetAtIndex(0)
        if math.isinf(last_time):
            return None
        dt = context.get_time() - last_time
        if not self._motor_port.HasValue(context):
            return dt, dt
        drive = context.get_discrete_state(self._drive_index).value()
        return dt, drive_gain.drive_time_since_frame(
            drive, context.get_time(), self._motor_port.Eval(context).tolist(), *self._lag)

    def _mean_now(self, context, elapsed):
        """The mean predicted to the context's time (the model's step alone, no
        covariance) over ``elapsed`` (``_elapsed``'s), or None before the first frame."""
        if elapsed is None:
            return None
        dt, tau = elapsed
        x, y, psi, vx, vy, spin = context.get_discrete_state(self._mean_index).value()
        known = (context.get_discrete_state(self._covariance_index).GetAtIndex(_N * _N - 1)
                 <= self._params.spin_sigma_bound_rad_s ** 2)
        orbit = spin if known else 0.0
        stuck = dt - tau
        return [x + tau * vx - stuck * orbit * y, y + tau * vy + stuck * orbit * x,
                psi + dt * spin, vx, vy, spin]

    def _calc_estimate(self, context, output):
        elapsed = self._elapsed(context)
        mean = self._mean_now(context, elapsed)
        if mean is None:
            output.SetFromVector([0.0, 0.0, 0.0, 0.0, 0.0, math.nan, 0.0])
            return
        dt = elapsed[0]
        covariance = context.get_discrete_state(self._covariance_index)
        spin_variance = covariance.GetAtIndex(_N * _N - 1) + self._densities[2] * dt
        # Not known either while the gate rejects frames: the object moves where the model
        # does not follow (a slew's drag), while the rejecting filter holds psi_hat still.
        tracking = context.get_discrete_state(self._clock_index).GetAtIndex(2) == 0.0
        known = tracking and spin_variance <= self._params.spin_sigma_bound_rad_s ** 2
        driven = (drive_gain.mean_gain(self._motor_port.Eval(context))
                  if self._motor_port.HasValue(context) else 1.0)
        x, y, psi, vx, vy, spin = mean
        orbit = spin if known else 0.0
        # The predicted 2 x 2 position covariance (block-diagonal: no xy term) and its
        # largest eigenvalue.
        axes = self._predict(context.get_discrete_state(), *elapsed)
        valid = max(axes[0][2], axes[1][2]) <= self._params.position_sigma_bound_m ** 2
        output.SetFromVector([x, y, psi,
                              driven * vx - (1.0 - driven) * orbit * y,
                              driven * vy + (1.0 - driven) * orbit * x,
                              spin if known else math.nan, 1.0 if valid else 0.0])

    def _estimate_slice(self, start: int, size: int):
        def calc(context, output):
            output.SetFromVector(self._estimate_port.Eval(context)[start:start + size])
        return calc

    def _calc_estimated_state(self, context, output):
        mean = self._mean_now(context, self._elapsed(context))
        x, y, psi = (0.0, 0.0, 0.0) if mean is None else mean[_POSE]
        output.SetFromVector([math.hypot(x, y), math.atan2(y, x), psi])

    def _calc_covariance(self, context, output):
        elapsed = self._elapsed(context)
        if elapsed is None:
            output.SetFromVector(np.diag(np.full(_N, math.inf)).ravel())
            return
        covariance = [0.0] * (_N * _N)
        for (pp, pv, vp, vv), (_, _, a, b, c) in zip(
                _BLOCKS, self._predict(context.get_discrete_state(), *elapsed)):
            covariance[pp], covariance[pv], covariance[vp], covariance[vv] = a, b, b, c
        output.SetFromVector(covariance)

    def _calc_rejected(self, context, output):
        output.SetAtIndex(0, context.get_discrete_state(self._clock_index).GetAtIndex(1))
