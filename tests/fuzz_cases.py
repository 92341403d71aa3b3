"""Hostile command lines for the fuzz tests and scripts/fuzz_cli.py, drawn from the parser
itself (every subcommand's options, their ranges) and the scenario's schema (every field,
its range), so that a new option or field is fuzzed without a change here.

A case is a ``Case``: the argv of one ``vfm-drake`` command and the files it reads (a
scenario, written in the case's own directory). Each starts from its command's BASE, the
arguments that keep an accepted run short (a tenth of a second to a few simulated
seconds), then overrides one to three options with values from pools of boundaries,
specials (0, -0, nan, inf, 1e308, text), cheap valid values and mutated YAML.
"""

import dataclasses as dc
import math
import random
import typing

from vfm_drake.cli import build_parser
from vfm_drake.cli.reporting import OUTPUT_FLAGS
from vfm_drake.config import Scenario
from vfm_drake.config.ranges import CONTROLLER_RANGES, SCENARIO_RANGES

# Per command, the arguments that make an accepted run cheap; commands not here are not
# fuzzed (bench: no option but its outputs, and a fixed run of seconds).
BASE = {
    "manipulate": ["--timeout-s", "0.5", "--lcm-url", "memq://"],
    "campaign": ["--trials", "1", "--timeout-s", "0.5"],
    "tasks": ["--trials", "1", "--scenario-text", "{controller: {timeout_s: 0.3}}"],
    "cyclic": ["--trials", "1", "--seconds", "0.5"],
    "sweep-frequency": ["--frequencies-hz", "200", "--drift-seconds", "0.05",
                        "--rotation-seconds", "0.7"],
    "drift": ["--frequency-hz", "200", "--seconds", "0.05"],
    "simulate": ["--frequency-hz", "200", "--theta-deg", "0", "--seconds", "0.05"],
    "calibrate-averaged": ["--points", "2", "--cycles", "10", "--output", "table.yaml"],
    "perception-check": ["--frames", "2"],
    "driver": ["--can-interface", "virtual", "--can-channel", "fuzz", "--lcm-url", "memq://",
               "--seconds", "0.1"],
    "sil": ["--lcm-url", "memq://", "--seconds", "0.1"],
    "camera": ["--device", "video.avi", "--lcm-url", "memq://", "--seconds", "0.1"],
}
# Options an accepted run's length grows with: only small valid values are drawn.
CHEAP = {"seconds": [0.02, 0.05, 0.1, 0.3], "timeout_s": [0.05, 0.3, 0.6],
         "drift_seconds": [0.02, 0.05], "rotation_seconds": [0.7, 0.8],
         "trials": [1, 1, 2], "frames": [1, 2], "points": [2, 3], "cycles": [10, 12],
         "workers": [1, 2], "controller.timeout_s": [0.05, 0.3, 0.6],
         "controller.max_circle_initiation_s": [0.1, 1.0]}
# Options never drawn: --meshcat serves until Ctrl+C by design; --help prints and exits.
SKIPPED = {"meshcat", "help"}
SPECIALS = ["0", "-0", "-1", "1e-300", "1e-12", "1e308", "-1e308", "1e400", "inf", "-inf",
            "nan", "NaN", "", " ", "abc", "0x10", "1_000", "1e", "--", "5 5", "\u0661"]
YAML_SPECIALS = [0, -0.0, -1, 1e-300, 1e308, -1e308, math.inf, -math.inf, math.nan, "nan",
                 "inf", "lots", True, None, [], {}, [1, 2], 10**30, "1e3", 2**63]


@dc.dataclass
class Case:
    argv: list
    files: dict = dc.field(default_factory=dict)  # name -> bytes, in the case's directory


def options(command: str) -> list:
    """The argparse actions of ``command`` a case may override."""
    sub = build_parser()._subparsers._group_actions[0].choices[command]
    return [a for a in sub._actions if a.option_strings and a.dest not in SKIPPED]


def numeric_range(action):
    """The Range an option is checked against as it is parsed, or None."""
    return getattr(action.type, "allowed", None)


