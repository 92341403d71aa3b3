"""The averaged contact law: the paper's constant net drive force (section II-B-3) with a
cycle-averaged resistance to sliding, both calibrated from the cycle-resolved law.

Similarity. For an object translating over the contact (its COM at O), the cycle law of
vfm_drake.physics.contact depends, besides the friction coefficients and the normal-force
ratio, only on the amplitude ratio a = m l w^2 / F_0 with F_0 = f_b + M g + f_d: in units
of F_0 for force, 1/w for time and F_0 / (M w) for velocity it has no other parameter. So
one table, made once by ``vfm-drake calibrate-averaged``
(vfm_drake/physics/averaged_calibration.py), serves
every object, position and frequency:

- drift_speed_ratio(a) = v_drift M w / F_0, the steady mean speed along the shaft;
- resistance_ratio(a) = b / (M w), the lateral mobility: a small constant force dF across
  the shaft makes the object drift across at dF / b.

The averaged law applies, over each step, the net drive force F = b v_drift along alpha at
O and the linear resistance -b u on the contact's slip velocity u = (v_O, rho (psidot -
alphadot)) (isotropic in the limit surface's scaled coordinates, like the dithered Coulomb
patch it stands for), implicitly, so that any b is stable. Both stand for a dithered
Coulomb contact, whose cycle-averaged wrench can never exceed the kinetic cone mu_k F_0:
when the linear law would (a slip much faster than the dither, such as a shaft slewing
under the object) the contact is plain Coulomb friction under the mean load, the dither's
push averaging out. Its steady drift speed is
v_drift by construction. Below the slip threshold of eq. 9 (and with the vibration off) the
contact sticks under the mean load F_0, exactly as the cycle law does. With resistance
"none" the same drive force acts with no resistance at all: eqs. 11-13 (eq. 13 with the
physical sign, see planar_body.py), whose solutions eqs. 15-17 describe.
"""


import copy
import dataclasses as dc
import math
from importlib import resources
from typing import NamedTuple

from pydrake.common.yaml import yaml_load_typed

from vfm_drake.physics.contact import (
    ContactLaw,
    delassus_shifted_solve,
    free_slip,
    in_contact,
    mean_wrench,
    solve_friction,
)
from vfm_drake.physics.jit import hypot, jitable
from vfm_drake.physics.thin_object import ThinObject

CALIBRATION_RESOURCE = "averaged_calibration.yaml"


@dc.dataclass
class AveragedCalibration:
    """Dimensionless drift law of the averaged model, tabulated over the amplitude ratio."""

    static_friction: float = 0.0
    kinetic_friction: float = 0.0
    normal_force_ratio: float = 0.0
    # The normal law it was made with; a compliant table is one object's
    # (vfm_drake/physics/averaged_calibration.py).
    normal_model: str = "quasi_static"
    object_name: str = ""
    object_mass_kg: float = 0.0
    normal_parameters: list[float] = dc.field(default_factory=list)
    steps_per_cycle: int = 0
    cycles: int = 0
    probe_force_ratio: float = 0.0
    amplitude_ratio: list[float] = dc.field(default_factory=list)
    drift_speed_ratio: list[float] = dc.field(default_factory=list)
    resistance_ratio: list[float] = dc.field(default_factory=list)

    def matches(self, contact, erm) -> bool:
        """Whether the table was made for these friction coefficients and normal ratio."""
        return (math.isclose(self.static_friction, contact.static_friction, rel_tol=1e-9)
                and math.isclose(self.kinetic_friction, contact.kinetic_friction, rel_tol=1e-9)
                and math.isclose(self.normal_force_ratio, erm.normal_force_ratio,
                                 rel_tol=1e-9, abs_tol=1e-12))

    def lookup(self, a: float) -> tuple[float, float]:
        """(drift_speed_ratio, resistance_ratio) at amplitude ratio a, linear in between,
        held constant beyond the table's ends."""
        return interpolate_table(a, self.amplitude_ratio, self.drift_speed_ratio,
                                 self.resistance_ratio)


@jitable
def interpolate_table(a, table, v, b):
    """(v, b) at ``a`` on the increasing grid ``table``, linear in between, held constant
    beyond its ends."""
    n = len(table)
    if a <= table[0]:
        return v[0], b[0]
    if a >= table[n - 1]:
        return v[n - 1], b[n - 1]
    lo, hi = 0, n - 1  # bisect for the last table[lo] <= a
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if table[mid] <= a:
            lo = mid
        else:
            hi = mid
    t = (a - table[lo]) / (table[lo + 1] - table[lo])
    return v[lo] + t * (v[lo + 1] - v[lo]), b[lo] + t * (b[lo + 1] - b[lo])


def slip_threshold_ratio(static_friction: float, normal_force_ratio: float) -> float:
    """The amplitude ratio a = m l w^2 / F_0 above which eq. 9 can hold during a cycle:
    max_t |cos wt - k_n mu_s sin wt| = sqrt(1 + (k_n mu_s)^2), so a > mu_s / sqrt(...)."""
    return static_friction / math.sqrt(1.0 + (normal_force_ratio * static_friction) ** 2)


# Parsed tables by their text: the typed YAML parse takes milliseconds, and a trial loads
# the table three times (its station, the cyclic radius's two drift fields).
_PARSED: dict[str, AveragedCalibration] = {}


def load_calibration(filename: str = "") -> AveragedCalibration:
    """The shipped calibration table, or the one in ``filename`` (a copy of its own: the
    file is read each time, and parsed once per distinct text)."""
    if filename:
        with open(filename, encoding="utf-8") as f:
            text = f.read()
    else:
        text = resources.files("vfm_drake.data").joinpath(CALIBRATION_RESOURCE).read_text()
    if text not in _PARSED:
        _PARSED[text] = yaml_load_typed(schema=AveragedCalibration, data=text)
    return copy.deepcopy(_PARSED[text])


