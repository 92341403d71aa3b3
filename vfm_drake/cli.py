"""The ``vfm-drake`` command line: one entry point, one subcommand per job.

Every subcommand prints a short summary to stdout and, with ``--json FILE``, writes its
results with every parameter it ran with (SI units). Bad input exits with status 2 and one
line on stderr naming the field and what is allowed.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile

from vfm_drake.errors import InputError


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line and exit status 2."""

    def error(self, message):
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        raise SystemExit(2)


def write_json_atomic(path: str, data: dict) -> None:
    """Writes ``data`` to ``path`` through a temporary file and a rename, so a reader never
    sees half a file and an existing file survives a failure."""
    directory = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=".json", dir=directory)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            json.dump(data, f, indent=2)
            f.write("\n")
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def _check_output_path(path: str | None, flag: str) -> None:
    if path is None:
        return
    directory = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(directory):
        raise InputError(f"{flag} {path}: directory {directory} does not exist")


def _finite(value: float, flag: str, allowed: str = "a finite number", *, low=None,
            high=None, low_open=False) -> float:
    ok = math.isfinite(value)
    if ok and low is not None:
        ok = value > low if low_open else value >= low
    if ok and high is not None:
        ok = value <= high
    if not ok:
        raise InputError(f"{flag} {value} is not allowed: must be {allowed}")
    return value


def _motor_args(args) -> None:
    _finite(args.frequency_hz, "--frequency-hz", "a finite number >= 0 (0 = off)", low=0)
    _finite(args.duty, "--duty", "in [0, 1]", low=0, high=1)
    _finite(args.pulse_period_s, "--pulse-period-s", "a finite number > 0", low=0,
            low_open=True)
    _finite(args.seconds, "--seconds", "a finite number > 0", low=0, low_open=True)


def _scenario_for(args):
    from vfm_drake.objects import get_object
    from vfm_drake.scenario import ObjectParams, load_scenario

    scenario = load_scenario(args.scenario)
    if args.object is not None:
        get_object(args.object)
        scenario.object = ObjectParams(name=args.object)
    if args.fidelity is not None:
        scenario.simulation.fidelity = args.fidelity
    if getattr(args, "resistance", None) is not None:
        scenario.simulation.averaged_resistance = args.resistance
    return scenario


def _progress_printer(args):
    """A one-line progress bar on stderr when it is a terminal, else nothing."""
    if args.quiet or not sys.stderr.isatty():
        return None

    def show(fraction):
        bar = "#" * int(30 * fraction)
        sys.stderr.write(f"\r[{bar:<30}] {100 * fraction:5.1f} %")
        if fraction >= 1.0:
            sys.stderr.write("\n")
        sys.stderr.flush()

    return show


def _say(args, text: str) -> None:
    if not args.quiet:
        print(text)


def cmd_drift(args) -> int:
    from vfm_drake.runs import drift_velocity_m_s, simulate_open_loop
    from vfm_drake.scenario import InitialState, scenario_as_dict, validate_scenario

    _motor_args(args)
    _check_output_path(args.json, "--json")
    scenario = _scenario_for(args)
    scenario.initial_state = InitialState()
    validate_scenario(scenario)
    result = simulate_open_loop(scenario=scenario, frequency_hz=args.frequency_hz,
                                duty_cycle=args.duty, pulse_period_s=args.pulse_period_s,
                                seconds=args.seconds, alpha_rad=0.0,
                                progress=_progress_printer(args))
    velocity_mm_s = 1e3 * drift_velocity_m_s(result)
    out = {
        "object": scenario.object.name,
        "frequency_hz": args.frequency_hz,
        "duty_cycle": args.duty,
        "pulse_period_s": args.pulse_period_s,
        "fidelity": scenario.simulation.fidelity,
        "seconds": args.seconds,
        "drift_velocity_mm_s": velocity_mm_s,
        "dropped": result.dropped,
        "wall_seconds": result.wall_seconds,
        "params": scenario_as_dict(scenario),
    }
    _say(args, f"{scenario.object.name} at {args.frequency_hz:g} Hz, duty {args.duty:g}, "
               f"{scenario.simulation.fidelity}: drift {velocity_mm_s:.3f} mm/s along +x"
               + (" (dropped)" if result.dropped else ""))
    if args.json:
        write_json_atomic(args.json, out)
    return 0


