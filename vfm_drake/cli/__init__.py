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


def _check_output_paths(args, *names) -> None:
    for name in names:
        _check_output_path(getattr(args, name), "--" + name)


def _write_csv(path: str, fields, rows) -> None:
    """Rows (dicts) as a CSV with a header, written atomically."""
    import csv
    import io

    from vfm_drake.io import write_atomic

    text = io.StringIO()
    writer = csv.DictWriter(text, fieldnames=fields)
    writer.writeheader()
    writer.writerows(rows)
    write_atomic(path, lambda f: f.write(text.getvalue()), binary=False)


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
    from vfm_drake.config import ObjectParams, load_scenario
    from vfm_drake.config.objects import get_object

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


def _verbose(args, text: str) -> None:
    """Diagnostics (parameters, timing) on stderr, with --verbose only."""
    if getattr(args, "verbose", False):
        sys.stderr.write(text.rstrip("\n") + "\n")


def _verbose_params(args, scenario) -> None:
    if getattr(args, "verbose", False):
        from vfm_drake.config import scenario_as_dict

        _verbose(args, "parameters: " + json.dumps(scenario_as_dict(scenario), indent=2))


def _visual_start(args):
    """The Meshcat a run draws on, or None: --meshcat's live server (its URL printed even
    with --quiet, since it was asked for) or, for --html alone, a silent one."""
    from vfm_drake.visualization.outputs import open_meshcat

    _check_output_path(args.html, "--html")
    _check_output_path(args.plot, "--plot")
    if args.meshcat:
        meshcat = open_meshcat(args.meshcat_port)
        print(f"Meshcat: {meshcat.web_url()}", flush=True)
        return meshcat
    if args.html:
        return open_meshcat(0)
    return None


def _visual_finish(args, meshcat, *, times, states, scenario, title, goal=None,
                   phases=()) -> None:
    """--html and --plot files, then, with --meshcat, serve the scene until Ctrl+C."""
    if args.html:
        from vfm_drake.visualization.outputs import write_html_atomic

        write_html_atomic(meshcat, args.html)
        _say(args, f"wrote {args.html}")
    if args.plot:
        from vfm_drake.config.objects import thin_object_from_params
        from vfm_drake.visualization.plots import plot_state_trajectory, save_figure

        save_figure(plot_state_trajectory(
            times, states, goal=goal, phases=phases, title=title,
            outline_B=thin_object_from_params(scenario.object).outline_B), args.plot)
        _say(args, f"wrote {args.plot}")
    if args.meshcat:
        from vfm_drake.visualization.outputs import serve_until_interrupted

        print(f"Meshcat is serving the run at {meshcat.web_url()} (replay it from the "
              "Animation controls); press Ctrl+C to quit", flush=True)
        serve_until_interrupted()


def _open_loop_json(args, scenario, result, **fields) -> dict:
    """The JSON of an open-loop run (drift, simulate): the command, ``fields``, the
    outcome and every parameter; also reports the speed with --verbose."""
    from vfm_drake.config import scenario_as_dict

    _verbose(args, f"{result.sim_seconds:.3f} s simulated in {result.wall_seconds:.3f} s "
                   f"wall ({result.sim_seconds / result.wall_seconds:.1f} x real time)")
    return {"object": scenario.object.name, "frequency_hz": args.frequency_hz,
            "duty_cycle": args.duty, "pulse_period_s": args.pulse_period_s,
            "fidelity": scenario.simulation.fidelity, **fields, "dropped": result.dropped,
            "wall_seconds": result.wall_seconds, "params": scenario_as_dict(scenario)}


def cmd_drift(args) -> int:
    from vfm_drake.config import InitialState, validate_scenario
    from vfm_drake.experiments.open_loop import drift_velocity_m_s, simulate_open_loop

    _motor_args(args)
    _check_output_path(args.json, "--json")
    scenario = _scenario_for(args)
    scenario.initial_state = InitialState()
    validate_scenario(scenario)
    _verbose_params(args, scenario)
    meshcat = _visual_start(args)
    result = simulate_open_loop(scenario=scenario, frequency_hz=args.frequency_hz,
                                duty_cycle=args.duty, pulse_period_s=args.pulse_period_s,
                                seconds=args.seconds, alpha_rad=0.0,
                                progress=_progress_printer(args), meshcat=meshcat)
    velocity_mm_s = 1e3 * drift_velocity_m_s(result)
    out = _open_loop_json(args, scenario, result, seconds=args.seconds,
                          drift_velocity_mm_s=velocity_mm_s)
    _say(args, f"{scenario.object.name} at {args.frequency_hz:g} Hz, duty {args.duty:g}, "
               f"{scenario.simulation.fidelity}: drift {velocity_mm_s:.3f} mm/s along +x"
               + (" (dropped)" if result.dropped else ""))
    if args.json:
        write_json_atomic(args.json, out)
    _visual_finish(args, meshcat, times=result.times, states=result.states, scenario=scenario,
                   title=f"drift: {scenario.object.name}, {args.frequency_hz:g} Hz, "
                         f"duty {args.duty:g}, {scenario.simulation.fidelity}")
    return 0


