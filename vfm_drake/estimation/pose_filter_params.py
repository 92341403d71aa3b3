"""PoseFilterParams: PoseFilter's noise model, gate, validity bounds and the rotor lag
of its drive model (estimation/pose_filter.py), with each default's source."""

from __future__ import annotations

import dataclasses as dc
import math

from vfm_drake.config.schema import ErmParams, PoseNoiseParams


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
    - ``spin_up_time_constant_s``, ``spin_down_time_constant_s``: the ERM rotor's lag
      (the scenario's ``erm``), for the drive gain (drive_gain.py) when the filter is given
      the motor command.
    - ``drift_prior_fraction``: with a drift-speed model, a drive started after the motor
      was off begins from the model's drift along the measured shaft, with this fraction
      of its speed as the standard deviation of each component: the averaged law's drift
      against the cycle model's, within 10-20 % (docs/controller.md, "r_c from the drift
      field"), with room for the hardware's.
    - ``spin_sigma_bound_rad_s``: psidot is reported unknown (nan) while its standard
      deviation exceeds this (after a start or a restart: 5.3 deg/s after 6 frames, 2.2
      after 12, 1.2 in the steady state at the defaults); the controller sets it to half
      its settle rate, so that a still object is told from a turning one at two sigma.
    """

    position_sigma_m: float = PoseNoiseParams.position_sigma_m
    orientation_sigma_rad: float = math.radians(PoseNoiseParams.orientation_sigma_deg)
    acceleration_density_m2_s3: float = 3.5e-6
    angular_acceleration_density_rad2_s3: float = 2.0e-3
    initial_speed_sigma_m_s: float = 0.03
    initial_spin_sigma_rad_s: float = 1.5
    gate_chi2: float = 16.27
    max_rejected_frames: int = 6
    position_sigma_bound_m: float = 0.001
    spin_sigma_bound_rad_s: float = math.radians(2.5)
    spin_up_time_constant_s: float = ErmParams.spin_up_time_constant_s
    spin_down_time_constant_s: float = ErmParams.spin_down_time_constant_s
    drift_prior_fraction: float = 0.3


def pose_filter_params(camera_params, erm_params=None, **changes) -> PoseFilterParams:
    """PoseFilterParams with the measurement noise of a scenario's ``camera`` (its
    ``pose_noise`` sigmas) and the rotor lag of its ``erm`` (if given), then the fields
    given in ``changes``."""
    noise = camera_params.pose_noise
    fields = dict(position_sigma_m=noise.position_sigma_m,
                  orientation_sigma_rad=math.radians(noise.orientation_sigma_deg))
    if erm_params is not None:
        fields.update(spin_up_time_constant_s=erm_params.spin_up_time_constant_s,
                      spin_down_time_constant_s=erm_params.spin_down_time_constant_s)
    fields.update(changes)
    return PoseFilterParams(**fields)
