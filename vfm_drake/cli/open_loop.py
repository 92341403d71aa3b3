"""Open-loop commands: ``drift``, ``simulate`` and ``calibrate-averaged``."""

from __future__ import annotations

import math

from vfm_drake.cli import arguments as a
from vfm_drake.cli import reporting as out
from vfm_drake.config.checks import Range
from vfm_drake.config.ranges import MAX_SIMULATED_S

# A drift is measured over the second half of a run from 10 ms samples: two at least.
DRIFT_SECONDS = Range(0.02, MAX_SIMULATED_S, "s", note="(two 10 ms samples measured)")
# The calibration's grid and runs (default 40 points of 300 cycles): ours, the mean over a
# run's second half needs ten cycles to be past the start; 1000 x 10000 is days of work.
POINTS = Range(2, 1000, integer=True)
CYCLES = Range(10, 10000, integer=True)
# The cycle model makes the calibration, whatever fidelity the scenario names.
_CALIBRATION_OVERRIDE = "{simulation: {fidelity: cycle}}"


def cmd_drift(args) -> int:
    """The object starts at rest with its COM at the contact; the shaft stays along +x;
    reports the mean velocity along +x over the second half of the run [mm/s]."""
    from vfm_drake.config import InitialState
    from vfm_drake.experiments.open_loop import drift_velocity_m_s

    out.check_outputs(args)
    scenario = a.scenario_from_args(args, initial_state=InitialState())
    result, meshcat = _run(args, scenario, alpha_rad=0.0)
    velocity_mm_s = 1e3 * drift_velocity_m_s(result)
    if math.isfinite(velocity_mm_s):
        drift = f"drift {velocity_mm_s:.3f} mm/s along +x"
    else:  # dropped before the second half held two samples
        drift, velocity_mm_s = "no drift measured", None
    out.say(args, f"{scenario.object.name} at {args.frequency_hz:g} Hz, duty {args.duty:g}, "
                  f"{scenario.simulation.fidelity}: {drift}"
                  + (f" (dropped after {result.sim_seconds:.3f} s)" if result.dropped else ""))
    _finish(args, meshcat, scenario, result, f"drift: {scenario.object.name}",
            seconds=args.seconds, drift_velocity_mm_s=velocity_mm_s)
    return 0


def cmd_simulate(args) -> int:
    """Open loop: the shaft starts at phi0 + theta and is kept at theta relative to the
    true r-hat (alpha = phi + theta, sampled every 10 ms) with the motor at a constant
    command. The start flags are shorthands for the scenario's initial_state fields."""
    out.check_outputs(args)
    theta = math.radians(args.theta_deg)
    scenario = a.scenario_from_args(args, initial_state=lambda loaded: _start(args, loaded,
                                                                              theta))
    result, meshcat = _run(args, scenario, theta_rad=theta)
    r, phi, psi = result.states[-1][:3]
    final = {"r_mm": 1e3 * r, "phi_deg": math.degrees(phi), "psi_deg": math.degrees(psi)}
    shown = {k: round(v, 6) + 0.0 for k, v in final.items()}  # no "-0.00" from noise
    out.say(args, f"{scenario.object.name}, theta {args.theta_deg:g} deg, "
                  f"{args.frequency_hz:g} Hz, {scenario.simulation.fidelity}: after "
                  f"{result.sim_seconds:.3f} s r = {shown['r_mm']:.2f} mm, phi = "
                  f"{shown['phi_deg']:.2f} deg, psi = {shown['psi_deg']:.2f} deg"
                  + (", DROPPED" if result.dropped else "")
                  + f" ({result.wall_seconds:.2f} s wall)")
    _finish(args, meshcat, scenario, result,
            f"simulate: {scenario.object.name}, theta {args.theta_deg:g} deg",
            theta_deg=args.theta_deg, final_state=final, sim_seconds=result.sim_seconds)
    return 0


def _start(args, loaded, theta_rad: float):
    """simulate's initial state: the scenario's, with the start flags given replacing its
    fields, and the shaft at phi0 + theta."""
    def scaled(value, factor):
        return None if value is None else factor * value

    start = a.replaced(loaded, r_m=scaled(args.r0_mm, 1e-3),
                       phi_rad=scaled(args.phi0_deg, math.pi / 180),
                       psi_rad=scaled(args.psi0_deg, math.pi / 180),
                       phidot_rad_s=scaled(args.phidot0_deg_s, math.pi / 180),
                       psidot_rad_s=scaled(args.psidot0_deg_s, math.pi / 180))
    return a.replaced(start, shaft_angle_rad=start.phi_rad + theta_rad)


