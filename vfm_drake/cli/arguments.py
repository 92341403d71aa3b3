"""The argument groups the commands share, each declared once, and the scenario they make.

A command's scenario is layered, the Drake way: the shipped defaults, then ``--scenario
FILE``, then each ``--scenario-text YAML`` in order (config.load_scenario), then the few
flags that are shorthands for a scenario field (SHORTHANDS: what a user types daily).
Values are checked after parsing and a bad one raises InputError naming the flag, which
the entry point prints as one line with exit status 2.
"""

from __future__ import annotations

import argparse
import dataclasses as dc
import inspect
import math
import sys

import yaml

from vfm_drake.errors import InputError

OBJECTS_HELP = "catalogue object: disk, rectangle, card, ruler, phone"
SCENARIO_TEXT_EXAMPLE = "--scenario-text '{controller: {duty_cycle: 0.4}}'"
# Flags that set one scenario field: argparse dest -> (the field, its value from the flag).
SHORTHANDS = {
    "fidelity": ("simulation.fidelity", str),
    "translation": ("controller.translation", str),
    "camera": ("camera.mode", str),
    "kick": ("controller.kick_short_way", lambda kick: kick == "short"),
    "timeout_s": ("controller.timeout_s", float),
    "camera_seed": ("camera.seed", int),
}


class Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line and exit status 2."""

    def error(self, message):
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        raise SystemExit(2)


def check_number(value: float, flag: str, allowed: str = "a finite number", *, low=None,
                 high=None, low_open: bool = False) -> float:
    """``value`` if it is finite and within [low, high] ((low, high] with ``low_open``),
    else InputError naming ``flag`` and ``allowed``."""
    ok = math.isfinite(value)
    if ok and low is not None:
        ok = value > low if low_open else value >= low
    if ok and high is not None:
        ok = value <= high
    if not ok:
        raise InputError(f"{flag} {value} is not allowed: must be {allowed}")
    return value


def check_positive(value: float | None, flag: str) -> float | None:
    """``value`` (None passes) if finite and > 0, else InputError naming ``flag``."""
    if value is None:
        return None
    return check_number(value, flag, "a finite number > 0", low=0, low_open=True)


def check_count(value: int, flag: str, low: int = 1, high: int | None = None) -> int:
    """An integer flag within [low, high], else InputError naming ``flag``."""
    if value < low or (high is not None and value > high):
        allowed = f"an integer >= {low}" if high is None else f"in [{low}, {high}]"
        raise InputError(f"{flag} {value} is not allowed: must be {allowed}")
    return value


def pose_from_arg(values, flag: str) -> tuple:
    """(r [m], phi [rad], psi [rad]) from a flag's R_MM PHI_DEG PSI_DEG (finite, r >= 0;
    the run checks r against the object's workspace)."""
    r_mm, phi_deg, psi_deg = (check_number(v, flag, "three finite numbers R_MM PHI_DEG "
                                           "PSI_DEG") for v in values)
    if r_mm < 0:
        raise InputError(f"{flag} r = {r_mm:g} mm is not allowed: must be >= 0")
    return (1e-3 * r_mm, math.radians(phi_deg), math.radians(psi_deg))


def lcm_url_from_arg(url: str) -> str:
    """Refuses LCM URLs that could leave this host: memq://, or udpm:// with ttl=0."""
    if url.startswith("memq://") or (url.startswith("udpm://") and url.endswith("?ttl=0")):
        return url
    raise InputError(f"--lcm-url {url} is not allowed: must be memq:// or "
                     "udpm://GROUP:PORT?ttl=0 (stays on this host)")


