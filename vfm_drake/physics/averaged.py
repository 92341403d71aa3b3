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


import bisect
import dataclasses as dc
import math
from importlib import resources

from pydrake.common.yaml import yaml_load_typed

from vfm_drake.physics.contact import ContactLaw, delassus_shifted_solve, solve_friction
from vfm_drake.physics.thin_object import ThinObject

CALIBRATION_RESOURCE = "averaged_calibration.yaml"


@dc.dataclass
class AveragedCalibration:
    """Dimensionless drift law of the averaged model, tabulated over the amplitude ratio."""

    static_friction: float = 0.0
    kinetic_friction: float = 0.0
    normal_force_ratio: float = 0.0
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
        table = self.amplitude_ratio
        if a <= table[0]:
            return self.drift_speed_ratio[0], self.resistance_ratio[0]
        if a >= table[-1]:
            return self.drift_speed_ratio[-1], self.resistance_ratio[-1]
        i = bisect.bisect_right(table, a) - 1
        t = (a - table[i]) / (table[i + 1] - table[i])
        v = self.drift_speed_ratio
        b = self.resistance_ratio
        return v[i] + t * (v[i + 1] - v[i]), b[i] + t * (b[i + 1] - b[i])


def slip_threshold_ratio(static_friction: float, normal_force_ratio: float) -> float:
    """The amplitude ratio a = m l w^2 / F_0 above which eq. 9 can hold during a cycle:
    max_t |cos wt - k_n mu_s sin wt| = sqrt(1 + (k_n mu_s)^2), so a > mu_s / sqrt(...)."""
    return static_friction / math.sqrt(1.0 + (normal_force_ratio * static_friction) ** 2)


def load_calibration(filename: str = "") -> AveragedCalibration:
    """The shipped calibration table, or the one in ``filename``."""
    if filename:
        with open(filename, encoding="utf-8") as f:
            text = f.read()
    else:
        text = resources.files("vfm_drake.data").joinpath(CALIBRATION_RESOURCE).read_text()
    return yaml_load_typed(schema=AveragedCalibration, data=text)


class AveragedContactLaw(ContactLaw):
    """The averaged law of this module; its drive is the ERM's rotor speed."""

    __slots__ = ("eccentric_moment", "threshold", "calibration", "resistive")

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
        self.eccentric_moment = erm.eccentric_moment_kg_m
        self.threshold = slip_threshold_ratio(contact.static_friction, erm.normal_force_ratio)
        self.calibration = calibration
        self.resistive = resistive

    def drive_and_resistance(self, load: float, rotor_speed: float) -> tuple[float, float]:
        """Net drive force [N] along the shaft and resistance b [N s/m] under the mean load
        F_0 [N] at rotor speed [rad/s]; (0, 0) below the slip threshold."""
        a = self.eccentric_moment * rotor_speed * rotor_speed / load
        if a <= self.threshold:
            return 0.0, 0.0
        drift_ratio, resistance_ratio = self.calibration.lookup(a)
        # F = b v_drift with b = M w beta and v_drift = drift_ratio F_0 / (M w).
        return resistance_ratio * drift_ratio * load, self.mass * rotor_speed * resistance_ratio

    def wrench(self, x, y, psi, vx, vy, w, rotor_speed, alpha, alpha_rate):
        """Mean contact wrench (F_x, F_y [N] in O, tau [N m] about the COM) over one
        step."""
        r = math.hypot(x, y)
        if r > self.object.inradius_m and not self.in_contact(x, y, psi):
            return 0.0, 0.0, 0.0
        h, mass, inertia, rho = self.h, self.mass, self.inertia, self.rho
        load = self.base_load + self.tilt_gain * r
        drive, resistance = self.drive_and_resistance(load, rotor_speed)
        fx = drive * math.cos(alpha)
        fy = drive * math.sin(alpha)
        tau, ux, uy, ut = self.free_slip(x, y, vx, vy, w, fx, fy, alpha_rate)
        if drive == 0.0:
            # Below the threshold: the contact sticks under the mean load, if it can.
            lx, ly, lt, _ = solve_friction(ux, uy, ut, x, y, mass, inertia, rho,
                                           self.mu_s * load * h, self.mu_k * load * h)
        elif self.resistive:
            # Implicit linear resistance: lam = -h b u+, i.e. lam = -(W + 1/(h b))^-1 u*.
            m1, m2, m3 = delassus_shifted_solve(1.0 / (h * resistance), ux, uy, ut, x, y,
                                                mass, inertia, rho)
            lx, ly, lt = -m1, -m2, -m3
            cap = self.mu_k * load * h
            tx, ty = h * fx + lx, h * fy + ly
            if tx * tx + ty * ty + lt * lt > cap * cap:
                fx = fy = tau = 0.0
                lx, ly, lt, _ = solve_friction(vx + w * y, vy - w * x, rho * (w - alpha_rate),
                                               x, y, mass, inertia, rho,
                                               self.mu_s * load * h, cap)
        else:
            lx = ly = lt = 0.0
        return self.mean_wrench(x, y, fx, fy, tau, lx, ly, lt)
