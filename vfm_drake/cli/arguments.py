"""The argument groups the commands share, each declared once, and the scenario they make.

A command's scenario is layered, the Drake way: the shipped defaults, then ``--scenario
FILE``, then each ``--scenario-text YAML`` in order (config.load_scenario), then the few
flags that are shorthands for a scenario field (SHORTHANDS: what a user types daily).

Every numeric flag is checked as it is parsed against its documented range (``number``;
the ranges below, and vfm_drake.config.ranges for the scenario's fields and the caps of a
run): a bad one is one line naming the flag, the value and the range, exit status 2.
"""

from __future__ import annotations

import argparse
import dataclasses as dc
import inspect
import math
import os
import re
import sys

from vfm_drake.config.checks import Range
from vfm_drake.config.ranges import (
    CONTROLLER_RANGES,
    MAX_FREQUENCY_HZ,
    MAX_SEED,
    MAX_SIMULATED_S,
    MAX_TRIALS,
    MAX_WALL_S,
    PULSE_PERIOD_S,
    SCENARIO_RANGES,
)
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
# The flags' ranges. Simulated and wall-clock durations, trials and seeds: the caps of
# vfm_drake.config.ranges.
SECONDS = Range(0.0, MAX_SIMULATED_S, "s", low_open=True)
WALL_SECONDS = Range(0.0, MAX_WALL_S, "s", low_open=True)
TRIALS = Range(1, MAX_TRIALS, integer=True)
# A worker is one CPU-bound simulation: more than the CPUs this process may use cannot
# finish sooner, and each holds its own Drake (~250 MB).
WORKERS = Range(1, len(os.sched_getaffinity(0)), integer=True,
                note="(the CPUs this process may use)")
SEED = Range(0, MAX_SEED, integer=True)
# The open-loop motor command: the firmware's ranges (0 = off).
FREQUENCY_HZ = Range(0.0, MAX_FREQUENCY_HZ, "Hz", note="(0 = off)")
DUTY = Range(0.0, 1.0)
# A flag's angle [deg]: one turn either way names every angle.
ANGLE_DEG = Range(-360.0, 360.0, "deg")
# A start or goal distance [mm] and the start's rates [deg/s]: the scenario's ranges.
R_MM = SCENARIO_RANGES["initial_state.r_m"].scaled(1e3, "mm")
RATE_DEG_S = SCENARIO_RANGES["initial_state.psidot_rad_s"].scaled(180 / math.pi, "deg/s")
PORT = Range(0, 65535, integer=True)


class Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line and exit status 2, and a flag's value out
    of its range reads like every other bad input: "--frames 0 is not allowed: ..."."""

    def error(self, message):
        ours = re.fullmatch(r"argument (-[^:/ ]+)[^:]*: (.*(?:is not allowed|is not a number"
                            r"|is not an integer): .*)", message)
        if ours:
            message = f"{ours[1]} {ours[2]}"
        sys.stderr.write(f"{self.prog}: error: {' '.join(message.split())}\n")
        raise SystemExit(2)


def number(allowed: Range):
    """An argparse ``type``: the flag's text as a number (an int if ``allowed.integer``)
    in ``allowed``, else one line naming the value and the range (argparse adds the flag
    and exits with status 2)."""
    kind = int if allowed.integer else float

    def convert(text: str):
        try:
            value = kind(text)
        except (ValueError, OverflowError):
            raise argparse.ArgumentTypeError(
                f"{text!r} is not {'an integer' if allowed.integer else 'a number'}: must be "
                f"{allowed.describe()}") from None
        if not allowed.contains(value):
            raise argparse.ArgumentTypeError(f"{text} is not allowed: must be "
                                             f"{allowed.describe()}")
        return value

    convert.__name__ = "number"
    convert.allowed = allowed  # what --help says, and what the fuzz tests probe
    return convert


def check_count(values, flag: str, high: int) -> None:
    """InputError naming ``flag`` if it was given more than ``high`` values."""
    if len(values) > high:
        raise InputError(f"{flag} with {len(values)} values is not allowed: must be at most "
                         f"{high}")


def pose_from_arg(values, flag: str) -> tuple:
    """(r [m], phi [rad], psi [rad]) from a flag's R_MM PHI_DEG PSI_DEG, each in its range
    (the run checks r against the object's workspace)."""
    for value, name, allowed in zip(values, ("r", "phi", "psi"), (R_MM, ANGLE_DEG, ANGLE_DEG)):
        if not allowed.contains(value):
            raise InputError(f"{flag} {name} = {value:g} is not allowed: must be "
                             f"{allowed.describe()}")
    r_mm, phi_deg, psi_deg = values
    return (1e-3 * r_mm, math.radians(phi_deg), math.radians(psi_deg))


def lcm_url_from_arg(url: str) -> str:
    """Refuses LCM URLs that could leave this host: memq://, or udpm:// with ttl=0."""
    if url.startswith("memq://") or (url.startswith("udpm://") and url.endswith("?ttl=0")):
        return url
    raise InputError(f"--lcm-url {url} is not allowed: must be memq:// or "
                     "udpm://GROUP:PORT?ttl=0 (stays on this host)")


def scenario_from_args(args, *, initial_state=None, overrides=()):
    """The command's scenario: the defaults, ``--scenario``, each ``--scenario-text``, then
    ``overrides`` (YAML texts the command imposes), the shorthand flags given, then
    ``initial_state`` (an InitialState, or a function of the loaded one) if given;
    validated, and printed with --verbose."""
    from vfm_drake.cli.reporting import verbose_params
    from vfm_drake.config import ObjectParams, get_object, load_scenario, validate_scenario

    scenario = load_scenario(args.scenario, overrides=[*(args.scenario_text or ()),
                                                       *overrides])
    if getattr(args, "object", None) is not None:
        scenario.object = ObjectParams(name=get_object(args.object).name)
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


def command(sub, name: str, func, *, help: str):
    """A subcommand's parser, running ``func(args)``; its description in --help is
    ``func``'s docstring."""
    p = sub.add_parser(name, help=help, description=inspect.cleandoc(func.__doc__ or ""))
    p.set_defaults(func=func)
    return p


def add_scenario(p) -> None:
    p.add_argument("--scenario", metavar="FILE", default=None,
                   help="YAML scenario layered over the shipped defaults, naming only the "
                        "fields it changes (every field: vfm_drake/config/schema.py, its range: "
                        "vfm_drake/config/ranges.py)")
    p.add_argument("--scenario-text", metavar="YAML", action="append", default=None,
                   help="YAML layered over --scenario, repeatable, applied in order, e.g. "
                        f"{SCENARIO_TEXT_EXAMPLE}; the shorthand flags apply last")


def add_object(p) -> None:
    p.add_argument("--object", default=None, metavar="NAME",
                   help=f"{OBJECTS_HELP}; shorthand for object: {{name: NAME}} (default: "
                        "the scenario's, disk)")


def add_fidelity(p, *, default: str | None = None,
                 choices: tuple[str, ...] = ("cycle", "averaged")) -> None:
    """--fidelity; ``choices`` adds "multibody" (the MultibodyPlant reference, for spot
    checks) where a command offers it."""
    shown = "the scenario's, cycle" if default is None else (
        f"{default}, whatever the scenario says")
    p.add_argument("--fidelity", choices=choices, default=default,
                   help=" or ".join(choices) + " model; shorthand for "
                        f"simulation.fidelity (default: {shown})")


def option(p, flag: str, allowed: Range, help: str, **kwargs) -> None:
    """A numeric flag checked against ``allowed`` as it is parsed; its help ends with
    the range."""
    p.add_argument(flag, type=number(allowed), help=f"{help}; {allowed.describe()}",
                   **kwargs)


def add_seed(p, meaning: str) -> None:
    option(p, "--seed", SEED, f"{meaning} (default 0)", default=None)


def add_pose(p, flag: str, default, what: str) -> None:
    p.add_argument(flag, type=number(Range(-math.inf, math.inf)), nargs=3,
                   metavar=("R_MM", "PHI_DEG", "PSI_DEG"), default=default,
                   help=f"{what}: r [mm] {R_MM.describe()}, phi and psi [deg] "
                        f"{ANGLE_DEG.describe()} (default "
                        + " ".join(f"{v:g}" for v in default) + ")")


def add_motor(p) -> None:
    """The open-loop motor command (not scenario fields: the run's own command), in the
    firmware's ranges."""
    option(p, "--frequency-hz", FREQUENCY_HZ, "ERM frequency [Hz]", required=True,
           metavar="F")
    option(p, "--duty", DUTY, "duty cycle of the pulsed drive (default 1: constant)",
           default=1.0, metavar="D")
    option(p, "--pulse-period-s", PULSE_PERIOD_S, "period of the duty-cycle pulses [s] "
           "(default 0.1)", default=0.1, metavar="P")


def add_seconds(p, default: float | None, what: str, *, wall: bool = False,
                flag: str = "--seconds") -> None:
    """A duration flag [s]: simulated time, or with ``wall`` a hardware process's wall
    clock."""
    option(p, flag, WALL_SECONDS if wall else SECONDS, what, default=default)


def add_camera(p) -> None:
    p.add_argument("--camera", choices=("rendered", "pose_noise"), default=None,
                   help="rendered ArUco camera or the pose_noise model; shorthand for "
                        "camera.mode (default: the scenario's, pose_noise)")


def add_controller(p) -> None:
    p.add_argument("--translation", choices=("duty", "constant"), default=None,
                   help="translation drive: the pulsed Omega(t) or a constant one; "
                        "shorthand for controller.translation (default: the scenario's, "
                        "duty)")
    add_camera(p)
    p.add_argument("--kick", choices=("short", "same"), default=None,
                   help="kick so the object turns the short way, or always the same way as "
                        "the paper; shorthand for controller.kick_short_way (default: the "
                        "scenario's, short)")
    option(p, "--timeout-s", CONTROLLER_RANGES["controller.timeout_s"],
           "give up after this long [s]; shorthand for controller.timeout_s (default: the "
           "scenario's, 120)", default=None)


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
        option(p, "--meshcat-port", PORT, "Meshcat's port (default: the first free one "
               "from 7000; 0 = any free port)", default=None, metavar="PORT")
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
    option(p, "--trials", TRIALS, f"{what} (default {default})", default=default)
    add_seed(p, f"seed of {seeds}")


def add_engine(p) -> None:
    """--workers, --engine and --ray-address: where the command's simulations run
    (vfm_drake.experiments.engine); the results do not depend on them."""
    option(p, "--workers", WORKERS, "local worker processes (default 1), or with --engine "
           "ray and no --ray-address the CPUs of the Ray instance started here; results do "
           "not depend on it", default=1)
    p.add_argument("--engine", choices=("local", "ray"), default="local",
                   help="run the simulations on this machine's process pool (default) or on "
                        "Ray (the [cluster] extra; docs/cluster.md)")
    p.add_argument("--ray-address", type=ray_address, default=None, metavar="ADDRESS",
                   help="with --engine ray: auto (the cluster `ray start` runs here) or "
                        "HOST:PORT of a head node (default: start a Ray instance here)")


def ray_address(text: str) -> str:
    """An argparse ``type``: "auto" or HOST:PORT."""
    host, _, port = text.rpartition(":")
    if text == "auto" or (host and port.isdigit() and PORT.contains(int(port))):
        return text
    raise argparse.ArgumentTypeError(f"{text} is not allowed: must be auto or HOST:PORT "
                                     f"(a port {PORT.describe()})")


def engine_from_args(args):
    """The Engine of --engine, --workers and --ray-address; InputError if Ray is asked for
    and not installed, or --ray-address comes without it."""
    from vfm_drake.experiments.engine import Engine, import_ray

    if args.ray_address is not None and args.engine != "ray":
        raise InputError(f"--ray-address {args.ray_address} is not allowed with --engine "
                         f"{args.engine}: must come with --engine ray")
    if args.engine == "ray":
        import_ray()
    return Engine(kind=args.engine, workers=args.workers, ray_address=args.ray_address)


def add_table_one(p, *, seeds: str, csv: str, plot: str) -> None:
    """The options of a study of Table I's trials (campaign, robustness): the object, 100
    trials and their seed (``seeds``: what it draws), the engine, the averaged model, the
    controller, the scenario, the outputs (``csv``: what a row holds besides the trial's
    result; ``plot``: the figure) and --resume."""
    add_object(p)
    add_trials(p, 100, seeds=seeds)
    add_engine(p)
    add_fidelity(p, default="averaged")
    add_controller(p)
    add_scenario(p)
    add_outputs(p, csv=f"one row per trial{csv}, each written whole as its trial finishes (a "
                "previous file is kept until the first), sorted by trial at the end",
                plot=plot)
    p.add_argument("--resume", action="store_true",
                   help="continue the run whose rows are in --csv: only the trials without a "
                        "row run (a CSV from other settings is refused)")


def add_lcm(p, *, seconds: str | None = None) -> None:
    """--lcm-url and --log; with ``seconds`` (a long-running process's stop, e.g. "stop
    after this long [s] (default: at a signal)") also --seconds."""
    if seconds:
        add_seconds(p, None, seconds, wall=True)
    p.add_argument("--lcm-url", default="udpm://239.255.76.67:7667?ttl=0", metavar="URL",
                   help="LCM URL: udpm://GROUP:PORT?ttl=0 or memq:// (default "
                        "udpm://239.255.76.67:7667?ttl=0, this host only)")
    p.add_argument("--log", metavar="FILE", default=None,
                   help="record the LCM traffic to FILE (replay with lcm-logplayer)")


def replaced(state, **fields):
    """``state`` (a dataclass) with the ``fields`` that are not None replaced."""
    return dc.replace(state, **{k: v for k, v in fields.items() if v is not None})