def scenario_from_args(args, *, initial_state=None):
    """The command's scenario: the defaults, ``--scenario``, each ``--scenario-text``, the
    shorthand flags given, then ``initial_state`` (an InitialState, or a function of the
    loaded one) if given; validated, and printed with --verbose."""
    from vfm_drake.cli.reporting import verbose_params
    from vfm_drake.config import ObjectParams, get_object, load_scenario, validate_scenario

    texts = args.scenario_text or ()
    for text in texts:
        try:
            yaml.safe_load(text)
        except yaml.YAMLError as e:
            raise InputError(f"--scenario-text {text!r} is not YAML: {_problem(e)}") from None
    try:
        scenario = load_scenario(args.scenario, overrides=texts)
    except yaml.YAMLError as e:  # the texts parsed above: the file's syntax
        raise InputError(f"--scenario {args.scenario} is not YAML: {_problem(e)}") from None
    if getattr(args, "object", None) is not None:
        scenario.object = ObjectParams(name=get_object(args.object).name)
    check_positive(getattr(args, "timeout_s", None), "--timeout-s")
    for dest, (field, convert) in SHORTHANDS.items():
        if getattr(args, dest, None) is not None:
            section, name = field.split(".")
            setattr(getattr(scenario, section), name, convert(getattr(args, dest)))
    if initial_state is not None:
        scenario.initial_state = (initial_state(scenario.initial_state)
                                  if callable(initial_state) else initial_state)
    validate_scenario(scenario)
    verbose_params(args, scenario)
    return scenario


def _problem(error: yaml.YAMLError) -> str:
    """A YAML syntax error in one line: what is wrong and where."""
    mark = getattr(error, "problem_mark", None)
    where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark else ""
    return " ".join(str(getattr(error, "problem", None) or error).split()) + where


def command(sub, name: str, func, *, help: str):
    """A subcommand's parser, running ``func(args)``; its description in --help is
    ``func``'s docstring."""
    p = sub.add_parser(name, help=help, description=inspect.cleandoc(func.__doc__ or ""))
    p.set_defaults(func=func)
    return p


def add_scenario(p) -> None:
    p.add_argument("--scenario", metavar="FILE", default=None,
                   help="YAML scenario layered over the shipped defaults, naming only the "
                        "fields it changes (every field: vfm_drake/config/scenario.py)")
    p.add_argument("--scenario-text", metavar="YAML", action="append", default=None,
                   help="YAML layered over --scenario, repeatable, applied in order, e.g. "
                        f"{SCENARIO_TEXT_EXAMPLE}; the shorthand flags apply last")


def add_object(p) -> None:
    p.add_argument("--object", default=None, metavar="NAME",
                   help=f"{OBJECTS_HELP}; shorthand for object: {{name: NAME}} (default: "
                        "the scenario's, disk)")


def add_fidelity(p, *, default: str | None = None) -> None:
    shown = "the scenario's, cycle" if default is None else (
        f"{default}, whatever the scenario says")
    p.add_argument("--fidelity", choices=("cycle", "averaged"), default=default,
                   help="cycle-resolved or averaged model; shorthand for "
                        f"simulation.fidelity (default: {shown})")


def add_seed(p, meaning: str) -> None:
    p.add_argument("--seed", type=int, default=None, help=f"{meaning} (default 0)")


def add_pose(p, flag: str, default, what: str) -> None:
    p.add_argument(flag, type=float, nargs=3, metavar=("R_MM", "PHI_DEG", "PSI_DEG"),
                   default=default, help=f"{what}: r [mm], phi [deg], psi [deg] (default "
                                         + " ".join(f"{v:g}" for v in default) + ")")


def add_motor(p) -> None:
    """The open-loop motor command (not scenario fields: the run's own command)."""
    p.add_argument("--frequency-hz", type=float, required=True, metavar="F",
                   help="ERM frequency [Hz] (0 = off)")
    p.add_argument("--duty", type=float, default=1.0, metavar="D",
                   help="duty cycle of the pulsed drive, in [0, 1] (default 1: constant)")
    p.add_argument("--pulse-period-s", type=float, default=0.1, metavar="P",
                   help="period of the duty-cycle pulses [s] (default 0.1)")