def cmd_simulate(args) -> int:
    from vfm_drake.config import InitialState, validate_scenario
    from vfm_drake.experiments.open_loop import simulate_open_loop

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
    _verbose_params(args, scenario)
    meshcat = _visual_start(args)
    result = simulate_open_loop(scenario=scenario, frequency_hz=args.frequency_hz,
                                duty_cycle=args.duty, pulse_period_s=args.pulse_period_s,
                                seconds=args.seconds, theta_rad=math.radians(args.theta_deg),
                                progress=_progress_printer(args), meshcat=meshcat)
    r, phi, psi = result.states[-1][:3]
    final = {"r_mm": 1e3 * r, "phi_deg": math.degrees(phi), "psi_deg": math.degrees(psi)}
    shown = {k: round(v, 6) + 0.0 for k, v in final.items()}  # no "-0.00" from noise
    out = _open_loop_json(args, scenario, result, theta_deg=args.theta_deg,
                          final_state=final, sim_seconds=result.sim_seconds)
    _say(args, f"{scenario.object.name}, theta {args.theta_deg:g} deg, "
               f"{args.frequency_hz:g} Hz, {scenario.simulation.fidelity}: after "
               f"{result.sim_seconds:.3f} s r = {shown['r_mm']:.2f} mm, phi = "
               f"{shown['phi_deg']:.2f} deg, psi = {shown['psi_deg']:.2f} deg"
               + (", DROPPED" if result.dropped else "")
               + f" ({result.wall_seconds:.2f} s wall)")
    if args.json:
        write_json_atomic(args.json, out)
    _visual_finish(args, meshcat, times=result.times, states=result.states, scenario=scenario,
                   title=f"simulate: {scenario.object.name}, theta {args.theta_deg:g} deg, "
                         f"{args.frequency_hz:g} Hz, {scenario.simulation.fidelity}")
    return 0


def cmd_bench(args) -> int:
    from vfm_drake.experiments.benchmark import format_benchmark, run_benchmark

    _check_output_path(args.json, "--json")
    if args.trials < 0 or args.workers < 1:
        raise InputError(f"--trials {args.trials} --workers {args.workers} is not allowed: "
                         "must be integers >= 0 and >= 1")
    out = run_benchmark(trials=args.trials, workers=args.workers,
                        progress=None if args.quiet else lambda text: print(text))
    _verbose(args, "figures: " + json.dumps(out, indent=2))
    _say(args, format_benchmark(out))
    if args.json:
        write_json_atomic(args.json, out)
    return 0


def cmd_calibrate_averaged(args) -> int:
    from vfm_drake.config import load_scenario
    from vfm_drake.physics.averaged_calibration import calibrate_averaged, calibration_yaml

    _check_output_path(args.output, "--output")
    scenario = load_scenario(args.scenario)
    _verbose_params(args, scenario)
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


def _pose_arg(values, flag):
    """(r [m], phi [rad], psi [rad]) from R_MM PHI_DEG PSI_DEG."""
    r_mm, phi_deg, psi_deg = (_finite(v, flag, "three finite numbers R_MM PHI_DEG PSI_DEG")
                              for v in values)
    return (1e-3 * r_mm, math.radians(phi_deg), math.radians(psi_deg))


def _controller_args(args, scenario):
    if args.translation is not None:
        scenario.controller.translation = args.translation
    if args.camera is not None:
        scenario.camera.mode = args.camera
    if args.kick is not None:
        scenario.controller.kick_short_way = args.kick == "short"
    if args.seed is not None:
        scenario.camera.seed = args.seed
    if args.timeout_s is not None:
        scenario.controller.timeout_s = _finite(args.timeout_s, "--timeout-s",
                                                "a finite number > 0", low=0, low_open=True)


