"""The paper's other experiments: ``tasks`` (Table II), ``cyclic`` (the cyclic motion)
and ``sweep-frequency`` (the FEM figure); and ``robustness`` (Table I under model
uncertainty)."""

from __future__ import annotations

from vfm_drake.cli import arguments as a
from vfm_drake.cli import reporting as out
from vfm_drake.cli.open_loop import DRIFT_SECONDS
from vfm_drake.config.checks import Range
from vfm_drake.errors import InputError

# Frequencies of one sweep: ours, ten times the paper's figure's.
MAX_SWEEP_FREQUENCIES = 100
# The rotation is measured from the sweep's SETTLE_S after the kick over at least this
# long [s]: ten of its 10 ms samples.
MIN_MEASURED_S = 0.1


def cmd_tasks(args) -> int:
    """Each task 10 times from random starts to its fixed goal; the tasks and their
    success criteria are in vfm_drake/experiments/tasks.py."""
    from vfm_drake.experiments.tasks import CSV_FIELDS, run_tasks

    out.check_outputs(args)
    scenario = a.scenario_from_args(args)
    summary, rows = run_tasks(scenario=scenario, trials=args.trials, seed=args.seed or 0,
                              engine=a.engine_from_args(args),
                              progress=out.progress_printer(args))
    return out.report(args, "\n".join(
        f"{name:6s} success {100 * result['success_rate']:5.1f} % of {result['trials']}, "
        f"max r_c {result['max_r_c_mm']:.1f} mm" for name, result in summary.items()),
        data=summary, scenario=scenario, rows=rows, fields=CSV_FIELDS)


def cmd_cyclic(args) -> int:
    """Algorithm 1's rotation from O, trial by trial, with psi_g out of reach so the
    supervisor keeps rotating; a trial sustains the cyclic motion when the object turns
    a full turn with its COM within 15 % of r_c."""
    from vfm_drake.experiments.cyclic import CSV_FIELDS, run_cyclic

    out.check_outputs(args)
    scenario = a.scenario_from_args(args)
    summary, rows, first = run_cyclic(scenario=scenario, trials=args.trials,
                                      seed=args.seed or 0, seconds=args.seconds,
                                      engine=a.engine_from_args(args),
                                      progress=out.progress_printer(args))
    return out.report(args, f"{summary['object']}: the cyclic motion at r_c = "
                            f"{summary['cyclic_radius_mm']:.2f} mm sustained in "
                            f"{summary['sustained']} of {summary['trials']} trials (a full "
                            "turn within 15 % of r_c); turns "
                            + " ".join(f"{row['turns']:.2f}" for row in rows),
                      data={**summary, "rows": rows}, scenario=scenario, rows=rows,
                      fields=CSV_FIELDS, figure=lambda: _first_trial(scenario, first))


def _first_trial(scenario, result):
    from vfm_drake.config.objects import thin_object_from_params
    from vfm_drake.control.phases import Phase
    from vfm_drake.visualization.plots import phase_segments, plot_state_trajectory

    return plot_state_trajectory(
        result.times, result.states,
        outline_B=thin_object_from_params(scenario.object).outline_B,
        phases=phase_segments(result.times, result.phases, Phase),
        title=f"cyclic motion, trial 0: {scenario.object.name}")


def cmd_sweep_frequency(args) -> int:
    """For each frequency: the drift speed from the contact with a constant and a pulsed
    drive, and the rotation speed after Algorithm 1's kick at r_c with theta = pi (the
    paper's FEM figure)."""
    from vfm_drake.experiments.sweep import CSV_FIELDS, SETTLE_S, plot_sweep, sweep_frequency

    a.check_count(args.frequencies_hz, "--frequencies-hz", MAX_SWEEP_FREQUENCIES)
    out.check_outputs(args)
    scenario = a.scenario_from_args(args)
    shortest = scenario.controller.kick_duration_s + SETTLE_S + MIN_MEASURED_S
    if args.rotation_seconds < shortest:
        raise InputError(f"--rotation-seconds {args.rotation_seconds:g} is not allowed: must "
                         f"be >= {shortest:g} s (controller.kick_duration_s, then "
                         f"{SETTLE_S:g} s to settle, then {MIN_MEASURED_S:g} s measured)")
    rows = sweep_frequency(scenario=scenario, frequencies_hz=args.frequencies_hz,
                           duty_cycle=args.duty,
                           pulse_period_s=scenario.controller.pulse_period_s,
                           drift_seconds=args.drift_seconds,
                           rotation_seconds=args.rotation_seconds,
                           engine=a.engine_from_args(args),
                           progress=out.progress_printer(args))
    return out.report(
        args, "\n".join(f"{row['frequency_hz']:6.0f} Hz: drift "
                        f"{out.number(row['drift_mm_s'], '7.2f')} mm/s (duty {args.duty:g}: "
                        f"{out.number(row['drift_duty_mm_s'], '6.2f')}), rotation "
                        f"{out.number(row['rotation_deg_s'], '8.2f')} deg/s at r = "
                        f"{out.number(row['mean_r_mm'])} mm" for row in rows),
        data={"object": scenario.object.name, "fidelity": scenario.simulation.fidelity,
              "duty_cycle": args.duty, "rows": rows}, scenario=scenario, rows=rows,
        fields=CSV_FIELDS, figure=lambda: plot_sweep(
            rows, title=f"{scenario.object.name}, {scenario.simulation.fidelity} model"))


