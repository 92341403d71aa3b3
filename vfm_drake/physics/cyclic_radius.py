"""The cyclic radius r_c from the drift field: where the circle of the cyclic motion holds.

With the shaft along -r-hat (theta = pi) and the object at rest, the vibration drifts the
COM along r-hat at the averaged model's speed (vfm_drake.physics.averaged)

    rdot(r) = -drift_speed_ratio(a(r)) F_0(r) / (M w),   a(r) = m l w^2 / F_0(r),
    F_0(r) = f_b + M g + f_d(r),   f_d(r) = M g r / r_d   (eqs. 6-7),

positive outward. The calibrated drift_speed_ratio is negative between the slip threshold
a_s of eq. 9 and a reversal ratio a* just above it (the reverse-drift zone: there the
contact's net slip runs against the push) and positive above a*. The tilt load f_d grows
with r, so a falls as r grows, and the drift under theta = pi is inward where
a(r) > a* (r < r*), outward where a_s < a(r) < a* (r* < r < r_s) and zero where
a(r) <= a_s (r >= r_s: the vibration no longer slips the contact). Since a* and a_s are
fixed numbers of the table, r* and r_s follow in closed form from F_0(r) = m l w^2 / a:
no simulation.

r* is an unstable equilibrium of the radius: below it the COM falls into O, above it it
creeps outward until the contact stops slipping at r_s (and the spin with it). The
cyclic radius is therefore taken in the middle of (r*, r_s): the COM has as much room
inward, before the drift turns inward and the circle collapses, as outward, before the
rotation stalls; the outward drift in between is slow (the zone's small negative
drift_speed_ratio) and the centrifugal force M psidot^2 r, resisted by the contact's
b = M w beta (beta the table's resistance_ratio, large near a_s), adds only an outward
drift psidot^2 r / (w beta), under a micrometre per second at the rotation's tens of
degrees per second. The radius is capped by the outline: the contact (at O) must stay
inside the object, so r_c <= the inradius less the outward excursion of the kick, at
most the fastest drift along the shaft (at O, where a is largest) over the kick's
duration.

Frames and units: r [m] is the COM's distance from the contact in frame O, frequencies
[Hz] are the ERM's (w = 2 pi f its rotor speed), speeds [m/s]. ``contact`` and ``erm``
are the scenario's ContactParams and ErmParams (duck-typed: grip_force_n,
static_friction, finger_radius_m; eccentric_moment_kg_m, normal_force_ratio),
``calibration`` an AveragedCalibration made for them.
"""

from __future__ import annotations

import math

from vfm_drake.physics.averaged import AveragedCalibration, slip_threshold_ratio
from vfm_drake.physics.thin_object import STANDARD_GRAVITY_M_S2, ThinObject


def mean_load_n(thin_object: ThinObject, contact, r_m: float) -> float:
    """F_0 = f_b + M g + f_d(r) [N] (eqs. 6-7 without the vibration)."""
    weight = thin_object.mass_kg * STANDARD_GRAVITY_M_S2
    return contact.grip_force_n + weight + weight * r_m / contact.finger_radius_m


def _radius_at_load_m(thin_object: ThinObject, contact, load_n: float) -> float:
    """The r [m] at which F_0(r) = load_n (negative if F_0(0) already exceeds it)."""
    weight = thin_object.mass_kg * STANDARD_GRAVITY_M_S2
    return (load_n - contact.grip_force_n - weight) * contact.finger_radius_m / weight


def _vibration_force_n(erm, frequency_hz: float) -> float:
    """m l w^2 [N] at the ERM's steady rotor speed w = 2 pi f."""
    return erm.eccentric_moment_kg_m * (2.0 * math.pi * frequency_hz) ** 2


def amplitude_ratio(*, thin_object: ThinObject, contact, erm, frequency_hz: float,
                    r_m: float) -> float:
    """a = m l w^2 / F_0(r), the averaged model's similarity parameter."""
    return _vibration_force_n(erm, frequency_hz) / mean_load_n(thin_object, contact, r_m)


def has_reverse_drift_zone(calibration: AveragedCalibration) -> bool:
    """Whether the table's drift_speed_ratio is negative anywhere: without such a zone the
    drift under theta = pi is inward (or zero) at every radius, and no circle holds."""
    return any(v < 0.0 for v in calibration.drift_speed_ratio[:-1])


def reversal_amplitude_ratio(calibration: AveragedCalibration) -> float:
    """a*: the largest amplitude ratio at which the table's drift_speed_ratio changes sign
    (negative below, positive above), linear between its rows, as its lookup is. Raises
    ValueError if the table has no reverse-drift zone."""
    a, v = calibration.amplitude_ratio, calibration.drift_speed_ratio
    negative = [i for i in range(len(v) - 1) if v[i] < 0.0]
    if not has_reverse_drift_zone(calibration):
        raise ValueError("the averaged calibration has no reverse-drift zone: its "
                         "drift_speed_ratio is never negative")
    i = negative[-1]
    return a[i] + (a[i + 1] - a[i]) * (-v[i]) / (v[i + 1] - v[i])


