"""What a command prints and writes: the summary line, --verbose diagnostics, the progress
bar, the output files (through vfm_drake.io) and the Meshcat replay."""

from __future__ import annotations

import json
import sys

from vfm_drake.io import check_output_path

# Every flag that names a file a command writes (argparse dests).
OUTPUT_FLAGS = ("json", "csv", "plot", "html", "log", "output", "save_frame")


def check_outputs(args) -> None:
    """Before a run: every output path given must be in an existing directory."""
    for dest in OUTPUT_FLAGS:
        check_output_path(getattr(args, dest, None), "--" + dest.replace("_", "-"))


def say(args, text: str) -> None:
    """The summary on stdout, unless --quiet."""
    if not args.quiet:
        print(text)


def verbose(args, text: str) -> None:
    """Diagnostics (parameters, timing) on stderr, with --verbose only."""
    if getattr(args, "verbose", False):
        sys.stderr.write(text.rstrip("\n") + "\n")


def verbose_params(args, scenario) -> None:
    if getattr(args, "verbose", False):
        from vfm_drake.config import scenario_as_dict

        verbose(args, "parameters: " + json.dumps(scenario_as_dict(scenario), indent=2))


def verbose_speed(args, sim_seconds: float, wall_seconds: float) -> None:
    verbose(args, f"{sim_seconds:.3f} s simulated in {wall_seconds:.3f} s wall "
                  f"({sim_seconds / wall_seconds:.1f} x real time)")


def progress_printer(args):
    """A one-line progress bar on stderr when it is a terminal, else None."""
    if args.quiet or not sys.stderr.isatty():
        return None

    def show(fraction):
        bar = "#" * int(30 * fraction)
        sys.stderr.write(f"\r[{bar:<30}] {100 * fraction:5.1f} %")
        if fraction >= 1.0:
            sys.stderr.write("\n")
        sys.stderr.flush()

    return show


def report(args, summary: str, **files) -> int:
    """The end of a command: its ``summary`` (unless --quiet), then its files
    (write_outputs' keywords); returns the exit status, 0."""
    say(args, summary)
    write_outputs(args, **files)
    return 0


def write_outputs(args, *, data=None, scenario=None, rows=None, fields=None,
                  figure=None) -> None:
    """The files asked for: --json (``data``, plus every parameter of ``scenario`` if
    given), --csv (``rows`` of ``fields``) and --plot (the Figure ``figure()`` makes)."""
    from vfm_drake.io import write_csv, write_json

    if getattr(args, "json", None) and data is not None:
        if scenario is not None:
            from vfm_drake.config import scenario_as_dict

            data = {**data, "params": scenario_as_dict(scenario)}
        write_json(args.json, data)
    if getattr(args, "csv", None) and rows is not None:
        write_csv(args.csv, fields, rows)
    if getattr(args, "plot", None) and figure is not None:
        from vfm_drake.visualization.plots import save_figure

        save_figure(figure(), args.plot)
        say(args, f"wrote {args.plot}")


def open_replay(args):
    """The Meshcat a run draws on, or None: --meshcat's live server (its URL printed even
    with --quiet, since it was asked for) or, for --html alone, a silent one."""
    from vfm_drake.visualization.outputs import open_meshcat

    if args.meshcat:
        meshcat = open_meshcat(args.meshcat_port)
        print(f"Meshcat: {meshcat.web_url()}", flush=True)
        return meshcat
    if args.html:
        return open_meshcat(0)
    return None


def finish_replay(args, meshcat, *, times, states, scenario, title, goal=None,
                  phases=()) -> None:
    """--plot of r, phi, psi and the COM path, --html, then with --meshcat serves the
    scene until Ctrl+C."""
    from vfm_drake.config.objects import thin_object_from_params
    from vfm_drake.visualization.plots import plot_state_trajectory

    write_outputs(args, figure=lambda: plot_state_trajectory(
        times, states, goal=goal, phases=phases, title=title,
        outline_B=thin_object_from_params(scenario.object).outline_B))
    if args.html:
        from vfm_drake.visualization.outputs import write_html_atomic

        write_html_atomic(meshcat, args.html)
        say(args, f"wrote {args.html}")
    if args.meshcat:
        from vfm_drake.visualization.outputs import serve_until_interrupted

        print(f"Meshcat is serving the run at {meshcat.web_url()} (replay it from the "
              "Animation controls); press Ctrl+C to quit", flush=True)
        serve_until_interrupted()