def cmd_manipulate(args) -> int:
    from vfm_drake.config import InitialState, scenario_as_dict, validate_scenario
    from vfm_drake.config.objects import thin_object_from_params
    from vfm_drake.physics.workspace import check_pose
    from vfm_drake.trial import run_manipulation

    _check_output_path(args.json, "--json")
    scenario = _scenario_for(args)
    _controller_args(args, scenario)
    goal = _pose_arg(args.goal, "--goal")
    start = _pose_arg(args.start, "--start")
    thin_object = thin_object_from_params(scenario.object)
    check_pose(start, "--start", scenario, thin_object)
    check_pose(goal, "--goal", scenario, thin_object)
    scenario.initial_state = InitialState(r_m=start[0], phi_rad=start[1], psi_rad=start[2])
    validate_scenario(scenario)
    _verbose_params(args, scenario)
    if args.hardware:
        return _manipulate_hardware(args, scenario, goal)
    meshcat = _visual_start(args)
    result = run_manipulation(scenario=scenario, goal=goal, progress=_progress_printer(args),
                              meshcat=meshcat)
    _verbose(args, f"{result.sim_seconds:.3f} s simulated in {result.wall_seconds:.3f} s "
                   f"wall ({result.sim_seconds / result.wall_seconds:.1f} x real time)")
    out = result.summary()
    out["params"] = scenario_as_dict(scenario)
    _say(args, f"{scenario.object.name} to r = {args.goal[0]:g} mm, phi = {args.goal[1]:g} "
               f"deg, psi = {args.goal[2]:g} deg: {result.reason} after "
               f"{result.sim_seconds:.1f} s; error {out['position_error_mm']:.2f} mm, "
               f"{out['orientation_error_deg']:.2f} deg ({result.wall_seconds:.1f} s wall)")
    if args.json:
        write_json_atomic(args.json, out)
    from vfm_drake.control.phases import Phase
    from vfm_drake.visualization.plots import phase_segments

    _visual_finish(args, meshcat, times=result.times, states=result.states, scenario=scenario,
                   goal=goal, phases=phase_segments(result.times, result.phases, Phase),
                   title=f"manipulate: {scenario.object.name}, {result.reason}")
    return 0


def _manipulate_hardware(args, scenario, goal) -> int:
    from vfm_drake.config import scenario_as_dict
    from vfm_drake.hardware.hardware_manipulation import run_hardware_manipulation
    from vfm_drake.station.hardware import HardwareConfig

    if args.meshcat or args.html or args.plot:
        raise InputError("--meshcat/--html/--plot are not allowed with --hardware: "
                         "there is no ground truth to draw")
    _check_output_path(args.log, "--log")
    result = run_hardware_manipulation(
        scenario=scenario, goal=goal,
        config=HardwareConfig(lcm_url=_lcm_url_arg(args.lcm_url)),
        log_file=args.log or "", progress=_progress_printer(args))
    out = result.summary()
    out["state_source"] = "estimate (hardware: no ground truth; errors are estimated)"
    out["hardware"] = {"lcm_url": args.lcm_url, "log": args.log}
    out["params"] = scenario_as_dict(scenario)
    _say(args, f"hardware: {scenario.object.name} to r = {args.goal[0]:g} mm: "
               f"{result.reason} after {result.wall_seconds:.1f} s; estimated error "
               f"{out['position_error_mm']:.2f} mm, {out['orientation_error_deg']:.2f} deg")
    if args.json:
        write_json_atomic(args.json, out)
    return 0


def cmd_sil(args) -> int:
    from vfm_drake.config import InitialState, scenario_as_dict, validate_scenario
    from vfm_drake.hardware.sil import run_sil

    _check_output_paths(args, "json", "log")
    scenario = _scenario_for(args)
    start = _pose_arg(args.start, "--start")
    scenario.initial_state = InitialState(r_m=start[0], phi_rad=start[1], psi_rad=start[2],
                                          shaft_angle_rad=start[1] + math.pi)
    scenario.camera.mode = "rendered"
    validate_scenario(scenario)
    if args.seconds is not None:
        _finite(args.seconds, "--seconds", "a finite number > 0", low=0, low_open=True)
    summary = run_sil(scenario=scenario, lcm_url=_lcm_url_arg(args.lcm_url),
                      duration_s=args.seconds, log_file=args.log or "",
                      ready=lambda: print("vfm-drake sil: running", flush=True))
    summary["params"] = scenario_as_dict(scenario)
    r, phi, psi = summary["final_state"][:3]
    _say(args, f"sil stopped after {summary['sim_seconds']:.1f} s simulated "
               f"({summary['real_time_factor']:.2f} x real time): r = {1e3 * r:.2f} mm, "
               f"phi = {math.degrees(phi):.1f} deg, psi = {math.degrees(psi):.1f} deg")
    if args.json:
        write_json_atomic(args.json, summary)
    return 0


def cmd_camera(args) -> int:
    from vfm_drake.hardware.camera_publisher import run_camera_publisher
    from vfm_drake.hardware.camera_source import open_video_capture

    _check_output_paths(args, "json", "log")
    _finite(args.frame_rate_hz, "--frame-rate-hz", "in (0, 1000]", low=0, high=1000,
            low_open=True)
    open_video_capture(args.device).release()
    summary = run_camera_publisher(device=args.device, lcm_url=_lcm_url_arg(args.lcm_url),
                                   frame_rate_hz=args.frame_rate_hz,
                                   duration_s=args.seconds, log_file=args.log or "",
                                   ready=lambda: print("vfm-drake camera: running",
                                                       flush=True))
    _say(args, f"camera: {summary['frames_published']} frames in {summary['seconds']:.1f} s "
               f"({summary['rate_hz']:.1f} Hz)")
    if args.json:
        write_json_atomic(args.json, summary)
    return 0


