"""Calibrates the averaged model's dimensionless drift law from the cycle-resolved law.

Run as ``vfm-drake calibrate-averaged [--scenario FILE] [--output FILE]``; the shipped table
``vfm_drake/data/averaged_calibration.yaml`` was written by it with the default scenario.
See vfm_drake/physics/averaged.py for what the table means.

Each grid point a = m l w^2 / F_0 is simulated in the similarity units of the cycle law
(M = 1 kg, F_0 = 1 N, w = 2 pi rad/s, so one cycle lasts 1 s), for an object translating
over the contact with its COM at O (no tilt change, no lever arm), from rest, with the shaft
along +x and the rotor at constant speed:

- the drift run gives the mean velocity along +x over the second half;
- the probe run adds a constant force of probe_force_ratio * F_0 along +y at the COM and
  gives the mean lateral velocity over the second half, hence b = dF / v_y.

Both runs use the kernels the cycle model uses (vfm_drake.physics.contact.solve_friction
and vfm_drake.physics.erm.vibration_forces) with the same stick test.

With ``contact.normal_model: compliant`` the normal load comes from
vfm_drake.physics.normal_contact.normal_step, whose stiffness and damping bring the object's
mass and the frequency into the law through the groups k_c / (M w^2), d F_0 / (M w),
k_g / (M w^2) and c_g / (M w). The table is then one object's (``thin_object``), each grid
point a at the frequency w = sqrt(a F_0 / (m l)) with the COM at O.
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np

from vfm_drake.physics.averaged import AveragedCalibration, slip_threshold_ratio
from vfm_drake.physics.contact import solve_friction
from vfm_drake.physics.erm import TWO_PI, vibration_forces
from vfm_drake.physics.jit import compile_kernel, fmod
from vfm_drake.physics.normal_contact import normal_step, pad_motion, sleeve_law
from vfm_drake.physics.thin_object import STANDARD_GRAVITY_M_S2

# Torsional radius and inertia of the calibration body: irrelevant for a non-spinning body
# at O (the torsional slip stays zero), but the solver needs finite values.
_PROBE_RHO_M = 0.005
_PROBE_INERTIA_KG_M2 = 1.0


def probe_run(amplitude_ratio, mu_s, mu_k, normal_force_ratio, lateral_force, steps, h,
              stiffness, exponent, dissipation, grip_stiffness, grip_damping):
    """The cycle law in similarity units for ``steps`` steps of h [s] from rest: mean
    (v_x, v_y) over the second half (see mean_velocity_in_similarity_units). The normal
    law's stiffness, dissipation and grip in similarity units (see the module): with
    stiffness 0 the quasi-static load of eq. 6."""
    speed = TWO_PI
    moment = amplitude_ratio / (speed * speed)  # m l, so that m l w^2 = a F_0
    vx = vy = 0.0
    px = py = 0.0
    phase = 0.0
    half = steps // 2
    px_half = py_half = 0.0
    coefficient, rest = 0.0, 0.0
    if stiffness > 0.0:
        coefficient, indent = sleeve_law(stiffness, exponent, 1.0)
        rest = -indent
    gap, gap_rate = rest, 0.0
    for i in range(steps):
        f_v, f_n = vibration_forces(moment, normal_force_ratio, speed, phase)
        if stiffness > 0.0:
            pad_z, pad_rate = pad_motion(moment, normal_force_ratio, speed, phase, 1.0)
            load, gap, gap_rate = normal_step(gap, gap_rate, 1.0, f_n, pad_z, pad_rate, h,
                                              1.0, coefficient, exponent, dissipation,
                                              grip_stiffness, grip_damping, rest)
        else:
            load = max(0.0, 1.0 + f_n)
        if load > 0.0:
            fx, fy = f_v, lateral_force
            ux, uy = vx + h * fx, vy + h * fy
            lx, ly, _, _ = solve_friction(ux, uy, 0.0, 0.0, 0.0, 1.0, _PROBE_INERTIA_KG_M2,
                                          _PROBE_RHO_M, mu_s * load * h, mu_k * load * h)
            vx, vy = ux + lx, uy + ly
        else:  # a flight: the compliant law's pad frame still pushes (normal_contact)
            if stiffness > 0.0:
                vx += h * f_v
            vy += h * lateral_force
        px += h * vx
        py += h * vy
        phase = fmod(phase + speed * h, TWO_PI)
        if i + 1 == half:
            px_half, py_half = px, py
    duration = (steps - half) * h
    return (px - px_half) / duration, (py - py_half) / duration


def normal_in_similarity_units(amplitude_ratio: float, contact, erm,
                               mass_kg: float) -> tuple[float, float, float, float, float]:
    """The compliant normal law's (stiffness, exponent, dissipation, grip stiffness, grip
    damping) in similarity units for an object of ``mass_kg`` [kg] at amplitude ratio a,
    its COM at O; zero stiffness for the quasi-static law."""
    if contact.normal_model != "compliant":
        return 0.0, 1.0, 0.0, 0.0, 0.0
    load = contact.grip_force_n + mass_kg * STANDARD_GRAVITY_M_S2
    w = (amplitude_ratio * load / erm.eccentric_moment_kg_m) ** 0.5
    # The groups k / (M w^2) and c / (M w) are the same in both systems of units; the
    # similarity units' w is 2 pi.
    stiffness_scale, damping_scale = TWO_PI ** 2 / (mass_kg * w * w), TWO_PI / (mass_kg * w)
    return (contact.pad_stiffness_n_m * stiffness_scale, contact.pad_force_exponent,
            contact.pad_dissipation_s_m * load * damping_scale,
            contact.grip_stiffness_n_m * stiffness_scale,
            contact.grip_damping_n_s_m * damping_scale)


def normal_parameters(contact, erm) -> list[float]:
    """What a compliant table depends on besides the friction and the object: k_c [N/m],
    n, d [s/m], k_g [N/m], c_g [N s/m], f_b [N] and m l [kg m]; empty for quasi-static."""
    if contact.normal_model != "compliant":
        return []
    return [float(v) for v in (contact.pad_stiffness_n_m, contact.pad_force_exponent,
                               contact.pad_dissipation_s_m,
                               contact.grip_stiffness_n_m, contact.grip_damping_n_s_m,
                               contact.grip_force_n, erm.eccentric_moment_kg_m)]


def mean_velocity_in_similarity_units(amplitude_ratio: float, contact, erm, *,
                                      lateral_force: float, cycles: int,
                                      steps_per_cycle: float, kernels: str = "compiled",
                                      mass_kg: float = 0.0) -> tuple[float, float]:
    """Mean (v_x, v_y) over the second half of a run of the cycle law in similarity units
    (M = 1 kg, F_0 = 1 N, w = 2 pi rad/s: one cycle per second, velocity unit
    F_0 / (M w) / (2 pi)). ``steps_per_cycle`` need not be whole, like the station's
    fixed step against an arbitrary frequency. ``kernels``: probe_run compiled by numba
    (vfm_drake.physics.jit) or interpreted; the same numbers. ``mass_kg``: the object's
    mass [kg], which the compliant normal law needs (normal_in_similarity_units)."""
    args = (float(amplitude_ratio), float(contact.static_friction),
            float(contact.kinetic_friction), float(erm.normal_force_ratio),
            float(lateral_force), int(round(cycles * steps_per_cycle)),
            1.0 / steps_per_cycle,
            *normal_in_similarity_units(amplitude_ratio, contact, erm, mass_kg))
    run = compile_kernel(probe_run, args, name="probe_run") if kernels == "compiled" else None
    return (run or probe_run)(*args)


def amplitude_grid(contact, erm, points: int = 40, largest: float = 10.0) -> np.ndarray:
    """Grid of amplitude ratios from the slip threshold to ``largest``, denser near the
    threshold where the drift law bends most."""
    start = slip_threshold_ratio(contact.static_friction, erm.normal_force_ratio)
    u = np.linspace(0.0, 1.0, points)
    return start + (largest - start) * u ** 2


def calibrate_averaged(contact, erm, *, points: int = 40, cycles: int = 300,
                       steps_per_cycle: int = 256, probe_force_ratio: float = 0.01,
                       progress=None, thin_object=None) -> AveragedCalibration:
    """Runs the drift and probe runs over the grid; returns the table. ``thin_object``:
    the object the table is for, with the compliant normal law (ignored otherwise)."""
    compliant = contact.normal_model == "compliant"
    grid = amplitude_grid(contact, erm, points)
    drift, resistance = [], []
    mass = thin_object.mass_kg if compliant else 0.0
    for i, a in enumerate(grid):
        kwargs = dict(cycles=cycles, steps_per_cycle=steps_per_cycle, mass_kg=mass)
        vx, _ = mean_velocity_in_similarity_units(a, contact, erm, lateral_force=0.0,
                                                  **kwargs)
        _, vy = mean_velocity_in_similarity_units(a, contact, erm,
                                                  lateral_force=probe_force_ratio, **kwargs)
        # Similarity units: velocity in F_0/(M w) is v * w = v * 2 pi; b/(M w) = dF/(v w).
        drift.append(vx * TWO_PI)
        resistance.append(probe_force_ratio / (vy * TWO_PI) if vy > 0 else 0.0)
        if progress:
            progress(i + 1, len(grid))
    return AveragedCalibration(
        static_friction=contact.static_friction, kinetic_friction=contact.kinetic_friction,
        normal_force_ratio=erm.normal_force_ratio, normal_model=contact.normal_model,
        object_name=thin_object.name if compliant else "",
        object_mass_kg=mass, normal_parameters=normal_parameters(contact, erm),
        steps_per_cycle=steps_per_cycle,
        cycles=cycles, probe_force_ratio=probe_force_ratio,
        amplitude_ratio=[float(a) for a in grid], drift_speed_ratio=[float(v) for v in drift],
        resistance_ratio=[float(b) for b in resistance])


def calibration_yaml(calibration: AveragedCalibration) -> str:
    """The table as YAML, with a header saying how it was made."""
    lines = ["# Averaged-model drift law, written by 'vfm-drake calibrate-averaged'.",
             "# See vfm_drake/physics/averaged.py; do not edit by hand."]
    for f in dc.fields(calibration):
        value = getattr(calibration, f.name)
        if isinstance(value, list):
            lines.append(f"{f.name}: [" + ", ".join(f"{v:.9g}" for v in value) + "]")
        else:
            lines.append(f"{f.name}: {value!r}")
    return "\n".join(lines) + "\n"
