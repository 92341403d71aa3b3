"""Calibration commands: ``probe`` (the probe protocol, recorded as an LCM log) and
``identify`` (scenario fields fitted to a probe log); docs/calibration.md."""

from __future__ import annotations

from vfm_drake.cli import arguments as a
from vfm_drake.cli import reporting as out
from vfm_drake.config.checks import Range
from vfm_drake.errors import InputError

# least_squares' function evaluations (each a simulation of every segment).
EVALUATIONS = Range(1, 1000, integer=True)


def cmd_probe(args) -> int:
    """Runs the probe protocol open loop (drifts at several frequencies and directions,
    with and without duty pulses, ERM bursts, motor-off and vibrating shaft strokes,
    steering steps, each segment after a motor-off rest, the object brought back towards
    O after each drift) and records it as an LCM log: the commands, the status, the pose
    estimates and the segment markers. Simulated by default (from the scenario's
    initial_state, the object at O); --hardware runs it on the hardware station over LCM
    (the driver or `vfm-drake sil` on the other end), paced to the wall clock, the motor
    off when it ends, however it ends."""
    from vfm_drake.calibration.probe import run_probe
    from vfm_drake.station import HardwareConfig

    if args.log is None:
        raise InputError("--log is required: the probe's record is its log")
    out.check_outputs(args)
    scenario = a.scenario_from_args(args)
    config = HardwareConfig(lcm_url=a.lcm_url_from_arg(args.lcm_url)) if args.hardware \
        else None
    if args.hardware:
        from vfm_drake.hardware.lcm_url import check_lcm_url

        check_lcm_url(config.lcm_url)
    result = run_probe(scenario=scenario, log_path=args.log, protocol=args.protocol,
                       hardware=args.hardware, hardware_config=config,
                       progress=out.progress_printer(args))
    where = "hardware" if args.hardware else f"simulation ({scenario.simulation.fidelity})"
    status = "complete" if result.completed else (
        "DROPPED: incomplete" if result.dropped else "stopped early: incomplete")
    out.say(args, f"probe {result.protocol} on {where}: {result.segments} segments, "
                  f"{result.seconds:.1f} s, {result.messages} messages to {args.log} "
                  f"({status}; {result.wall_seconds:.1f} s wall)")
    out.write_outputs(args, data={**vars(result), "log": args.log}, scenario=scenario)
    return 0 if result.completed else 1


def cmd_identify(args) -> int:
    """Fits the named scenario fields (dotted, e.g. erm.eccentric_moment_kg_m,
    contact.static_friction) to a probe log by least squares: each segment re-simulated
    from its recorded start with its recorded commands against its recorded poses.
    Prints each estimate with its 95 % interval, the flat directions the log cannot tell
    apart and each segment's residual; writes the fitted scenario (--output, for any
    command's --scenario) and, with --plot, measured against predicted."""
    from vfm_drake.calibration.identify import check_fidelity, check_fields, identify
    from vfm_drake.calibration.probe_log import read_probe_log
    from vfm_drake.calibration.report import estimates_text, fit_figure, write_fitted_scenario

    out.check_outputs(args)
    scenario = a.scenario_from_args(args)
    fields = check_fields([f.strip() for f in args.params.split(",")], scenario)
    check_fidelity(fields, scenario)
    log = read_probe_log(args.log_file)
    printer = (lambda line: out.verbose(args, line)) if args.verbose else None
    result = identify(log=log, scenario=scenario, fields=fields, workers=args.workers,
                      max_evaluations=args.max_evaluations, progress=printer)
    write_fitted_scenario(args.output, result, args.log_file)
    lines = [f"identify {args.log_file} ({log.protocol}, {len(log.segments)} segments, "
             f"{scenario.simulation.fidelity}): cost {result.cost_start:.4g} -> "
             f"{result.cost_fitted:.4g} in {result.evaluations} simulations",
             estimates_text(result)]
    lines += [f"  segment {row['index']:2d} {row['name']}: RMS {row['rms_start']:.2f} -> "
              f"{row['rms_fitted']:.2f} sigma" for row in result.segments]
    lines.append(f"wrote {args.output}")
    shown = [f"{e.field} = {e.value:.4g}" for e in result.estimates]
    title = f"{args.log_file}\n" + "\n".join(", ".join(shown[i:i + 3])
                                              for i in range(0, len(shown), 3))
    return out.report(args, "\n".join(lines), data={**result.summary(),
                                                     "log": args.log_file},
                      scenario=result.scenario,
                      figure=lambda: fit_figure(result, title=title))


def register(sub) -> None:
    p = a.command(sub, "probe", cmd_probe,
                  help="run the calibration probe protocol and record its LCM log")
    p.add_argument("--hardware", action="store_true",
                   help="run on the hardware station over LCM (driver or sil)")
    p.add_argument("--protocol", choices=("full", "short"), default="full",
                   help="the full protocol (about 2 minutes) or the short one (half a "
                        "minute) (default full)")
    a.add_object(p)
    a.add_fidelity(p)
    a.add_lcm(p)
    a.add_scenario(p)
    a.add_outputs(p)

    p = a.command(sub, "identify", cmd_identify,
                  help="fit scenario fields to a probe log")
    p.add_argument("log_file", metavar="LOG", help="the probe's LCM log")
    p.add_argument("--params", required=True, metavar="FIELD[,FIELD...]",
                   help="dotted scenario fields to fit, e.g. erm.eccentric_moment_kg_m,"
                        "contact.static_friction,contact.kinetic_friction,"
                        "contact.grip_force_n,contact.contact_patch_radius_m")
    p.add_argument("--output", metavar="FILE", required=True,
                   help="the fitted scenario YAML to write")
    a.option(p, "--workers", a.WORKERS, "processes simulating in parallel (default 1)",
             default=1)
    a.option(p, "--max-evaluations", EVALUATIONS, "least_squares' evaluations at most, "
             "its restarts included (default 30)", default=30)
    a.add_object(p)
    a.add_fidelity(p)
    a.add_scenario(p)
    a.add_outputs(p, plot="measured against predicted poses, segment by segment")

