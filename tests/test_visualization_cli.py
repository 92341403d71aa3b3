"""The command line a new user meets: help on every subcommand, --quiet and --verbose, and
the visual flags' bad input."""

import argparse
import subprocess
import sys

import pytest

from vfm_drake.cli import build_parser, main

SHORT_RUN = ["simulate", "--object", "card", "--theta-deg", "0", "--frequency-hz", "240",
             "--seconds", "0.05", "--fidelity", "averaged"]


def _subcommands():
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    helps = {choice.dest: choice.help for choice in sub._choices_actions}
    return sub.choices, helps


def test_top_level_help_lists_every_subcommand_with_one_line():
    result = subprocess.run([sys.executable, "-m", "vfm_drake.cli", "--help"],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0
    parsers, helps = _subcommands()
    for name in parsers:
        assert name in result.stdout
        assert helps[name] and "\n" not in helps[name]
        assert helps[name] in " ".join(result.stdout.split())


@pytest.mark.parametrize("command", sorted(_subcommands()[0]))
def test_each_subcommand_help_exits_0_and_gives_defaults_and_units(command):
    result = subprocess.run([sys.executable, "-m", "vfm_drake.cli", command, "--help"],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0 and "usage" in result.stdout
    parser = _subcommands()[0][command]
    for action in parser._actions:
        if action.help in (None, argparse.SUPPRESS) or action.dest == "help":
            continue
        if action.default not in (None, False) and not action.required:
            assert "default" in action.help, f"{command} {action.option_strings}: no default"
        if action.type is float:
            assert "[" in action.help, f"{command} {action.option_strings}: no unit"


def test_quiet_prints_nothing_and_verbose_adds_parameters_and_timing(capsys):
    assert main([*SHORT_RUN, "--quiet"]) == 0
    quiet = capsys.readouterr()
    assert quiet.out == "" and quiet.err == ""
    assert main([*SHORT_RUN, "--verbose"]) == 0
    verbose = capsys.readouterr()
    assert "card" in verbose.out
    assert "static_friction" in verbose.err and "x real time" in verbose.err


def test_quiet_and_verbose_together_are_refused():
    result = subprocess.run([sys.executable, "-m", "vfm_drake.cli", *SHORT_RUN, "--quiet",
                             "--verbose"], capture_output=True, text=True, timeout=60)
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("extra, field", [
    (["--meshcat", "--meshcat-port", "80"], "--meshcat-port"),
    (["--html", "/no/such/dir/run.html"], "--html"),
    (["--plot", "/no/such/dir/run.png"], "--plot"),
])
def test_bad_visual_flags_are_one_line_and_exit_2(extra, field):
    result = subprocess.run([sys.executable, "-m", "vfm_drake.cli", *SHORT_RUN, *extra],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and field in lines[0], result.stderr