def check_motor(args) -> None:
    check_number(args.frequency_hz, "--frequency-hz", "a finite number >= 0 (0 = off)",
                 low=0)
    check_number(args.duty, "--duty", "in [0, 1]", low=0, high=1)
    check_positive(args.pulse_period_s, "--pulse-period-s")


def add_controller(p) -> None:
    p.add_argument("--translation", choices=("duty", "constant"), default=None,
                   help="translation drive: the pulsed Omega(t) or a constant one; "
                        "shorthand for controller.translation (default: the scenario's, "
                        "duty)")
    p.add_argument("--camera", choices=("rendered", "pose_noise"), default=None,
                   help="rendered ArUco camera or the pose_noise model; shorthand for "
                        "camera.mode (default: the scenario's, pose_noise)")
    p.add_argument("--kick", choices=("short", "same"), default=None,
                   help="kick so the object turns the short way, or always the same way as "
                        "the paper; shorthand for controller.kick_short_way (default: the "
                        "scenario's, short)")
    p.add_argument("--timeout-s", type=float, default=None,
                   help="give up after this long [s]; shorthand for controller.timeout_s "
                        "(default: the scenario's, 120)")


def add_outputs(p, *, json: bool = True, csv: str | None = None, plot: str | None = None,
                replay: bool = False) -> None:
    """--json, and with their contents given --csv and --plot; with ``replay`` the Meshcat
    flags (--meshcat, --meshcat-port, --html)."""
    if json:
        p.add_argument("--json", metavar="FILE", default=None,
                       help="write the results and parameters as JSON")
    if csv:
        p.add_argument("--csv", metavar="FILE", default=None, help=csv)
    if plot:
        p.add_argument("--plot", metavar="FILE.png", default=None, help=f"write a PNG of {plot}")
    if replay:
        p.add_argument("--meshcat", action="store_true",
                       help="draw the run on a live Meshcat server, print its URL (even "
                            "with --quiet) and keep serving it, with the run's replay, "
                            "until Ctrl+C")
        p.add_argument("--meshcat-port", type=int, default=None, metavar="PORT",
                       help="Meshcat's port (default: the first free one from 7000; 0 = "
                            "any free port)")
        p.add_argument("--html", metavar="FILE", default=None,
                       help="write a self-contained HTML replay of the run (opens offline)")
    add_verbosity(p)


def add_verbosity(p) -> None:
    group = p.add_mutually_exclusive_group()
    group.add_argument("--quiet", action="store_true", help="print nothing but errors")
    group.add_argument("--verbose", action="store_true",
                       help="also print the parameters and the timing, on stderr")


def add_trials(p, default: int, *, seeds: str, what: str = "number of trials") -> None:
    """--trials and the --seed of what is random in them (``seeds``)."""
    p.add_argument("--trials", type=int, default=default, help=f"{what} (default {default})")
    add_seed(p, f"seed of {seeds}")


def add_lcm(p, *, seconds: str | None = None) -> None:
    """--lcm-url and --log; with ``seconds`` (a long-running process's stop, e.g. "stop
    after this long [s] (default: at a signal)") also --seconds."""
    if seconds:
        p.add_argument("--seconds", type=float, default=None, help=seconds)
    p.add_argument("--lcm-url", default="udpm://239.255.76.67:7667?ttl=0", metavar="URL",
                   help="LCM URL: udpm://GROUP:PORT?ttl=0 or memq:// (default "
                        "udpm://239.255.76.67:7667?ttl=0, this host only)")
    p.add_argument("--log", metavar="FILE", default=None,
                   help="record the LCM traffic to FILE (replay with lcm-logplayer)")


def replaced(state, **fields):
    """``state`` (a dataclass) with the ``fields`` that are not None replaced."""
    return dc.replace(state, **{k: v for k, v in fields.items() if v is not None})
