"""Closed-loop commands: ``manipulate`` (one trial of Algorithm 1, simulated or on the
hardware) and ``campaign`` (Table I)."""

from __future__ import annotations

import math

from vfm_drake.cli import arguments as a
from vfm_drake.cli import reporting as out


def cmd_manipulate(args) -> int:
    """Runs the paper's Algorithm 1 with the pose estimator in the loop, from --start to
    --goal, on the simulated station (reporting the true errors) or, with --hardware, on
    the hardware station (reporting the estimated ones)."""
    from vfm_drake.config import InitialState
    from vfm_drake.control.phases import Phase
    from vfm_drake.trial import run_trial
    from vfm_drake.visualization.plots import phase_segments

    goal = a.pose_from_arg(args.goal, "--goal")
    start = a.pose_from_arg(args.start, "--start")
    out.check_outputs(args)
    scenario = a.scenario_from_args(args, initial_state=InitialState(
        r_m=start[0], phi_rad=start[1], psi_rad=start[2]))
    meshcat = out.open_replay(args)
    if args.hardware:
        result = _run_on_hardware(args, scenario, goal, meshcat)
    else:
        result = run_trial(scenario=scenario, goal=goal, progress=out.progress_printer(args),
                           meshcat=meshcat)
    out.verbose_speed(args, result.sim_seconds, result.wall_seconds)
    summary = result.summary()
    hardware, estimated = ("hardware: ", "estimated ") if args.hardware else ("", "")
    out.say(args, f"{hardware}{scenario.object.name} to r = {args.goal[0]:g} mm, phi = "
                  f"{args.goal[1]:g} deg, psi = {args.goal[2]:g} deg: {result.reason} after "
                  f"{result.sim_seconds:.1f} s; {estimated}error "
                  f"{summary['position_error_mm']:.2f} mm, "
                  f"{summary['orientation_error_deg']:.2f} deg "
                  f"({result.wall_seconds:.1f} s wall)")
    if args.hardware:
        summary["hardware"] = {"lcm_url": args.lcm_url, "log": args.log}
    out.write_outputs(args, data=summary, scenario=scenario)
    out.finish_replay(args, meshcat, times=result.times, states=result.states,
                      scenario=scenario, goal=goal,
                      phases=phase_segments(result.times, result.phases, Phase),
                      title=f"manipulate: {scenario.object.name}, {result.reason}"
                            + (" (estimated)" if args.hardware else ""))
    return 0


def _run_on_hardware(args, scenario, goal, meshcat):
    """run_trial on the hardware station, recording the LCM traffic with --log."""
    from vfm_drake.hardware.lcm_log import LcmLogRecorder
    from vfm_drake.station import HardwareConfig
    from vfm_drake.trial import run_trial

    config = HardwareConfig(lcm_url=a.lcm_url_from_arg(args.lcm_url))
    recorder = LcmLogRecorder(config.lcm_url, args.log) if args.log else None
    try:
        return run_trial(scenario=scenario, goal=goal, hardware=True,
                         hardware_config=config, progress=out.progress_printer(args),
                         meshcat=meshcat)
    finally:
        if recorder is not None:
            recorder.close()


def cmd_campaign(args) -> int:
    """Goals uniform over the object's workspace, each trial starting at the previous
    trial's goal; per-trial rows go to --csv as they finish, and --resume continues a run
    stopped anyhow from them."""
    from vfm_drake.experiments.campaign import run_campaign

    out.check_outputs(args)
    scenario = a.scenario_from_args(args)
    summary, rows = run_campaign(scenario=scenario, trials=args.trials, seed=args.seed or 0,
                                 engine=a.engine_from_args(args), csv_path=args.csv,
                                 resume=args.resume, progress=out.progress_printer(args))
    position, orientation = summary["position_error_mm"], summary["orientation_error_deg"]
    n = out.number
    return out.report(args, f"{summary['object']}, {summary['translation']} translation, "
                            f"{summary['trials']} trials: position error "
                            f"{n(position['mean'])} +- {n(position['std'])} mm, orientation "
                            f"error {n(orientation['mean'])} +- {n(orientation['std'])} deg, "
                            f"success {n(100 * summary['success_rate'], '.0f')} %, dropped "
                            f"{summary['dropped']}", data=summary, scenario=scenario,
                      figure=lambda: _error_histograms(scenario, summary, rows))


def _error_histograms(scenario, summary, rows):
    from vfm_drake.visualization.plots import plot_error_histograms

    position, orientation = "position error [mm]", "orientation error [deg]"
    return plot_error_histograms(
        {position: [row["position_error_mm"] for row in rows],
         orientation: [row["orientation_error_deg"] for row in rows]},
        tolerances={position: 1e3 * scenario.controller.position_tolerance_m,
                    orientation: math.degrees(scenario.controller.orientation_tolerance_rad)},
        title=f"campaign: {summary['object']}, {summary['translation']} translation, "
              f"{summary['trials']} trials")


def register(sub) -> None:
    p = a.command(sub, "manipulate", cmd_manipulate,
                  help="Algorithm 1 to a goal pose, closed loop (the main job)")
    a.add_object(p)
    a.add_pose(p, "--goal", [15.0, 60.0, 45.0], "goal pose")
    a.add_pose(p, "--start", [10.0, -30.0, 0.0],
               "start pose, replacing the scenario's initial_state (simulation only)")
    a.add_fidelity(p)
    a.add_controller(p)
    a.option(p, "--seed", a.SEED, "seed of the camera's noise and dropouts; shorthand for "
             "camera.seed (default: the scenario's, 0)", dest="camera_seed", default=None,
             metavar="SEED")
    a.add_scenario(p)
    a.add_outputs(p, plot="r, phi, psi against time, the phases shaded, and the COM path",
                  replay=True)
    p.add_argument("--hardware", action="store_true",
                   help="run against the hardware station over LCM (a driver and a camera "
                        "publisher, or vfm-drake sil) instead of the simulation; the states "
                        "drawn and reported are then the camera's estimates")
    a.add_lcm(p)

    p = a.command(sub, "campaign", cmd_campaign,
                  help="Table I: Algorithm 1 over random goals")
    a.add_table_one(p, seeds="the goals and each trial's camera", csv="",
                    plot="the position and orientation error histograms")