def cmd_robustness(args) -> int:
    """Table I's trials (the campaign's goals, starts and seeds), each with its physics
    drawn from the scenario's uncertainty ranges (contact patch, mu_s, mu_k, grip force,
    eccentric moment, camera noise, latency, dropout; docs/robustness.md): the success rate
    and the errors overall and by each parameter, and the parameters they depend on most."""
    from vfm_drake.experiments.robustness import run_robustness
    from vfm_drake.experiments.robustness_plot import plot_robustness

    out.check_outputs(args)
    scenario = a.scenario_from_args(args)
    summary, rows = run_robustness(scenario=scenario, trials=args.trials,
                                   seed=args.seed or 0, engine=a.engine_from_args(args),
                                   csv_path=args.csv, resume=args.resume,
                                   progress=out.progress_printer(args))
    lines = _robustness_lines(summary)
    return out.report(args, "\n".join(lines), data=summary, scenario=scenario,
                      figure=lambda: plot_robustness(
                          summary, title=f"robustness: {summary['object']}"))


def _robustness_lines(summary) -> list:
    """The robustness summary: overall, one line per parameter (its bins' ranges of
    success and mean errors, with the p-values), and what they depend on most."""
    n = out.number
    position, orientation = summary["position_error_mm"], summary["orientation_error_deg"]
    lines = [f"{summary['object']}, {summary['trials']} trials with uncertain physics: "
             f"success {n(100 * summary['success_rate'], '.1f')} %, position error "
             f"{n(position['mean'])} +- {n(position['std'])} mm, orientation error "
             f"{n(orientation['mean'])} +- {n(orientation['std'])} deg, dropped "
             f"{summary['dropped']}"]
    for d in summary["parameters"].values():
        bins = [b for b in d["bins"] if b["trials"]]

        def span(key, spec, scale=1.0):
            values = [scale * b[key] for b in bins]
            return f"{n(min(values), spec)}-{n(max(values), spec)}"

        lines.append(f"  {d['label']:28s} by bin: success {span('success_rate', '.0f', 100)} % "
                     f"(p {d['success_p']:.1g}), position {span('position_error_mm', '.2f')} "
                     f"mm (p {d['position_p']:.1g}), orientation "
                     f"{span('orientation_error_deg', '.2f')} deg (p {d['orientation_p']:.1g})")
    names = {c: d["label"] for c, d in summary["parameters"].items()}
    for what, key in (("the success depends", "success_depends_most_on"),
                      ("the errors depend", "errors_depend_most_on")):
        lines.append(f"{what} most on: "
                     + (", ".join(names[c] for c in summary[key]) or "none beyond chance"))
    return lines


def register(sub) -> None:
    p = a.command(sub, "tasks", cmd_tasks,
                  help="Table II: card into a slot, ruler to a point, phone handed over")
    a.add_trials(p, 10, what="trials per task", seeds="the starts and each trial's camera")
    a.add_engine(p)
    a.add_fidelity(p, default="averaged")
    a.add_scenario(p)
    a.add_outputs(p, csv="one row per trial")

    p = a.command(sub, "cyclic", cmd_cyclic,
                  help="the paper's cyclic motion: is the circle sustained?")
    a.add_object(p)
    a.add_fidelity(p)
    a.add_camera(p)
    a.add_trials(p, 10, seeds="the starts and each trial's camera")
    a.add_engine(p)
    a.add_seconds(p, 40.0, "length of each trial [s] (default 40)")
    a.add_scenario(p)
    a.add_outputs(p, csv="one row per trial", plot="the first trial: r, phi, psi against "
                                                  "time, phases shaded, and the COM path")

    p = a.command(sub, "sweep-frequency", cmd_sweep_frequency,
                  help="rotation and drift speeds against the motor frequency")
    a.add_object(p)
    a.option(p, "--frequencies-hz", a.FREQUENCY_HZ, "motor frequencies [Hz], at most "
             f"{MAX_SWEEP_FREQUENCIES} (default 100 150 168 200 240 300)", nargs="+",
             metavar="F", default=[100.0, 150.0, 168.0, 200.0, 240.0, 300.0])
    a.option(p, "--duty", Range(0.0, 1.0, low_open=True), "duty cycle of the pulsed drift "
             "runs, pulses of the scenario's controller.pulse_period_s (default 0.5 of 0.1 s)",
             default=0.5)
    a.option(p, "--drift-seconds", DRIFT_SECONDS, "length of each drift run [s] (default 1)",
             default=1.0)
    a.add_seconds(p, 3.0, "length of each rotation run [s] (default 3), at least "
                  "controller.kick_duration_s + 0.6 s", flag="--rotation-seconds")
    a.add_engine(p)
    a.add_fidelity(p)
    a.add_scenario(p)
    a.add_outputs(p, csv="one row per frequency",
                  plot="rotation and drift speed against frequency")

    p = a.command(sub, "robustness", cmd_robustness,
                  help="Table I with the physics drawn per trial from uncertainty ranges")
    a.add_table_one(p, seeds="the goals, each trial's camera and its physics",
                    csv=" with its drawn physics", plot="success and errors against each "
                    "uncertain parameter")
