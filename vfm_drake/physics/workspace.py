"""The workspace: where the object's COM may be put, and whether the contact is on it.

One meaning throughout: the largest distance r_g from the contact O at which a goal is
reachable, because the contact stays inside the outline whatever the orientation and the
translation drive is still well above eq. 9's slip threshold there.
"""

from __future__ import annotations

import math

from vfm_drake.errors import InputError
from vfm_drake.physics.contact import slip_threshold_frequency_hz
from vfm_drake.physics.planar_body import cartesian_state

# At the edge of the workspace the translation drive's amplitude m l w^2 is at least this
# multiple of eq. 9's threshold: past the law's reverse-drift zone just above the threshold
# (amplitude ratio 0.51-0.65), where the drift speed is a tenth of F_0 / (M w)
# (vfm_drake/data/averaged_calibration.yaml).
_DRIVE_AMPLITUDE_MARGIN = 1.6


def translation_frequency_reached_hz(scenario) -> float:
    """The rotor frequency [Hz] the translation drive reaches: the pulsed drive's rotor
    spins up for only duty * period of each pulse (first-order lag, vfm_drake.physics.erm)."""
    c = scenario.controller
    if c.translation == "constant" or c.duty_cycle >= 1.0:
        return c.translation_frequency_hz
    rise = 1.0 - math.exp(-c.duty_cycle * c.pulse_period_s / scenario.erm.spin_up_time_constant_s)
    return c.translation_frequency_hz * rise


def workspace_radius_m(scenario, thin_object) -> float:
    """The largest goal distance r_g [m] from the contact: the contact stays inside the
    outline whatever the orientation (r below the outline's inradius), and the translation
    drive's amplitude is still 1.6 times eq. 9's threshold there (f_d grows with r)."""
    frequency = translation_frequency_reached_hz(scenario) / math.sqrt(_DRIVE_AMPLITUDE_MARGIN)
    lo, hi = 0.0, thin_object.inradius_m
    if slip_threshold_frequency_hz(thin_object, scenario.contact, scenario.erm, hi) <= frequency:
        return hi
    for _ in range(60):  # f_threshold grows monotonically with r: bisect
        mid = 0.5 * (lo + hi)
        f_mid = slip_threshold_frequency_hz(thin_object, scenario.contact, scenario.erm, mid)
        lo, hi = (mid, hi) if f_mid <= frequency else (lo, mid)
    return lo


def check_pose(pose, name: str, scenario, thin_object) -> None:
    """Raises InputError unless ``pose`` (r [m], phi [rad], psi [rad]) is finite and within
    the workspace."""
    if len(pose) != 3 or not all(math.isfinite(v) for v in pose):
        raise InputError(f"{name} {list(pose)} is not allowed: must be three finite numbers "
                         "R_MM PHI_DEG PSI_DEG")
    limit = workspace_radius_m(scenario, thin_object)
    if not 0.0 <= pose[0] <= limit:
        raise InputError(f"{name} r = {1e3 * pose[0]:.2f} mm is not allowed: must be in "
                         f"[0, {1e3 * limit:.2f}] mm, the {thin_object.name}'s workspace "
                         "(contact inside its outline, drive 1.6 x the slip threshold)")


def object_has_contact(thin_object, polar) -> bool:
    """Whether the VFM contact lies inside the outline for object_state ``polar``."""
    if polar[0] <= thin_object.inradius_m:
        return True
    x, y, psi = cartesian_state(*polar)[:3]
    return thin_object.contains_B(*thin_object.contact_point_B(x, y, psi))
