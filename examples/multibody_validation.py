"""The cycle law's normal direction against the MultibodyPlant grasp (docs/multibody.md).

    python examples/multibody_validation.py [--objects disk card] [--seconds 0.5]
        [--frequencies 150 168 200 240 270 300] [--output results.json]
        [--figure docs/multibody_validation.png]
    python examples/multibody_validation.py --stiffnesses 1e4 4e4 4e5 1e7 --frequencies 240
    python examples/multibody_validation.py --output docs/multibody_validation.json \
        --objects disk --frequencies 150 168 200 240 --force-drive 1e-4 5e-5 2.5e-5
    python examples/multibody_validation.py --frequencies 200 --trajectories 0.004:150 \
        0.02:750 0.08:3000 0.004:1.5e4 --seconds 0.3

For each object and frequency: the drift speed from rest with the shaft along +x, by the
cycle law (quasi-static, and compliant with a linear and a quadratic sleeve, three steps
each) and by the multibody reference (three SAP steps for the disk, for other objects
two, three at FINEST_AT_HZ: the convergence), all with mu_s = mu_k (SAP has no static
friction); then the turn a motor-off shaft slew gives the object, by both. Writes the
numbers as JSON and a figure. Long (about an hour on a shared machine): the multibody
runs at 0.05-0.2x real time.
"""

import argparse
import json
import math
import sys
import time

import numpy as np
from shaft_slew_drag import turn_after_slew_rad

from vfm_drake.config import load_scenario
from vfm_drake.config.objects import thin_object_from_params
from vfm_drake.experiments.open_loop import drift_velocity_m_s, simulate_open_loop
from vfm_drake.physics.thin_object import STANDARD_GRAVITY_M_S2
from vfm_drake.plants.multibody_reference import sleeve_modulus_pa

CYCLE_STEPS_S = (6.25e-5, 3.125e-5, 1.5625e-5)
MULTIBODY_STEPS_S = (1e-4, 5e-5, 2.5e-5)
# The multibody's finest step for the disk, and for other objects only at these
# frequencies [Hz] (it costs half the study; the card's bouncing converges slowly anyway).
FINEST_AT_HZ = (150.0, 200.0, 240.0)
# The cycle law's rows: (key, normal model, sleeve force exponent).
CYCLE_ROWS = (("cycle_quasi_static", "quasi_static", 1.0),
              ("cycle_compliant", "compliant", 1.0),
              ("cycle_compliant_n2", "compliant", 2.0))


def scenario_for(object_name: str, fidelity: str, step_s: float, normal_model: str,
                 extra: str = "", drive: str = "orbit"):
    """The default scenario with mu_s = mu_k and the given model, step and multibody drive
    (the study's first runs, in 'drift' and 'slew', were the orbit drive's)."""
    step_field = ("multibody_time_step_s" if fidelity == "multibody"
                  else "cycle_time_step_s")
    return load_scenario(overrides=[
        f"{{object: {{name: {object_name}}}, simulation: {{fidelity: {fidelity}, "
        f"{step_field}: {step_s}, multibody_drive: {drive}}}, contact: {{static_friction: "
        f"0.5, kinetic_friction: 0.5, normal_model: {normal_model} {extra}}}}}"])


def drift_mm_s(scenario, frequency_hz: float, seconds: float) -> tuple[float, float]:
    """(drift along +x [mm/s], wall seconds)."""
    start = time.perf_counter()
    result = simulate_open_loop(scenario=scenario, frequency_hz=frequency_hz,
                                seconds=seconds, alpha_rad=0.0)
    return 1e3 * drift_velocity_m_s(result), time.perf_counter() - start


def slew_turn_deg(scenario, slew_rad: float, settle_s: float) -> float:
    """The object's turn [deg] settle_s after a motor-off shaft slew from 0 to slew_rad,
    the COM 1 mm from O (examples/shaft_slew_drag.py)."""
    return math.degrees(turn_after_slew_rad(scenario, slew_rad, settle_s))