class AveragedParams(NamedTuple):
    """The averaged law's own parameters (the rest is the ContactParams); the table is
    tuples when interpreted, arrays when compiled."""

    eccentric_moment: float   # m l [kg m]
    threshold: float          # slip threshold of the amplitude ratio (eq. 9)
    resistive: bool           # calibrated resistance, or none (exactly eqs. 11-13)
    amplitude_ratio: tuple
    drift_speed_ratio: tuple
    resistance_ratio: tuple


@jitable
def drive_and_resistance(load, rotor_speed, mass, q):
    """Net drive force [N] along the shaft and resistance b [N s/m] under the mean load
    F_0 [N] at rotor speed [rad/s] for an object of ``mass`` [kg]; (0, 0) below the slip
    threshold. ``q``: AveragedParams."""
    a = q.eccentric_moment * rotor_speed * rotor_speed / load
    if a <= q.threshold:
        return 0.0, 0.0
    drift_ratio, resistance_ratio = interpolate_table(a, q.amplitude_ratio,
                                                      q.drift_speed_ratio, q.resistance_ratio)
    # F = b v_drift with b = M w beta and v_drift = drift_ratio F_0 / (M w).
    return resistance_ratio * drift_ratio * load, mass * rotor_speed * resistance_ratio


@jitable
def averaged_wrench(x, y, psi, vx, vy, w, rotor_speed, cos_alpha, sin_alpha, alpha_rate, p,
                    q):
    """Mean contact wrench (F_x, F_y [N] in O, tau [N m] about the COM) of the averaged
    law over one step, from the object state at its start, the rotor speed [rad/s], the
    shaft's direction alpha (its cosine and sine) and rate [rad/s]; ``p``: ContactParams,
    ``q``: AveragedParams."""
    r = hypot(x, y)
    if r > p.inradius and not in_contact(x, y, psi, p):
        return 0.0, 0.0, 0.0
    h, mass, inertia, rho = p.h, p.mass, p.inertia, p.rho
    load = p.base_load + p.tilt_gain * r
    drive, resistance = drive_and_resistance(load, rotor_speed, mass, q)
    fx = drive * cos_alpha
    fy = drive * sin_alpha
    tau, ux, uy, ut = free_slip(x, y, vx, vy, w, fx, fy, alpha_rate, p)
    if drive == 0.0:
        # Below the threshold: the contact sticks under the mean load, if it can.
        lx, ly, lt, _ = solve_friction(ux, uy, ut, x, y, mass, inertia, rho,
                                       p.mu_s * load * h, p.mu_k * load * h)
    elif q.resistive:
        # Implicit linear resistance: lam = -h b u+, i.e. lam = -(W + 1/(h b))^-1 u*.
        m1, m2, m3 = delassus_shifted_solve(1.0 / (h * resistance), ux, uy, ut, x, y,
                                            mass, inertia, rho)
        lx, ly, lt = -m1, -m2, -m3
        cap = p.mu_k * load * h
        tx, ty = h * fx + lx, h * fy + ly
        if tx * tx + ty * ty + lt * lt > cap * cap:
            fx = fy = tau = 0.0
            lx, ly, lt, _ = solve_friction(vx + w * y, vy - w * x, rho * (w - alpha_rate),
                                           x, y, mass, inertia, rho,
                                           p.mu_s * load * h, cap)
    else:
        lx = ly = lt = 0.0
    return mean_wrench(x, y, fx, fy, tau, lx, ly, lt, p)


class AveragedContactLaw(ContactLaw):
    """The averaged law of this module; its drive is the ERM's rotor speed. ``averaged``
    holds its AveragedParams."""

    __slots__ = ("calibration", "averaged")
    fidelity = "averaged"

    def __init__(self, thin_object: ThinObject, contact, erm, time_step_s: float,
                 calibration: AveragedCalibration, resistive: bool = True):
        if not calibration.matches(contact, erm):
            raise ValueError(
                "the averaged calibration was made for static_friction "
                f"{calibration.static_friction}, kinetic_friction "
                f"{calibration.kinetic_friction}, normal_force_ratio "
                f"{calibration.normal_force_ratio}; this scenario differs: run "
                "'vfm-drake calibrate-averaged --scenario FILE --output TABLE.yaml' and set "
                "simulation.averaged_calibration_file")
        super().__init__(thin_object, contact, time_step_s)
        self.calibration = calibration
        self.averaged = AveragedParams(
            eccentric_moment=erm.eccentric_moment_kg_m,
            threshold=slip_threshold_ratio(contact.static_friction, erm.normal_force_ratio),
            resistive=bool(resistive),
            amplitude_ratio=tuple(calibration.amplitude_ratio),
            drift_speed_ratio=tuple(calibration.drift_speed_ratio),
            resistance_ratio=tuple(calibration.resistance_ratio))

    def drive_and_resistance(self, load: float, rotor_speed: float) -> tuple[float, float]:
        """Net drive force [N] along the shaft and resistance b [N s/m] under the mean load
        F_0 [N] at rotor speed [rad/s]; (0, 0) below the slip threshold."""
        return drive_and_resistance(load, rotor_speed, self.params.mass, self.averaged)

    def wrench(self, x, y, psi, vx, vy, w, rotor_speed, alpha, alpha_rate):
        """averaged_wrench with this law's parameters, for the shaft at alpha [rad]."""
        return averaged_wrench(x, y, psi, vx, vy, w, rotor_speed, math.cos(alpha),
                               math.sin(alpha), alpha_rate, self.params, self.averaged)