def cmd_sweep_frequency(args) -> int:
    from vfm_drake.config import scenario_as_dict, validate_scenario
    from vfm_drake.experiments.sweep import CSV_FIELDS, plot_sweep, sweep_frequency

    _check_output_paths(args, "json", "csv", "plot")
    for f in args.frequencies_hz:
        _finite(f, "--frequencies-hz", "finite numbers >= 0", low=0)
    _finite(args.duty, "--duty", "in (0, 1]", low=0, high=1, low_open=True)
    scenario = _scenario_for(args)
    validate_scenario(scenario)
    _verbose_params(args, scenario)
    rows = sweep_frequency(scenario=scenario, frequencies_hz=args.frequencies_hz,
                           duty_cycle=args.duty, pulse_period_s=scenario.controller.pulse_period_s,
                           drift_seconds=args.drift_seconds,
                           rotation_seconds=args.rotation_seconds,
                           progress=_progress_printer(args))
    for row in rows:
        _say(args, f"{row['frequency_hz']:6.0f} Hz: drift {row['drift_mm_s']:7.2f} mm/s "
                   f"(duty {args.duty:g}: {row['drift_duty_mm_s']:6.2f}), rotation "
                   f"{row['rotation_deg_s']:8.2f} deg/s at r = {row['mean_r_mm']:.2f} mm")
    if args.json:
        write_json_atomic(args.json, {"object": scenario.object.name,
                                      "fidelity": scenario.simulation.fidelity,
                                      "duty_cycle": args.duty, "rows": rows,
                                      "params": scenario_as_dict(scenario)})
    if args.csv:
        _write_csv(args.csv, CSV_FIELDS, rows)
    if args.plot:
        from vfm_drake.visualization.plots import save_figure

        save_figure(plot_sweep(rows, title=f"{scenario.object.name}, "
                                           f"{scenario.simulation.fidelity} model"), args.plot)
    return 0


def cmd_cyclic(args) -> int:
    from vfm_drake.config import scenario_as_dict, validate_scenario
    from vfm_drake.control.phases import Phase
    from vfm_drake.experiments.cyclic import CSV_FIELDS, run_cyclic

    _check_output_paths(args, "json", "csv", "plot")
    if args.trials < 1:
        raise InputError(f"--trials {args.trials} is not allowed: must be an integer >= 1")
    _finite(args.seconds, "--seconds", "a finite number > 0", low=0, low_open=True)
    scenario = _scenario_for(args)
    validate_scenario(scenario)
    _verbose_params(args, scenario)
    summary, rows, first = run_cyclic(scenario=scenario, trials=args.trials,
                                      seed=args.seed or 0, seconds=args.seconds,
                                      progress=_progress_printer(args))
    summary["params"] = scenario_as_dict(scenario)
    _say(args, f"{summary['object']}: the cyclic motion at r_c = "
               f"{summary['cyclic_radius_mm']:.2f} mm sustained in {summary['sustained']} of "
               f"{summary['trials']} trials (three turns within 15 % of r_c)")
    if args.json:
        write_json_atomic(args.json, {**summary, "rows": rows})
    if args.csv:
        _write_csv(args.csv, CSV_FIELDS, rows)
    if args.plot:
        from vfm_drake.config.objects import thin_object_from_params
        from vfm_drake.visualization.plots import phase_segments, plot_state_trajectory, save_figure

        save_figure(plot_state_trajectory(
            first.times, first.states, outline_B=thin_object_from_params(
                scenario.object).outline_B,
            phases=phase_segments(first.times, first.phases, Phase),
            title=f"cyclic motion, trial 0: {scenario.object.name}"), args.plot)
    return 0


def cmd_tasks(args) -> int:
    from vfm_drake.config import scenario_as_dict, validate_scenario
    from vfm_drake.experiments.tasks import CSV_FIELDS, run_tasks

    _check_output_paths(args, "json", "csv")
    if args.trials < 1:
        raise InputError(f"--trials {args.trials} is not allowed: must be an integer >= 1")
    scenario = _scenario_for(args)
    validate_scenario(scenario)
    _verbose_params(args, scenario)
    summary, rows = run_tasks(scenario=scenario, trials=args.trials, seed=args.seed or 0,
                              progress=_progress_printer(args))
    for name, result in summary.items():
        _say(args, f"{name:6s} success {100 * result['success_rate']:5.1f} % of "
                   f"{result['trials']}, max r_c {result['max_r_c_mm']:.1f} mm")
    if args.json:
        write_json_atomic(args.json, {**summary, "params": scenario_as_dict(scenario)})
    if args.csv:
        _write_csv(args.csv, CSV_FIELDS, rows)
    return 0