def cmd_simulate(args) -> int:
    from vfm_drake.runs import simulate_open_loop
    from vfm_drake.scenario import InitialState, scenario_as_dict, validate_scenario

    _motor_args(args)
    for flag in ("theta_deg", "phi0_deg", "psi0_deg", "psidot0_deg_s", "phidot0_deg_s"):
        _finite(getattr(args, flag), "--" + flag.replace("_", "-"))
    _finite(args.r0_mm, "--r0-mm", "a finite number >= 0", low=0)
    _check_output_path(args.json, "--json")
    scenario = _scenario_for(args)
    scenario.initial_state = InitialState(
        r_m=args.r0_mm * 1e-3, phi_rad=math.radians(args.phi0_deg),
        psi_rad=math.radians(args.psi0_deg), phidot_rad_s=math.radians(args.phidot0_deg_s),
        psidot_rad_s=math.radians(args.psidot0_deg_s),
        shaft_angle_rad=math.radians(args.phi0_deg + args.theta_deg))
    validate_scenario(scenario)
    result = simulate_open_loop(scenario=scenario, frequency_hz=args.frequency_hz,
                                duty_cycle=args.duty, pulse_period_s=args.pulse_period_s,
                                seconds=args.seconds, theta_rad=math.radians(args.theta_deg),
                                progress=_progress_printer(args))
    r, phi, psi = result.states[-1][:3]
    final = {"r_mm": 1e3 * r, "phi_deg": math.degrees(phi), "psi_deg": math.degrees(psi)}
    shown = {k: round(v, 6) + 0.0 for k, v in final.items()}  # no "-0.00" from noise
    out = {
        "object": scenario.object.name,
        "theta_deg": args.theta_deg,
        "frequency_hz": args.frequency_hz,
        "duty_cycle": args.duty,
        "pulse_period_s": args.pulse_period_s,
        "fidelity": scenario.simulation.fidelity,
        "final_state": final,
        "dropped": result.dropped,
        "sim_seconds": result.sim_seconds,
        "wall_seconds": result.wall_seconds,
        "params": scenario_as_dict(scenario),
    }
    _say(args, f"{scenario.object.name}, theta {args.theta_deg:g} deg, "
               f"{args.frequency_hz:g} Hz, {scenario.simulation.fidelity}: after "
               f"{result.sim_seconds:.3f} s r = {shown['r_mm']:.2f} mm, phi = "
               f"{shown['phi_deg']:.2f} deg, psi = {shown['psi_deg']:.2f} deg"
               + (", DROPPED" if result.dropped else "")
               + f" ({result.wall_seconds:.2f} s wall)")
    if args.json:
        write_json_atomic(args.json, out)
    return 0


def cmd_bench(args) -> int:
    from vfm_drake.benchmark import run_benchmark

    _check_output_path(args.json, "--json")
    out = run_benchmark(progress=None if args.quiet else lambda text: print(text))
    _say(args, f"cycle model    {out['cycle_realtime_factor']:8.1f} x real time\n"
               f"averaged model {out['averaged_realtime_factor']:8.1f} x real time\n"
               f"on {out['machine']['processor']} ({out['machine']['cpus']} cpus), "
               f"drake {out['machine']['drake']}")
    if args.json:
        write_json_atomic(args.json, out)
    return 0


def cmd_calibrate_averaged(args) -> int:
    from vfm_drake.calibration import calibrate_averaged, calibration_yaml
    from vfm_drake.scenario import load_scenario

    _check_output_path(args.output, "--output")
    scenario = load_scenario(args.scenario)
    printer = _progress_printer(args)
    calibration = calibrate_averaged(
        scenario.contact, scenario.erm, points=args.points, cycles=args.cycles,
        progress=(lambda i, n: printer(i / n)) if printer else None)
    text = calibration_yaml(calibration)
    directory = os.path.dirname(os.path.abspath(args.output))
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=".yaml", dir=directory)
    with os.fdopen(fd, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, args.output)
    _say(args, f"wrote {args.output}: {len(calibration.amplitude_ratio)} points")
    return 0


def _add_common(p, *, json_flag=True):
    p.add_argument("--scenario", metavar="FILE", default=None,
                   help="YAML scenario overriding the shipped default (see "
                        "vfm_drake/scenario.py for every field)")
    if json_flag:
        p.add_argument("--json", metavar="FILE", default=None,
                       help="write the results and parameters as JSON")
    p.add_argument("--quiet", action="store_true", help="print nothing but errors")