def scenario_fields(cls=Scenario, prefix="") -> list:
    """(dotted name, type) of every leaf field of the schema."""
    found = []
    for f in dc.fields(cls):
        if dc.is_dataclass(f.type):
            found += scenario_fields(f.type, f"{prefix}{f.name}.")
        else:
            found.append((f"{prefix}{f.name}", f.type))
    return found


def boundary_values(rng: random.Random, allowed) -> list:
    """Values at and just beyond the ends of ``allowed``, and one inside."""
    low, high = allowed.low, allowed.high
    values = [low, high, math.nextafter(low, -math.inf), math.nextafter(high, math.inf)]
    if math.isfinite(low) and math.isfinite(high):
        values.append(rng.uniform(low, high))
    if allowed.integer:
        values = [int(v) if math.isfinite(v) else v for v in values] + [low - 1, high + 1]
    return values


def option_value(rng: random.Random, action) -> list:
    """The argument strings of one draw for ``action`` (one, three for a pose, none for a
    switch)."""
    if action.nargs == 0:
        return []
    if action.dest in CHEAP and rng.random() < 0.5:
        return [str(rng.choice(CHEAP[action.dest]))]
    if action.choices:
        return [rng.choice([*action.choices, "x", ""])]
    if action.dest in OUTPUT_FLAGS:
        return [rng.choice(["out.json", "out.csv", "out.png", "", "/", ".", "/proc/x.json",
                            "/no/such/dir/x.json", "/dev/null", "table.yaml", "sub/"])]
    allowed = numeric_range(action)
    if allowed is None:
        return [_text_value(rng, action.dest)]
    count = 3 if action.nargs == 3 else (rng.choice([1, 2]) if action.nargs == "+" else 1)
    pool = SPECIALS + [repr(v) for v in boundary_values(rng, allowed)]
    if action.dest in CHEAP:  # its cheap values above; here only what must be refused
        pool = [text for text in pool if not _accepted(action, text)]
    return [rng.choice(pool) for _ in range(count)]


def _accepted(action, text: str) -> bool:
    try:
        action.type(text)
        return True
    except Exception:  # noqa: BLE001 - argparse's type errors, whatever they are
        return False


def _text_value(rng: random.Random, dest: str) -> str:
    pools = {"object": ["disk", "card", "ruler", "phone", "rectangle", "spoon", ""],
             "lcm_url": ["memq://", "udpm://239.255.76.67:99999?ttl=0", "udpm://1.2.3.4:7667",
                         "udpm://239.255.76.67:7667?ttl=1", "tcp://x", ""],
             "can_channel": ["fuzz", "", "x" * 300],
             "device": ["video.avi", "missing.avi", "scenario.yaml", ""],
             "scenario": ["scenario.yaml", "missing.yaml", ".", "/dev/null"]}
    return rng.choice(pools.get(dest, ["x", ""]))


def yaml_scalar(value) -> str:
    """``value`` in YAML flow syntax (floats as YAML's .nan, .inf)."""
    if isinstance(value, float):
        if math.isnan(value):
            return ".nan"
        if math.isinf(value):
            return ".inf" if value > 0 else "-.inf"
        return repr(value)
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    if isinstance(value, str):
        return '"' + value.replace('"', "") + '"'
    if isinstance(value, list):
        return "[" + ", ".join(yaml_scalar(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k}: {yaml_scalar(v)}" for k, v in value.items()) + "}"
    return str(value)


def valid_value(rng: random.Random, allowed):
    """A value in ``allowed``: an end, or one inside (log-uniform across decades)."""
    ends = [v for v, is_open in ((allowed.low, allowed.low_open),
                                 (allowed.high, allowed.high_open)) if not is_open]
    low, high = allowed.low, allowed.high
    if rng.random() < 0.5 and ends:
        value = rng.choice(ends)
    elif low > 0 and high / low > 100:
        value = math.exp(rng.uniform(math.log(low), math.log(high)))
    else:
        value = rng.uniform(low, high)
    return round(value) if allowed.integer else value