def cmd_campaign(args) -> int:
    from vfm_drake.config import scenario_as_dict, validate_scenario
    from vfm_drake.experiments.campaign import run_campaign

    _check_output_paths(args, "json", "csv", "plot")
    if args.trials < 1:
        raise InputError(f"--trials {args.trials} is not allowed: must be an integer >= 1")
    if args.workers < 1:
        raise InputError(f"--workers {args.workers} is not allowed: must be an integer >= 1")
    scenario = _scenario_for(args)
    _controller_args(args, scenario)
    validate_scenario(scenario)
    _verbose_params(args, scenario)
    summary, rows = run_campaign(scenario=scenario, trials=args.trials, seed=args.seed or 0,
                              workers=args.workers, csv_path=args.csv,
                              progress=_progress_printer(args))
    summary["params"] = scenario_as_dict(scenario)
    _say(args, f"{summary['object']}, {summary['translation']} translation, "
               f"{summary['trials']} trials: position error "
               f"{summary['position_error_mm']['mean']:.2f} +- "
               f"{summary['position_error_mm']['std']:.2f} mm, orientation error "
               f"{summary['orientation_error_deg']['mean']:.2f} +- "
               f"{summary['orientation_error_deg']['std']:.2f} deg, success "
               f"{100 * summary['success_rate']:.0f} %, dropped {summary['dropped']}")
    if args.json:
        write_json_atomic(args.json, summary)
    if args.plot:
        from vfm_drake.visualization.plots import plot_error_histograms, save_figure

        save_figure(plot_error_histograms(
            {"position error [mm]": [row["position_error_mm"] for row in rows],
             "orientation error [deg]": [row["orientation_error_deg"] for row in rows]},
            tolerances={
                "position error [mm]": 1e3 * scenario.controller.position_tolerance_m,
                "orientation error [deg]": math.degrees(
                    scenario.controller.orientation_tolerance_rad)},
            title=f"campaign: {summary['object']}, {summary['translation']} translation, "
                  f"{summary['trials']} trials"), args.plot)
        _say(args, f"wrote {args.plot}")
    return 0


def _add_controller(p):
    p.add_argument("--translation", choices=("duty", "constant"), default=None,
                   help="translation drive: the pulsed Omega(t) (50 %% of 0.1 s at 240 Hz) "
                        "or a constant 240 Hz (default: the scenario's, duty)")
    p.add_argument("--camera", choices=("rendered", "pose_noise"), default=None,
                   help="rendered ArUco camera or the pose_noise model (default: the "
                        "scenario's, pose_noise)")
    p.add_argument("--kick", choices=("short", "same"), default=None,
                   help="kick so the object turns the short way, or always the same way as "
                        "the paper (default: the scenario's, short)")
    p.add_argument("--seed", type=int, default=None, help="random seed (default 0)")
    p.add_argument("--timeout-s", type=float, default=None,
                   help="give up after this long [s] (default: the scenario's, 120)")


def cmd_perception_check(args) -> int:
    from vfm_drake.config import ObjectParams, load_scenario, scenario_as_dict, validate_scenario
    from vfm_drake.config.objects import get_object
    from vfm_drake.experiments.perception_check import perception_check

    if args.frames < 1 or args.frames > 100000:
        raise InputError(f"--frames {args.frames} is not allowed: must be in [1, 100000]")
    if args.save_frame is not None and not args.save_frame.lower().endswith(".png"):
        raise InputError(f"--save-frame {args.save_frame} is not allowed: must end in .png")
    _check_output_path(args.json, "--json")
    _check_output_path(args.save_frame, "--save-frame")
    scenario = load_scenario(args.scenario)
    if args.object is not None:
        get_object(args.object)
        scenario.object = ObjectParams(name=args.object)
        validate_scenario(scenario)
    printer = _progress_printer(args)
    out = perception_check(scenario=scenario, frames=args.frames, seed=args.seed,
                           save_frame=args.save_frame, progress=printer)
    out = {"object": scenario.object.name, **out, "seed": args.seed,
           "params": scenario_as_dict(scenario)}
    pos, ori, ms = out["position_error_mm"], out["orientation_error_deg"], out["ms_per_frame"]
    text = (f"{scenario.object.name}: marker detected in {out['detected']} of "
            f"{out['frames']} frames")
    if out["detected"]:
        text += (f"; position error {pos['mean']:.2f} +- {pos['std']:.2f} mm (max "
                 f"{pos['max']:.2f}), orientation error {ori['mean']:.2f} +- "
                 f"{ori['std']:.2f} deg (max {ori['max']:.2f})")
    text += f"; {ms['render']:.1f} ms render, {ms['estimate']:.1f} ms estimate per frame"
    _say(args, text)
    if args.json:
        write_json_atomic(args.json, out)
    return 0