def hydroelastic_patch_radius_m(scenario) -> float:
    """The multibody pad's patch radius at rest [m], sqrt(2 r_d delta)."""
    c = scenario.contact
    mass = thin_object_from_params(scenario.object).mass_kg
    load = c.grip_force_n + mass * STANDARD_GRAVITY_M_S2
    delta = math.sqrt(load / (math.pi * sleeve_modulus_pa(c.pad_stiffness_n_m, load)))
    return math.sqrt(2.0 * c.finger_radius_m * delta)


def cycle_drifts(name: str, frequency_hz: float, seconds: float) -> dict:
    """The cycle law's drift rows [mm/s] at CYCLE_STEPS_S, keyed as in CYCLE_ROWS."""
    return {key: [drift_mm_s(scenario_for(name, "cycle", h, model,
                                          f", pad_force_exponent: {exponent}"),
                             frequency_hz, seconds)[0] for h in CYCLE_STEPS_S]
            for key, model, exponent in CYCLE_ROWS}


def redo_cycle_rows(results) -> None:
    """Recomputes the cycle law's rows of ``results`` in place (the cheap part, after a
    change of the law), keeping the multibody's."""
    for row in results["drift"]:
        row.update(cycle_drifts(row["object"], row["frequency_hz"], results["seconds"]))
        print(json.dumps(row), flush=True)


def stiffness_sweep(stiffnesses, frequencies, seconds) -> None:
    """Prints the disk's compliant drift [mm/s] against the sleeve's stiffness k_c [N/m],
    at the default and the finest cycle step: where the reversal comes from."""
    for f in frequencies:
        for k in stiffnesses:
            v = [drift_mm_s(scenario_for("disk", "cycle", h, "compliant",
                                         f", pad_stiffness_n_m: {k}"), f, seconds)[0]
                 for h in (CYCLE_STEPS_S[0], CYCLE_STEPS_S[-1])]
            bounce = math.sqrt(k / thin_object_from_params(
                scenario_for("disk", "cycle", CYCLE_STEPS_S[0], "compliant").object).mass_kg)
            print(f"{f:5.0f} Hz  k_c {k:8.0e} N/m (bounce {bounce / (2 * math.pi):5.0f} Hz): "
                  f"{v[0]:8.2f} / {v[1]:8.2f} mm/s", flush=True)


def force_drive_rows(results, objects, frequencies, steps) -> None:
    """Adds to ``results['force_drive']`` the multibody drift [mm/s] under the force drive
    (the ERM's force on its housing's compliant mount) at ``steps`` [s], per object and
    frequency, for comparison with the orbit drive's and the cycle law's rows."""
    rows = results.setdefault("force_drive", [])
    for name in objects:
        for f in frequencies:
            row = {"object": name, "frequency_hz": f, "steps_s": list(steps),
                   "multibody": [], "multibody_wall_s": []}
            for h in steps:
                v, wall = drift_mm_s(scenario_for(name, "multibody", h, "compliant",
                                                  drive="force"), f, results["seconds"])
                row["multibody"].append(v)
                row["multibody_wall_s"].append(wall)
                print(json.dumps(row), flush=True)
            rows[:] = [r for r in rows if (r["object"], r["frequency_hz"]) != (name, f)]
            rows.append(row)


TRAJECTORY_TIMES_S = (0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5)