def _run(args, scenario, **steering):
    from vfm_drake.experiments.open_loop import simulate_open_loop

    meshcat = out.open_replay(args)
    result = simulate_open_loop(scenario=scenario, frequency_hz=args.frequency_hz,
                                duty_cycle=args.duty, pulse_period_s=args.pulse_period_s,
                                seconds=args.seconds, progress=out.progress_printer(args),
                                meshcat=meshcat, **steering)
    out.verbose_speed(args, result.sim_seconds, result.wall_seconds)
    return result, meshcat


def _finish(args, meshcat, scenario, result, title: str, **fields) -> None:
    """The JSON of an open-loop run (the command, ``fields``, the outcome, every parameter)
    and its plot and replay."""
    out.write_outputs(args, scenario=scenario, data={
        "object": scenario.object.name, "frequency_hz": args.frequency_hz,
        "duty_cycle": args.duty, "pulse_period_s": args.pulse_period_s,
        "fidelity": scenario.simulation.fidelity, **fields, "dropped": result.dropped,
        "wall_seconds": result.wall_seconds})
    out.finish_replay(args, meshcat, times=result.times, states=result.states,
                      scenario=scenario, title=f"{title}, {args.frequency_hz:g} Hz, duty "
                                                 f"{args.duty:g}, "
                                                 f"{scenario.simulation.fidelity}")


def cmd_calibrate_averaged(args) -> int:
    """Writes the averaged model's dimensionless drift and resistance table
    (vfm_drake/physics/averaged.py) for the scenario's friction coefficients (and, with
    contact.normal_model compliant, for its object: --object)."""
    from vfm_drake.io import write_text
    from vfm_drake.physics.averaged_calibration import calibrate_averaged, calibration_yaml

    out.check_outputs(args)
    scenario = a.scenario_from_args(args, overrides=[_CALIBRATION_OVERRIDE])
    printer = out.progress_printer(args)
    from vfm_drake.config.objects import thin_object_from_params

    calibration = calibrate_averaged(
        scenario.contact, scenario.erm, points=args.points, cycles=args.cycles,
        progress=(lambda i, n: printer(i / n)) if printer else None,
        thin_object=thin_object_from_params(scenario.object))
    write_text(args.output, calibration_yaml(calibration))
    out.say(args, f"wrote {args.output}: {len(calibration.amplitude_ratio)} points")
    return 0


def register(sub) -> None:
    p = a.command(sub, "drift", cmd_drift,
                  help="mean drift speed of an object from rest, shaft along +x")
    a.add_motor(p)
    a.option(p, "--seconds", DRIFT_SECONDS, "simulated time [s] (default 1)", default=1.0)
    _add_open_loop_common(p)

    p = a.command(sub, "simulate", cmd_simulate,
                  help="open-loop run at a constant relative steering angle")
    a.add_motor(p)
    a.option(p, "--theta-deg", a.ANGLE_DEG, "steering angle relative to r-hat [deg]",
             required=True)
    for flag, field, what, allowed in (
            ("--r0-mm", "r_m", "initial r [mm]", a.R_MM),
            ("--phi0-deg", "phi_rad", "initial phi [deg]", a.ANGLE_DEG),
            ("--psi0-deg", "psi_rad", "initial psi [deg]", a.ANGLE_DEG),
            ("--psidot0-deg-s", "psidot_rad_s", "initial spin psidot [deg/s]", a.RATE_DEG_S),
            ("--phidot0-deg-s", "phidot_rad_s", "initial orbital rate phidot [deg/s]",
             a.RATE_DEG_S)):
        a.option(p, flag, allowed, f"{what}; shorthand for initial_state.{field} (default: "
                 "the scenario's, 0)", default=None)
    a.add_seconds(p, 2.0, "simulated time [s] (default 2)")
    _add_open_loop_common(p)

    p = a.command(sub, "calibrate-averaged", cmd_calibrate_averaged,
                  help="fit the averaged model's drift law from the cycle model")
    p.add_argument("--output", metavar="FILE", required=True, help="table YAML to write")
    a.option(p, "--points", POINTS, "grid points (default 40)", default=40)
    a.option(p, "--cycles", CYCLES, "vibration cycles per run (default 300)", default=300)
    a.add_object(p)
    a.add_scenario(p)
    a.add_verbosity(p)


def _add_open_loop_common(p) -> None:
    a.add_fidelity(p, choices=("cycle", "averaged", "multibody"))
    a.add_object(p)
    a.add_scenario(p)
    a.add_outputs(p, plot="r, phi, psi against time and the COM path", replay=True)