def _lcm_url_arg(url: str) -> str:
    """Refuses LCM URLs that could leave this host: memq://, or udpm:// with ttl=0."""
    if url.startswith("memq://") or (url.startswith("udpm://") and url.endswith("?ttl=0")):
        return url
    raise InputError(f"--lcm-url {url} is not allowed: must be memq:// or "
                     "udpm://GROUP:PORT?ttl=0 (stays on this host)")


def cmd_driver(args) -> int:
    from vfm_drake.config import load_scenario
    from vfm_drake.hardware.driver import run_driver

    _check_output_paths(args, "json", "log")
    if not args.can_channel:
        raise InputError("--can-channel '' is not allowed: must name the interface "
                         "(e.g. can0) or the virtual channel")
    scenario = load_scenario(args.scenario)
    summary = run_driver(can_interface=args.can_interface, can_channel=args.can_channel,
                         lcm_url=_lcm_url_arg(args.lcm_url), steering=scenario.steering,
                         home=not args.no_home, duration_s=args.seconds,
                         log_file=args.log or "",
                         ready=lambda: print("vfm-drake driver: running", flush=True))
    _say(args, f"driver stopped after {summary['seconds']:.1f} s: "
               f"{summary['statuses_published']} statuses "
               f"({summary['status_rate_hz']:.0f} Hz), fault flags {summary['fault_flags']}")
    if args.json:
        write_json_atomic(args.json, summary)
    return 0


def _add_lcm(p):
    p.add_argument("--lcm-url", default="udpm://239.255.76.67:7667?ttl=0", metavar="URL",
                   help="LCM URL: udpm://GROUP:PORT?ttl=0 or memq:// (default "
                        "udpm://239.255.76.67:7667?ttl=0, this host only)")
    p.add_argument("--log", metavar="FILE", default=None,
                   help="record the LCM traffic to FILE (replay with lcm-logplayer)")


def _add_common(p, *, json_flag=True):
    p.add_argument("--scenario", metavar="FILE", default=None,
                   help="YAML scenario overriding the shipped default (see "
                        "vfm_drake/config/scenario.py for every field)")
    if json_flag:
        p.add_argument("--json", metavar="FILE", default=None,
                       help="write the results and parameters as JSON")
    _add_verbosity(p)


def _add_verbosity(p):
    group = p.add_mutually_exclusive_group()
    group.add_argument("--quiet", action="store_true",
                       help="print nothing but errors")
    group.add_argument("--verbose", action="store_true",
                       help="also print the parameters and the timing, on stderr")