def radial_drift_m_s(*, thin_object: ThinObject, contact, erm, frequency_hz: float,
                     calibration: AveragedCalibration, r_m: float) -> float:
    """rdot [m/s] (positive outward) of the object at rest with its COM at r_m and the
    shaft along -r-hat (theta = pi), by the averaged model; 0 at or below the slip
    threshold."""
    load = mean_load_n(thin_object, contact, r_m)
    a = _vibration_force_n(erm, frequency_hz) / load
    if a <= slip_threshold_ratio(contact.static_friction, erm.normal_force_ratio):
        return 0.0
    ratio, _ = calibration.lookup(a)
    return -ratio * load / (thin_object.mass_kg * 2.0 * math.pi * frequency_hz)


def slip_radius_m(*, thin_object: ThinObject, contact, erm, frequency_hz: float) -> float:
    """r_s [m]: beyond it the vibration at frequency_hz no longer slips the contact
    (eq. 9 fails at every instant); negative if it fails already with the COM at O."""
    threshold = slip_threshold_ratio(contact.static_friction, erm.normal_force_ratio)
    return _radius_at_load_m(thin_object, contact,
                             _vibration_force_n(erm, frequency_hz) / threshold)


def r_star(*, thin_object: ThinObject, contact, erm, frequency_hz: float,
           calibration: AveragedCalibration) -> float:
    """r* [m]: the radius where the radial drift under theta = pi turns from inward (below)
    to outward (above), where a(r*) = a* (see the module's docstring); 0 if the drift is
    outward already at O (a(0) < a*: the heavy phone at 168 Hz). Raises ValueError if the
    vibration does not slip the contact even at O."""
    if slip_radius_m(thin_object=thin_object, contact=contact, erm=erm,
                     frequency_hz=frequency_hz) <= 0.0:
        raise ValueError(f"at {frequency_hz:g} Hz the vibration does not slip the "
                         f"{thin_object.name}'s contact even with its COM at O (eq. 9)")
    load = _vibration_force_n(erm, frequency_hz) / reversal_amplitude_ratio(calibration)
    return max(0.0, _radius_at_load_m(thin_object, contact, load))


def reversal_frequency_hz(*, thin_object: ThinObject, contact, erm,
                          calibration: AveragedCalibration, r_m: float) -> float:
    """The ERM frequency [Hz] that puts r* at r_m: m l w^2 = a* F_0(r_m)."""
    load = reversal_amplitude_ratio(calibration) * mean_load_n(thin_object, contact, r_m)
    return math.sqrt(load / erm.eccentric_moment_kg_m) / (2.0 * math.pi)


def outline_limit_m(*, thin_object: ThinObject, contact, erm, frequency_hz: float,
                    calibration: AveragedCalibration, kick_duration_s: float) -> float:
    """The largest r_c [m] the outline allows: the inradius less the kick's outward
    excursion, bounded by the fastest drift along the shaft (at O) over kick_duration_s."""
    inward_at_o = radial_drift_m_s(thin_object=thin_object, contact=contact, erm=erm,
                                   frequency_hz=frequency_hz, calibration=calibration,
                                   r_m=0.0)
    # Under theta = pi the drift along the shaft points inward: its speed is -rdot.
    return thin_object.inradius_m - max(0.0, -inward_at_o) * kick_duration_s


def cyclic_radius_m(*, thin_object: ThinObject, contact, erm, frequency_hz: float,
                    calibration: AveragedCalibration, kick_duration_s: float) -> float:
    """r_c [m]: the middle of the reverse-drift zone (r*, r_s) at frequency_hz, capped by
    outline_limit_m. Where the cap binds (r* beyond the outline: light objects, whose
    drift at such a frequency is inward everywhere inside) the circle cannot hold at that
    frequency, which radial_drift_m_s at the result shows by its sign. Raises ValueError
    as r_star does."""
    reversal = r_star(thin_object=thin_object, contact=contact, erm=erm,
                      frequency_hz=frequency_hz, calibration=calibration)
    stall = slip_radius_m(thin_object=thin_object, contact=contact, erm=erm,
                          frequency_hz=frequency_hz)
    cap = outline_limit_m(thin_object=thin_object, contact=contact, erm=erm,
                          frequency_hz=frequency_hz, calibration=calibration,
                          kick_duration_s=kick_duration_s)
    return min(0.5 * (reversal + stall), cap)
