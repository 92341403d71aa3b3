"""The ``vfm-drake`` command line: one entry point, one subcommand per job.

Every subcommand prints a short summary to stdout and, with ``--json FILE``, writes its
results with every parameter it ran with (SI units). A command's scenario is the shipped
default, then ``--scenario FILE``, then each ``--scenario-text YAML``, then the shorthand
flags (vfm_drake.cli.arguments). Bad input exits with status 2 and one line on stderr
naming the field and what is allowed.

The commands live by family: manipulation (manipulate, campaign), experiments (tasks,
cyclic, sweep-frequency), open_loop (drift, simulate, calibrate-averaged), perception
(perception-check), hardware (driver, sil, camera) and bench.
"""

from __future__ import annotations

import argparse
import sys

from vfm_drake.cli import bench, experiments, hardware, manipulation, open_loop, perception
from vfm_drake.cli.arguments import SCENARIO_TEXT_EXAMPLE, Parser
from vfm_drake.errors import InputError

FAMILIES = (manipulation, experiments, open_loop, perception, hardware, bench)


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
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except InputError as e:
        sys.stderr.write(f"vfm-drake {args.command}: error: {e}\n")
        return 2
