"""The paper's other experiments: ``tasks`` (Table II), ``cyclic`` (the cyclic motion)
and ``sweep-frequency`` (the FEM figure)."""

from __future__ import annotations

from vfm_drake.cli import arguments as a
from vfm_drake.cli import reporting as out


def cmd_tasks(args) -> int:
    """Each task 10 times from random starts to its fixed goal; the tasks and their
    success criteria are in vfm_drake/experiments/tasks.py."""
    from vfm_drake.experiments.tasks import CSV_FIELDS, run_tasks

    a.check_count(args.trials, "--trials")
    out.check_outputs(args)
    scenario = a.scenario_from_args(args)
    summary, rows = run_tasks(scenario=scenario, trials=args.trials, seed=args.seed or 0,
                              progress=out.progress_printer(args))
    return out.report(args, "\n".join(
        f"{name:6s} success {100 * result['success_rate']:5.1f} % of {result['trials']}, "
        f"max r_c {result['max_r_c_mm']:.1f} mm" for name, result in summary.items()),
        data=summary, scenario=scenario, rows=rows, fields=CSV_FIELDS)


def cmd_cyclic(args) -> int:
    """Algorithm 1's rotation from O, trial by trial, with psi_g out of reach so the
    supervisor keeps rotating; a trial sustains the cyclic motion when the COM turns
    three times about O within 15 % of r_c."""
    from vfm_drake.experiments.cyclic import CSV_FIELDS, run_cyclic

    a.check_count(args.trials, "--trials")
    a.check_positive(args.seconds, "--seconds")
    out.check_outputs(args)
    scenario = a.scenario_from_args(args)
    summary, rows, first = run_cyclic(scenario=scenario, trials=args.trials,
                                      seed=args.seed or 0, seconds=args.seconds,
                                      progress=out.progress_printer(args))
    return out.report(args, f"{summary['object']}: the cyclic motion at r_c = "
                            f"{summary['cyclic_radius_mm']:.2f} mm sustained in "
                            f"{summary['sustained']} of {summary['trials']} trials (three "
                            "turns within 15 % of r_c)",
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
    from vfm_drake.experiments.sweep import CSV_FIELDS, plot_sweep, sweep_frequency

    for frequency in args.frequencies_hz:
        a.check_number(frequency, "--frequencies-hz", "finite numbers >= 0", low=0)
    a.check_number(args.duty, "--duty", "in (0, 1]", low=0, high=1, low_open=True)
    a.check_positive(args.drift_seconds, "--drift-seconds")
    a.check_positive(args.rotation_seconds, "--rotation-seconds")
    out.check_outputs(args)
    scenario = a.scenario_from_args(args)
    rows = sweep_frequency(scenario=scenario, frequencies_hz=args.frequencies_hz,
                           duty_cycle=args.duty,
                           pulse_period_s=scenario.controller.pulse_period_s,
                           drift_seconds=args.drift_seconds,
                           rotation_seconds=args.rotation_seconds,
                           progress=out.progress_printer(args))
    return out.report(
        args, "\n".join(f"{row['frequency_hz']:6.0f} Hz: drift {row['drift_mm_s']:7.2f} mm/s "
                        f"(duty {args.duty:g}: {row['drift_duty_mm_s']:6.2f}), rotation "
                        f"{row['rotation_deg_s']:8.2f} deg/s at r = {row['mean_r_mm']:.2f} mm"
                        for row in rows),
        data={"object": scenario.object.name, "fidelity": scenario.simulation.fidelity,
              "duty_cycle": args.duty, "rows": rows}, scenario=scenario, rows=rows,
        fields=CSV_FIELDS, figure=lambda: plot_sweep(
            rows, title=f"{scenario.object.name}, {scenario.simulation.fidelity} model"))


def register(sub) -> None:
    p = a.command(sub, "tasks", cmd_tasks,
                  help="Table II: card into a slot, ruler to a point, phone handed over")
    a.add_trials(p, 10, what="trials per task", seeds="the starts and each trial's camera")
    a.add_fidelity(p, default="averaged")
    a.add_scenario(p)
    a.add_outputs(p, csv="one row per trial")

    p = a.command(sub, "cyclic", cmd_cyclic,
                  help="the paper's cyclic motion: is the circle sustained?")
    a.add_object(p)
    a.add_fidelity(p)
    a.add_trials(p, 10, seeds="the starts and each trial's camera")
    p.add_argument("--seconds", type=float, default=40.0,
                   help="length of each trial [s] (default 40)")
    a.add_scenario(p)
    a.add_outputs(p, csv="one row per trial", plot="the first trial: r, phi, psi against "
                                                  "time, phases shaded, and the COM path")

    p = a.command(sub, "sweep-frequency", cmd_sweep_frequency,
                  help="rotation and drift speeds against the motor frequency")
    a.add_object(p)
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
    a.add_fidelity(p)
    a.add_scenario(p)
    a.add_outputs(p, csv="one row per frequency",
                  plot="rotation and drift speed against frequency")