def _add_motor(p, *, frequency_default=None):
    if frequency_default is None:
        p.add_argument("--frequency-hz", type=float, required=True, metavar="F",
                       help="ERM frequency [Hz] (0 = off)")
    else:
        p.add_argument("--frequency-hz", type=float, default=frequency_default, metavar="F",
                       help=f"ERM frequency [Hz] (0 = off; default {frequency_default:g})")
    p.add_argument("--duty", type=float, default=1.0, metavar="D",
                   help="duty cycle of the pulsed drive, in [0, 1] (default 1: constant)")
    p.add_argument("--pulse-period-s", type=float, default=0.1, metavar="P",
                   help="period of the duty-cycle pulses [s] (default 0.1)")
    p.add_argument("--fidelity", choices=("cycle", "averaged"), default=None,
                   help="cycle-resolved or averaged model (default: the scenario's, cycle)")
    p.add_argument("--object", default=None, metavar="NAME",
                   help="catalogue object: disk, rectangle, card, ruler, phone "
                        "(default: the scenario's, disk)")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="vfm-drake", description=(
        "Simulate the Vibratory Finger Manipulator (VFM) of Binyamin et al. with Drake."))
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True

    p = sub.add_parser("drift", help="mean drift speed of an object from rest, shaft along +x",
                       description="The object starts at rest with its COM at the contact; "
                                   "the shaft stays along +x; reports the mean velocity "
                                   "along +x over the second half of the run [mm/s].")
    _add_motor(p)
    p.add_argument("--seconds", type=float, default=1.0, help="simulated time [s] (default 1)")
    _add_common(p)
    p.set_defaults(func=cmd_drift)

    p = sub.add_parser("simulate", help="open-loop run at a constant relative steering angle",
                       description="Open loop: the shaft starts at phi0 + theta and is kept "
                                   "at theta relative to the true r-hat (alpha = phi + theta, "
                                   "sampled every 10 ms) with the motor at a constant "
                                   "command.")
    _add_motor(p)
    p.add_argument("--theta-deg", type=float, required=True,
                   help="steering angle relative to r-hat [deg]")
    p.add_argument("--r0-mm", type=float, default=0.0, help="initial r [mm] (default 0)")
    p.add_argument("--phi0-deg", type=float, default=0.0, help="initial phi [deg] (default 0)")
    p.add_argument("--psi0-deg", type=float, default=0.0, help="initial psi [deg] (default 0)")
    p.add_argument("--psidot0-deg-s", type=float, default=0.0,
                   help="initial spin psidot [deg/s] (default 0)")
    p.add_argument("--phidot0-deg-s", type=float, default=0.0,
                   help="initial orbital rate phidot [deg/s] (default 0)")
    p.add_argument("--resistance", choices=("calibrated", "none"), default=None,
                   help="averaged model's resistance; none = exactly eqs. 11-13")
    p.add_argument("--seconds", type=float, default=2.0, help="simulated time [s] (default 2)")
    _add_common(p)
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("bench", help="simulated seconds per wall second of both fidelities",
                       description="Runs a 240 Hz translation of the disk in both "
                                   "fidelities and reports their real-time factors.")
    p.add_argument("--json", metavar="FILE", default=None, help="write the figures as JSON")
    p.add_argument("--quiet", action="store_true", help="print nothing but errors")
    p.set_defaults(func=cmd_bench)

    p = sub.add_parser("calibrate-averaged",
                       help="fit the averaged model's drift law from the cycle model",
                       description="Writes the averaged model's dimensionless drift and "
                                   "resistance table (vfm_drake/physics/averaged.py) for "
                                   "the scenario's friction coefficients.")
    p.add_argument("--output", metavar="FILE", required=True, help="table YAML to write")
    p.add_argument("--points", type=int, default=40, help="grid points (default 40)")
    p.add_argument("--cycles", type=int, default=300,
                   help="vibration cycles per run (default 300)")
    _add_common(p, json_flag=False)
    p.set_defaults(func=cmd_calibrate_averaged)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except InputError as e:
        sys.stderr.write(f"vfm-drake {args.command}: error: {e}\n")
        return 2


if __name__ == "__main__":
    sys.exit(main())