def _add_visual(p):
    p.add_argument("--meshcat", action="store_true",
                   help="draw the run on a live Meshcat server, print its URL (even with "
                        "--quiet) and keep serving it, with the run's replay, until Ctrl+C")
    p.add_argument("--meshcat-port", type=int, default=None, metavar="PORT",
                   help="Meshcat's port (default: the first free one from 7000; 0 = any "
                        "free port)")
    p.add_argument("--html", metavar="FILE", default=None,
                   help="write a self-contained HTML replay of the run (opens offline)")
    p.add_argument("--plot", metavar="FILE.png", default=None,
                   help="write a PNG of r, phi, psi against time and the COM path")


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
    _add_visual(p)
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
    _add_visual(p)
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("bench", help="simulated seconds per wall second of both fidelities",
                       description="Real-time factors of both fidelities with the compiled "
                                   "and the python kernels, open and closed loop, a Table I "
                                   "campaign's wall time, and a solve_ivp peer "
                                   "(vfm_drake/experiments/benchmark.py).")
    p.add_argument("--json", metavar="FILE", default=None, help="write the figures as JSON")
    p.add_argument("--trials", type=int, default=100,
                   help="campaign trials (default 100; 0: no campaign)")
    p.add_argument("--workers", type=int, default=2,
                   help="campaign worker processes (default 2)")
    _add_verbosity(p)
    p.set_defaults(func=cmd_bench)

    p = sub.add_parser("perception-check",
                       help="accuracy and speed of the rendered camera and ArUco estimator",
                       description="Renders N random poses in the workspace (COM within "
                                   "75 mm of the contact, the contact on the object, the "
                                   "marker in view) with the scenario's camera and image "
                                   "degradation, estimates each with the ArUco estimator, "
                                   "and reports the detections, the COM position error "
                                   "[mm], the orientation error [deg] (mean, std, max) and "
                                   "the render and estimate milliseconds per frame.")
    p.add_argument("--object", default=None, metavar="NAME",
                   help="catalogue object: disk, rectangle, card, ruler, phone "
                        "(default: the scenario's, disk)")
    p.add_argument("--frames", type=int, default=200, metavar="N",
                   help="number of random poses (default 200)")
    p.add_argument("--seed", type=int, default=0, help="seed of the poses (default 0)")
    p.add_argument("--save-frame", metavar="FILE.png", default=None,
                   help="write the first rendered frame as a PNG")
    _add_common(p)
    p.set_defaults(func=cmd_perception_check)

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

    p = sub.add_parser("manipulate", help="Algorithm 1 to a goal pose, closed loop (the main job)",
                       description="Runs the paper's Algorithm 1 on the simulated station "
                                   "with the pose estimator in the loop, from --start to "
                                   "--goal, and reports the true errors.")
    p.add_argument("--object", default=None, metavar="NAME",
                   help="catalogue object: disk, rectangle, card, ruler, phone "
                        "(default: the scenario's, disk)")
    p.add_argument("--goal", type=float, nargs=3, metavar=("R_MM", "PHI_DEG", "PSI_DEG"),
                   default=[15.0, 60.0, 45.0],
                   help="goal pose: r [mm], phi [deg], psi [deg] (default 15 60 45)")
    p.add_argument("--start", type=float, nargs=3, metavar=("R_MM", "PHI_DEG", "PSI_DEG"),
                   default=[10.0, -30.0, 0.0],
                   help="start pose: r [mm], phi [deg], psi [deg] (default 10 -30 0)")
    p.add_argument("--fidelity", choices=("cycle", "averaged"), default=None,
                   help="cycle-resolved or averaged model (default: the scenario's)")
    _add_controller(p)
    _add_common(p)
    _add_visual(p)
    p.add_argument("--hardware", action="store_true",
                   help="run against the hardware station over LCM (a driver and a camera "
                        "publisher, or vfm-drake sil) instead of the simulation")
    _add_lcm(p)
    p.set_defaults(func=cmd_manipulate)

    p = sub.add_parser("campaign", help="Table I: Algorithm 1 over random goals",
                       description="Goals uniform over the object's workspace, each trial "
                                   "starting at the previous trial's goal; per-trial rows "
                                   "go to --csv as they finish.")
    p.add_argument("--object", default="disk", choices=("disk", "rectangle"),
                   help="the object of Table I (default disk)")
    p.add_argument("--trials", type=int, default=100, help="number of trials (default 100)")
    p.add_argument("--workers", type=int, default=1,
                   help="worker processes (default 1); results do not depend on it")
    p.add_argument("--csv", metavar="FILE", default=None, help="one row per trial")
    p.add_argument("--fidelity", choices=("cycle", "averaged"), default="averaged",
                   help="model fidelity (default averaged)")
    _add_controller(p)
    _add_common(p)
    p.add_argument("--plot", metavar="FILE.png", default=None,
                   help="write a PNG of the position and orientation error histograms")
    p.set_defaults(func=cmd_campaign)

    p = sub.add_parser("tasks", help="Table II: card into a slot, ruler to a point, phone "
                                     "handed over",
                       description="Each task 10 times from random starts to its fixed goal; "
                                   "the tasks and their success criteria are in "
                                   "vfm_drake/experiments/tasks.py.")
    p.add_argument("--trials", type=int, default=10, help="trials per task (default 10)")
    p.add_argument("--seed", type=int, default=None, help="random seed (default 0)")
    p.add_argument("--fidelity", choices=("cycle", "averaged"), default="averaged",
                   help="model fidelity (default averaged)")
    p.add_argument("--csv", metavar="FILE", default=None, help="one row per trial")
    p.add_argument("--object", default=None, help=argparse.SUPPRESS)
    _add_common(p)
    p.set_defaults(func=cmd_tasks)

    p = sub.add_parser("cyclic", help="the paper's cyclic motion: is the circle sustained?",
                       description="Algorithm 1's rotation from O, trial by trial, with psi_g "
                                   "out of reach so the supervisor keeps rotating; a trial "
                                   "sustains the cyclic motion when the COM turns three times "
                                   "about O within 15 %% of r_c.")
    p.add_argument("--object", default="disk", metavar="NAME",
                   help="catalogue object (default disk)")
    p.add_argument("--trials", type=int, default=10, help="number of trials (default 10)")
    p.add_argument("--seconds", type=float, default=40.0,
                   help="length of each trial [s] (default 40)")
    p.add_argument("--seed", type=int, default=None, help="random seed (default 0)")
    p.add_argument("--fidelity", choices=("cycle", "averaged"), default=None,
                   help="model fidelity (default: the scenario's, cycle)")
    p.add_argument("--csv", metavar="FILE", default=None, help="one row per trial")
    p.add_argument("--plot", metavar="FILE.png", default=None,
                   help="write a PNG of the first trial: r, phi, psi against time, phases "
                        "shaded, and the COM path")
    _add_common(p)
    p.set_defaults(func=cmd_cyclic)

    p = sub.add_parser("sweep-frequency",
                       help="rotation and drift speeds against the motor frequency",
                       description="For each frequency: the drift speed from the contact "
                                   "with a constant and a pulsed drive, and the rotation "
                                   "speed after Algorithm 1's kick at r_c with theta = pi "
                                   "(the paper's FEM figure).")
    p.add_argument("--object", default="disk", metavar="NAME",
                   help="catalogue object (default disk)")
    p.add_argument("--frequencies-hz", type=float, nargs="+", metavar="F",
                   default=[100.0, 150.0, 168.0, 200.0, 240.0, 300.0],
                   help="motor frequencies [Hz] (default 100 150 168 200 240 300)")
    p.add_argument("--duty", type=float, default=0.5,
                   help="duty cycle in [0, 1] of the pulsed drift runs, pulses of the "
                        "scenario's controller.pulse_period_s (default 0.5 of 0.1 s)")
    p.add_argument("--drift-seconds", type=float, default=1.0,
                   help="length of each drift run [s] (default 1)")
    p.add_argument("--rotation-seconds", type=float, default=3.0,
                   help="length of each rotation run [s] (default 3)")
    p.add_argument("--fidelity", choices=("cycle", "averaged"), default=None,
                   help="model fidelity (default: the scenario's, cycle)")
    p.add_argument("--csv", metavar="FILE", default=None, help="one row per frequency")
    p.add_argument("--plot", metavar="FILE.png", default=None,
                   help="write a PNG of rotation and drift speed against frequency")
    _add_common(p)
    p.set_defaults(func=cmd_sweep_frequency)

    p = sub.add_parser("driver", help="bridge LCM to the VFM firmware on CAN",
                       description="Homes and starts the VFM, forwards VFM_COMMAND to its "
                                   "CAN bus and publishes VFM_STATUS at 200 Hz until SIGINT "
                                   "or SIGTERM, then stops it. Without a fresh command for "
                                   "100 ms, or a reply for 100 ms, the vibration goes off. "
                                   "--can-interface virtual runs a firmware emulator in this "
                                   "process on the virtual channel.")
    p.add_argument("--can-interface", choices=("socketcan", "virtual"), required=True,
                   help="python-can interface: socketcan (the lab) or virtual (emulator)")
    p.add_argument("--can-channel", required=True, metavar="NAME",
                   help="CAN interface name (can0) or virtual channel name")
    p.add_argument("--no-home", action="store_true",
                   help="do not home first (the firmware then refuses to start)")
    p.add_argument("--seconds", type=float, default=None,
                   help="stop after this long [s] (default: run until a signal)")
    _add_lcm(p)
    _add_common(p)
    p.set_defaults(func=cmd_driver)

    p = sub.add_parser("sil", help="the simulation station behind the hardware's LCM channels",
                       description="Software in the loop: simulates the VFM (rendered camera) "
                                   "paced to the wall clock, applying VFM_COMMAND and "
                                   "publishing VFM_STATUS (100 Hz) and VFM_CAMERA, until "
                                   "SIGINT or SIGTERM; reports the true final state.")
    p.add_argument("--object", default=None, metavar="NAME",
                   help="catalogue object (default: the scenario's, disk)")
    p.add_argument("--fidelity", choices=("cycle", "averaged"), default=None,
                   help="model fidelity (default: the scenario's)")
    p.add_argument("--start", type=float, nargs=3, metavar=("R_MM", "PHI_DEG", "PSI_DEG"),
                   default=[10.0, -30.0, 0.0],
                   help="start pose: r [mm], phi [deg], psi [deg] (default 10 -30 0)")
    p.add_argument("--seconds", type=float, default=None,
                   help="stop after this much simulated time [s] (default: at a signal)")
    _add_lcm(p)
    _add_common(p)
    p.set_defaults(func=cmd_sil)

    p = sub.add_parser("camera", help="publish a camera's frames on the camera channel",
                       description="Frames from cv2.VideoCapture (a device index or a video "
                                   "file) as zlib-compressed lcmt_image_array on VFM_CAMERA, "
                                   "in real time, until SIGINT/SIGTERM or the file ends.")
    p.add_argument("--device", required=True, metavar="INDEX|FILE",
                   help="camera device index or video file")
    p.add_argument("--frame-rate-hz", type=float, default=60.0,
                   help="publishing rate [Hz] (default 60)")
    p.add_argument("--seconds", type=float, default=None,
                   help="stop after this long [s] (default: at a signal or the end)")
    _add_lcm(p)
    p.add_argument("--json", metavar="FILE", default=None, help="write the summary as JSON")
    _add_verbosity(p)
    p.set_defaults(func=cmd_camera)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except InputError as e:
        sys.stderr.write(f"vfm-drake {args.command}: error: {e}\n")
        return 2


