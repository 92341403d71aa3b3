"""The ``vfm-drake`` command line: one entry point, one subcommand per job.

Every subcommand prints a short summary to stdout and, with ``--json FILE``, writes its
results with every parameter it ran with (SI units). A command's scenario is the shipped
default, then ``--scenario FILE``, then each ``--scenario-text YAML``, then the shorthand
flags (vfm_drake.cli.arguments). Bad input exits with status 2 and one line on stderr
naming the field and what is allowed.

The commands live by family: manipulation (manipulate, campaign), experiments (tasks,
cyclic, sweep-frequency, robustness), cyclic_radius (cyclic-radius), open_loop (drift,
simulate, calibrate-averaged), perception (perception-check), hardware (driver, sil,
camera), calibration (probe, identify) and bench.
"""

from __future__ import annotations

import argparse
import signal
import sys

from vfm_drake.cli import (
    bench,
    calibration,
    cyclic_radius,
    experiments,
    hardware,
    manipulation,
    open_loop,
    perception,
)
from vfm_drake.cli.arguments import SCENARIO_TEXT_EXAMPLE, Parser
from vfm_drake.errors import InputError, Terminated, signals_raise

FAMILIES = (manipulation, experiments, cyclic_radius, open_loop, perception, hardware,
            calibration, bench)
# Exit statuses: bad input, and a stop by a signal (the shell's 128 + the signal's number).
EXIT_INPUT_ERROR = 2
EXIT_SIGINT = 128 + signal.SIGINT
EXIT_SIGTERM = 128 + signal.SIGTERM


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(prog="vfm-drake", description=(
        "Simulate the Vibratory Finger Manipulator (VFM) of Binyamin et al. with Drake."),
        epilog="A command that takes a scenario layers the shipped default, --scenario FILE "
               "and each --scenario-text YAML in turn, then its shorthand flags; for "
               f"example {SCENARIO_TEXT_EXAMPLE}.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    sub.required = True
    for family in FAMILIES:
        family.register(sub)
    return parser


def main(argv=None) -> int:
    """Runs one command; returns its exit status: 0, 2 for bad input (one line on stderr),
    130 after SIGINT (Ctrl+C) and 143 after SIGTERM (one line each)."""
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as e:  # --help's 0 goes on; a usage error is one line printed
        if e.code != EXIT_INPUT_ERROR:
            raise
        return EXIT_INPUT_ERROR
    try:
        with signals_raise():
            return args.func(args)
    except InputError as e:
        return _fail(args, f"error: {e}", EXIT_INPUT_ERROR)
    except BaseException as e:
        stop = _stop(e)
        if stop is None:
            raise
        return _fail(args, *stop)


def _stop(error: BaseException):
    """(line, exit status) if ``error`` is, or was caused by, SIGINT or SIGTERM (a signal
    during an import surfaces as the ImportError it caused), else None."""
    while error is not None:
        if isinstance(error, KeyboardInterrupt):
            return "interrupted (SIGINT)", EXIT_SIGINT
        if isinstance(error, Terminated):
            return "stopped (SIGTERM)", EXIT_SIGTERM
        error = error.__cause__ or error.__context__
    return None


def _fail(args, text: str, status: int) -> int:
    """``text`` on one line of stderr (after a progress bar's line, on a terminal)."""
    start = "\n" if sys.stderr.isatty() else ""
    sys.stderr.write(f"{start}vfm-drake {args.command}: {' '.join(text.split())}\n")
    return status