def field_value(rng: random.Random, name: str, kind, *, valid: bool = False):
    """A value for the scenario field ``name`` of type ``kind``: with ``valid`` one in its
    range (a cheap one for what lengthens a run), else anything."""
    if name in CHEAP and (valid or rng.random() < 0.5):
        return rng.choice(CHEAP[name])
    allowed = SCENARIO_RANGES.get(name) or CONTROLLER_RANGES.get(name)
    if allowed is not None and valid:
        return valid_value(rng, allowed)
    if allowed is not None and rng.random() < 0.6:
        return rng.choice(boundary_values(rng, allowed))
    if typing.get_origin(kind) is list:
        return rng.choice([[0.0, 0.0, 0.4], [0.0, 0.0], [math.nan, 0, 0.4], [1e308] * 3, [],
                           [[0, 0], [0.05, 0], [0, 0.05]], [[0, 0], [0.05, 0]],
                           [[0, 0], [math.nan, 0], [0, 0.05]], [[0, 0], [0, 0.05], [0.05, 0]],
                           [[0, 0], [0.05, 0], [0.05, 0.05], [0.01, 0.01], [0, 0.05]],
                           [[0.1 * math.cos(k / 100), 0.1 * math.sin(k / 100)]
                            for k in range(0, 628, 3)]])
    if kind is str:
        return rng.choice(["cycle", "averaged", "rendered", "pose_noise", "duty", "constant",
                           "calibrated", "none", "subpix", "apriltag", "DICT_4X4_50", "card",
                           "", "x" * 100, "missing.yaml", "\u00e9"])
    if kind is bool:
        return rng.choice([True, False, "yes", 1, None])
    return rng.choice(YAML_SPECIALS)


def scenario_text(rng: random.Random) -> str:
    """A scenario override naming one to four fields: half the time values in their
    ranges (extremes a run must survive), else anything (sometimes an unknown field)."""
    valid = rng.random() < 0.5
    sections = {}
    for _ in range(rng.choice([1, 1, 2, 3, 4])):
        name, kind = rng.choice(scenario_fields())
        if rng.random() < 0.05 and not valid:
            name = name + "x"
        *path, leaf = name.split(".")
        node = sections
        for part in path:
            node = node.setdefault(part, {})
        node[leaf] = field_value(rng, name, kind, valid=valid)
    return yaml_scalar(sections)


def mutated_file(rng: random.Random, text: str) -> bytes:
    """``text`` as a file, sometimes broken: a tab, cut short, a NUL, a key twice, a
    tag, Latin-1, a second document, an alias bomb."""
    data = text.encode()
    breakage = rng.choice(["none", "none", "tab", "cut", "nul", "twice", "tag", "latin1",
                           "documents", "bomb", "empty"])
    if breakage == "tab":
        data = b"\t" + data
    elif breakage == "cut":
        data = data[:rng.randrange(max(1, len(data)))]
    elif breakage == "nul":
        data = data[:len(data) // 2] + b"\x00" + data[len(data) // 2:]
    elif breakage == "twice":
        data = data + b"\n" + data
    elif breakage == "tag":
        data = b"!!python/object/apply:os.system [x]"
    elif breakage == "latin1":
        data = b"object: {name: d\xe9sk}"
    elif breakage == "documents":
        data = data + b"\n---\n" + data
    elif breakage == "bomb":
        data = b"a: &a [1,1,1,1,1,1,1,1,1,1]\n" + b"".join(
            b"%c: &%c [" % (98 + i, 98 + i) + b", ".join([b"*%c" % (97 + i)] * 10) + b"]\n"
            for i in range(6))
    elif breakage == "empty":
        data = b""
    return data


def random_case(rng: random.Random) -> Case:
    """One hostile command line."""
    command = rng.choice(list(BASE))
    argv, files = [command, *BASE[command]], {}
    actions = options(command)
    takes_scenario = any(a.dest == "scenario" for a in actions)
    for _ in range(rng.choice([1, 1, 2, 3])):
        if takes_scenario and rng.random() < 0.4:
            if rng.random() < 0.7:
                argv += ["--scenario-text", scenario_text(rng)]
            else:
                files["scenario.yaml"] = mutated_file(rng, scenario_text(rng))
                argv += ["--scenario", "scenario.yaml"]
        else:
            action = rng.choice(actions)
            argv += [rng.choice(action.option_strings), *option_value(rng, action)]
    return Case(argv, files)