def print_trajectories(frequencies, housings, seconds) -> None:
    """Prints the disk's x [mm] at TRAJECTORY_TIMES_S (up to ``seconds``) under the force
    drive at h = 5e-5 s, for each "mass_kg:stiffness_n_m[:damping_n_s_m]" housing (without
    a damping, a damping ratio of 0.1), and by the quasi-static cycle law: how the force
    drive's drift starts and stalls."""
    times = [t for t in TRAJECTORY_TIMES_S if t <= seconds]
    for f in frequencies:
        runs = [("cycle law, quasi-static",
                 scenario_for("disk", "cycle", CYCLE_STEPS_S[0], "quasi_static"))]
        for housing in housings:
            mass, stiffness, *damping = (float(v) for v in housing.split(":"))
            damping = damping[0] if damping else 0.2 * math.sqrt(stiffness * mass)
            scenario = scenario_for("disk", "multibody", MULTIBODY_STEPS_S[1], "compliant",
                                    drive="force")
            scenario.erm.housing_mass_kg, scenario.erm.mount_stiffness_n_m = mass, stiffness
            scenario.erm.mount_damping_n_s_m = damping
            runs.append((f"force drive, M_h {mass:g} kg, mount {stiffness:g} N/m, "
                         f"{damping:.3g} N s/m", scenario))
        for label, scenario in runs:
            result = simulate_open_loop(scenario=scenario, frequency_hz=f, seconds=times[-1],
                                        alpha_rad=0.0)
            x = result.cartesian()[:, 0]
            at = [min(np.searchsorted(result.times, t), len(x) - 1) for t in times]
            print(f"{f:5.0f} Hz  {label}: x = " + " / ".join(f"{1e3 * x[i]:.2f}" for i in at)
                  + f" mm at {' / '.join(f'{t:g}' for t in times)} s", flush=True)


def run(objects, frequencies, seconds):
    results = {"seconds": seconds, "drift": [], "slew": []}
    for name in objects:
        for f in frequencies:
            row = {"object": name, "frequency_hz": f, **cycle_drifts(name, f, seconds)}
            row["multibody"], row["multibody_wall_s"] = [], []
            finest = name == "disk" or f in FINEST_AT_HZ
            for h in MULTIBODY_STEPS_S[:None if finest else -1]:
                v, wall = drift_mm_s(scenario_for(name, "multibody", h, "compliant"), f,
                                     seconds)
                row["multibody"].append(v)
                row["multibody_wall_s"].append(wall)
            results["drift"].append(row)
            print(json.dumps(row), flush=True)
        # The hydroelastic patch's torsional radius: (8/15) a for its paraboloid pressure
        # on a patch of radius a = sqrt(2 r_d delta); the cycle law's is (2/3) of
        # contact.contact_patch_radius_m, 2 mm by default, or matched to it.
        reference = scenario_for(name, "multibody", MULTIBODY_STEPS_S[1], "compliant")
        matched_patch_m = 0.8 * hydroelastic_patch_radius_m(reference)
        for slew_deg in (45.0, 90.0):
            row = {"object": name, "slew_deg": slew_deg, "matched_patch_m": matched_patch_m}
            for label, fidelity, extra in (
                    ("cycle", "cycle", ""),
                    ("cycle_matched", "cycle", f", contact_patch_radius_m: {matched_patch_m}"),
                    ("multibody", "multibody", "")):
                step = CYCLE_STEPS_S[0] if fidelity == "cycle" else MULTIBODY_STEPS_S[1]
                row[label] = slew_turn_deg(scenario_for(name, fidelity, step, "compliant",
                                                        extra), math.radians(slew_deg), 0.6)
            results["slew"].append(row)
            print(json.dumps(row), flush=True)
    return results


