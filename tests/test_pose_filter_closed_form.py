"""PoseFilter's per-axis closed form against the textbook 6 x 6 Kalman filter it replaces
(the matrix form below: F P F^T + Q, the gain by solving with S, P - K S K^T): the same
frames, among them outliers the gate rejects, a jump it restarts on, a marker loss and
psi's wraps, must give the same mean, covariance and outputs to rounding."""

import math

import numpy as np
from pydrake.systems.analysis import Simulator

from vfm_drake.estimation.pose_filter import PoseFilter, PoseFilterParams, process_noise, transition

RATE_HZ = 60.0
PARAMS = PoseFilterParams()
SIGMAS = np.array([PARAMS.position_sigma_m, PARAMS.position_sigma_m,
                   PARAMS.orientation_sigma_rad])
FRAMES = 900  # 15 s
OUTLIERS = {200: (0.004, 0.0, 0.0), 201: (0.0, 0.0, 0.2)}  # each rejected, then taken again
JUMP = 500  # from here on the object is 5 mm further along x: rejected, then a restart
HIDDEN = range(650, 700)  # no frame for 0.8 s


def wrap(angle):
    return math.atan2(math.sin(angle), math.cos(angle))


def frames(seed=3):
    """(frame index, capture time [s], (r, phi, psi)) of every frame given: the COM on a
    12 mm circle at 40 deg/s turning at 90 deg/s (psi wraps), with the pose-noise errors."""
    rng = np.random.default_rng(seed)
    for k in range(FRAMES):
        if k in HIDDEN:
            continue
        t = k / RATE_HZ
        x, y, psi = (np.array([0.012 * math.cos(0.7 * t), 0.012 * math.sin(0.7 * t),
                               math.radians(90.0) * t])
                     + SIGMAS * rng.standard_normal(3) + np.asarray(OUTLIERS.get(k, 0.0)))
        x += 0.005 if k >= JUMP else 0.0
        yield k, t, (math.hypot(x, y), math.atan2(y, x), wrap(psi))


class MatrixFilter:
    """The reference: the constant-velocity Kalman filter over (x, y, psi, vx, vy, psidot)
    in 6 x 6 matrices, with PoseFilter's gate and restart rules."""

    def __init__(self, params: PoseFilterParams):
        self.p = params
        self.densities = np.array([params.acceleration_density_m2_s3] * 2
                                  + [params.angular_acceleration_density_rad2_s3])
        self.r = np.diag(SIGMAS ** 2)
        self.initial = np.diag(np.square([*SIGMAS, params.initial_speed_sigma_m_s,
                                          params.initial_speed_sigma_m_s,
                                          params.initial_spin_sigma_rad_s]))
        self.last, self.in_a_row, self.rejected, self.restarts = -math.inf, 0, 0, -1

    def restart(self, pose, t):
        self.restarts += 1  # the first frame's start is none
        self.mean, self.cov, self.last, self.in_a_row = (
            np.concatenate([pose, np.zeros(3)]), self.initial.copy(), t, 0)

    def predict(self, dt):
        f = transition(dt)
        return f @ self.mean, f @ self.cov @ f.T + process_noise(dt, self.densities)

    def take(self, t, r, phi, psi):
        z = np.array([r * math.cos(phi), r * math.sin(phi), psi])
        if math.isinf(self.last):
            self.restart(z, t)
            return
        mean, cov = self.predict(t - self.last)
        innovation = z - mean[:3]
        innovation[2] = wrap(innovation[2])
        s = cov[:3, :3] + self.r
        if innovation @ np.linalg.solve(s, innovation) > self.p.gate_chi2:
            self.rejected += 1
            self.in_a_row += 1
            if self.in_a_row >= self.p.max_rejected_frames:
                self.restart(np.append(z[:2], mean[2] + innovation[2]), t)
            return
        gain = np.linalg.solve(s, cov[:3, :]).T
        self.mean, self.cov = mean + gain @ innovation, cov - gain @ s @ gain.T
        self.cov = 0.5 * (self.cov + self.cov.T)
        self.last, self.in_a_row = t, 0


def test_closed_form_matches_the_matrix_filter():
    system = PoseFilter(PARAMS, RATE_HZ)
    simulator = Simulator(system)
    context = simulator.get_mutable_context()
    reference = MatrixFilter(PARAMS)
    ports = {name: system.GetInputPort(name)
             for name in ("estimated_state", "measurement_valid", "measurement_time")}
    ports["measurement_valid"].FixValue(context, [1.0])
    out = {name: system.GetOutputPort(name)
           for name in ("pose", "rates", "valid", "covariance", "rejected_frames")}
    for k, t, measured in frames():
        ports["estimated_state"].FixValue(context, list(measured))
        ports["measurement_time"].FixValue(context, [t])
        simulator.AdvanceTo(t + 0.5 / RATE_HZ)  # the update at t takes the frame
        reference.take(t, *measured)
        mean, cov = reference.predict(context.get_time() - reference.last)
        np.testing.assert_allclose(out["pose"].Eval(context), mean[:3], rtol=1e-12, atol=1e-15)
        rates = out["rates"].Eval(context)
        np.testing.assert_allclose(rates[:2], mean[3:5], rtol=1e-12, atol=1e-15)
        spin_known = (cov[5, 5] <= PARAMS.spin_sigma_bound_rad_s ** 2
                      and reference.in_a_row == 0)  # unknown while rejecting frames
        assert math.isnan(rates[2]) != spin_known
        np.testing.assert_allclose(out["covariance"].Eval(context).reshape(6, 6), cov,
                                   rtol=1e-12, atol=1e-24)
        assert out["valid"].Eval(context)[0] == (
            np.linalg.eigvalsh(cov[:2, :2])[-1] <= PARAMS.position_sigma_bound_m ** 2)
        assert out["rejected_frames"].Eval(context)[0] == reference.rejected
    # The sequence went through what it is meant to: both outliers and the jump's
    # rejections counted, the restart at the jump, the spin known again after it.
    assert reference.rejected >= len(OUTLIERS) + PARAMS.max_rejected_frames
    assert reference.restarts >= 1
    assert not math.isnan(out["rates"].Eval(context)[2])