def plot(results, filename: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    objects = sorted({row["object"] for row in results["drift"]})
    fig, axes = plt.subplots(1, len(objects) + 1, figsize=(5 * (len(objects) + 1), 4))
    for ax, name in zip(axes, objects):
        rows = [r for r in results["drift"] if r["object"] == name]
        f = [r["frequency_hz"] for r in rows]
        for key, label, style in (("cycle_quasi_static", "cycle law, quasi-static", "k--"),
                                  ("cycle_compliant", "cycle law, compliant, n = 1", "b-o"),
                                  ("cycle_compliant_n2", "cycle law, compliant, n = 2", "g-s")):
            ax.plot(f, [r[key][-1] for r in rows], style, label=label, ms=4)
        for i, (h, marker) in enumerate(zip(MULTIBODY_STEPS_S, "^sv")):
            points = [(r["frequency_hz"], r["multibody"][i]) for r in rows
                      if len(r["multibody"]) > i]
            ax.plot(*zip(*points), "r" + marker, fillstyle="none",
                    label=f"multibody, orbit drive, h = {h:g} s")
        force = [r for r in results.get("force_drive", []) if r["object"] == name]
        for i, r in enumerate(force):
            ax.plot([r["frequency_hz"]] * len(r["multibody"]), r["multibody"], "m_", ms=9)
            ax.plot(r["frequency_hz"], r["multibody"][-1], "mD", ms=5, label=None if i else
                    "multibody, force drive (finest step; bars: coarser)")
        ax.axhline(0.0, color="0.7", lw=0.8)
        ax.set(title=f"{name}: drift from rest, mu = 0.5", xlabel="frequency [Hz]",
               ylabel="drift along the shaft [mm/s]")
        ax.legend(fontsize=7)
    ax = axes[-1]
    labels = [f"{r['object']} {r['slew_deg']:g}°" for r in results["slew"]]
    x = np.arange(len(labels))
    for i, (key, label) in enumerate((("cycle", "cycle law, 2 mm patch"),
                                      ("cycle_matched", "cycle law, patch matched"),
                                      ("multibody", "multibody (hydroelastic)"))):
        ax.bar(x + 0.27 * (i - 1), [r[key] for r in results["slew"]], 0.27, label=label)
    ax.set_xticks(x, labels)
    ax.set(title="motor-off shaft slew: object's turn", ylabel="turn psi [deg]")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(filename, dpi=110)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--objects", nargs="+", default=["disk", "card"])
    parser.add_argument("--frequencies", nargs="+", type=float,
                        default=[150.0, 168.0, 200.0, 240.0, 270.0, 300.0])
    parser.add_argument("--seconds", type=float, default=0.5)
    parser.add_argument("--output", default="multibody_validation.json")
    parser.add_argument("--figure", default="docs/multibody_validation.png")
    parser.add_argument("--replot", action="store_true",
                        help="only redraw the figure from --output")
    parser.add_argument("--stiffnesses", nargs="+", type=float, default=None,
                        help="only sweep the disk's sleeve stiffness [N/m] at --frequencies")
    parser.add_argument("--redo-cycle", action="store_true",
                        help="recompute the cycle law's drift rows in --output, then draw")
    parser.add_argument("--force-drive", nargs="+", type=float, default=None,
                        metavar="STEP_S", help="add the multibody force drive's drift at "
                        "these SAP steps for --objects and --frequencies to --output")
    parser.add_argument("--trajectories", nargs="+", default=None, metavar="M_KG:K_N_M[:C]",
                        help="only print the disk's path under the force drive with these "
                        "housings (mass:mount stiffness) and by the cycle law")
    args = parser.parse_args()
    if args.trajectories:
        print_trajectories(args.frequencies, args.trajectories, args.seconds)
        return
    if args.stiffnesses:
        stiffness_sweep(args.stiffnesses, args.frequencies, args.seconds)
        return
    if args.replot or args.redo_cycle or args.force_drive:
        with open(args.output, encoding="utf-8") as f:
            results = json.load(f)
        if args.redo_cycle:
            redo_cycle_rows(results)
        if args.force_drive:
            force_drive_rows(results, args.objects, args.frequencies, args.force_drive)
        if args.redo_cycle or args.force_drive:
            with open(args.output, "w", encoding="utf-8") as f:
                json.dump(results, f, indent=1)
    else:
        results = run(args.objects, args.frequencies, args.seconds)
        with open(args.output, "w", encoding="utf-8") as f:
            json.dump(results, f, indent=1)
    plot(results, args.figure)
    print(f"wrote {args.output} and {args.figure}", file=sys.stderr)


if __name__ == "__main__":
    main()
