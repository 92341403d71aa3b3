"""Property tests (hypothesis) of the command line and the scenario against hostile input:
every subcommand's numeric options with finite, huge, NaN, infinite, negative and non-
numeric values, every scenario field with any YAML value, and arbitrary bytes as a
scenario file. A value is either accepted, and then inside its documented range, or
refused with one line naming it; never a traceback. The long run of whole commands is
scripts/fuzz_cli.py's (10 000 cases); here a few dozen whole cheap commands run.
"""

import contextlib
import io
import json
import math
import os
import random

from fuzz_cases import (
    BASE,
    SPECIALS,
    field_value,
    numeric_range,
    options,
    random_case,
    scenario_fields,
    valid_value,
    yaml_scalar,
)
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from vfm_drake.cli import build_parser, main
from vfm_drake.config import load_scenario
from vfm_drake.config.ranges import CONTROLLER_RANGES, SCENARIO_RANGES
from vfm_drake.errors import InputError

QUICK = settings(max_examples=1000, deadline=None, database=None)
WHOLE_RUNS = settings(max_examples=60, deadline=None, database=None,
                      suppress_health_check=[HealthCheck.too_slow,
                                             HealthCheck.function_scoped_fixture])
NUMERIC = [(command, action) for command in BASE for action in options(command)
           if numeric_range(action) is not None]
NUMBER_TEXT = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-10**30, 10**30).map(str),
    st.sampled_from(SPECIALS),
    st.text(max_size=6))


def _parse(argv):
    """(namespace or None, stderr) of parsing ``argv``."""
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        try:
            return build_parser().parse_args(argv), err.getvalue()
        except SystemExit as e:
            assert e.code == 2
            return None, err.getvalue()


@QUICK
@given(st.sampled_from(NUMERIC), st.data())
def test_a_numeric_option_is_in_its_range_or_refused_naming_it(option, data):
    command, action = option
    count = 3 if action.nargs == 3 else 1
    values = [data.draw(NUMBER_TEXT) for _ in range(count)]
    flag = action.option_strings[0]
    args, err = _parse([command, *BASE[command], flag, *values])
    if args is None:
        assert err.count("\n") == 1 and flag in err, err
        return
    parsed = getattr(args, action.dest)
    allowed = numeric_range(action)
    for value in parsed if isinstance(parsed, list) else [parsed]:
        assert allowed.contains(value) and math.isfinite(value)


YAML_VALUE = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**30, 10**30),
    st.booleans(), st.none(), st.text(max_size=8),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=4),
    st.lists(st.lists(st.floats(-1, 1), min_size=2, max_size=2), max_size=6))


def _override(values: dict) -> dict:
    """{"contact.grip_force_n": 0.5} as {"contact": {"grip_force_n": 0.5}}."""
    sections = {}
    for name, value in values.items():
        *path, leaf = name.split(".")
        node = sections
        for part in path:
            node = node.setdefault(part, {})
        node[leaf] = value
    return sections


def _in_ranges(scenario) -> bool:
    for field, allowed in {**SCENARIO_RANGES, **CONTROLLER_RANGES}.items():
        value = scenario
        for part in field.split("."):
            value = getattr(value, part)
        if field.startswith("object.") and not scenario.object.outline_m:
            continue
        if not allowed.contains(value):
            return False
    return True


@QUICK
@given(st.sampled_from(scenario_fields()), YAML_VALUE)
def test_a_scenario_field_is_in_its_range_or_refused_naming_it(field, value):
    name, _ = field
    leaf = name.split(".")[-1]
    try:
        scenario = load_scenario(overrides=[yaml_scalar(_override({name: value}))])
    except InputError as e:
        assert "\n" not in str(e) and (leaf in str(e) or "scenario" in str(e)), str(e)
        return
    assert _in_ranges(scenario)


@QUICK
@given(st.binary(max_size=300) | st.text(max_size=200).map(str.encode))
def test_any_bytes_as_a_scenario_file_load_or_name_the_file(tmp_path_factory, data):
    path = tmp_path_factory.mktemp("scenario") / "any.yaml"
    path.write_bytes(data)
    try:
        scenario = load_scenario(str(path))
    except InputError as e:
        assert "\n" not in str(e) and str(e).startswith(f"--scenario {path}"), str(e)
        return
    assert _in_ranges(scenario)


def _run(argv, directory) -> tuple:
    """(exit status, stdout, stderr) of ``main(argv)`` run in ``directory``."""
    out, err = io.StringIO(), io.StringIO()
    previous = os.getcwd()
    os.chdir(directory)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            status = main(argv)
    finally:
        os.chdir(previous)
    return status, out.getvalue(), err.getvalue()


def _no_nan(text: str) -> bool:
    return not any(word in text.lower().split() for word in ("nan", "inf", "-inf"))


@WHOLE_RUNS
@given(st.randoms(use_true_random=False), st.sampled_from(["cycle", "averaged"]))
def test_a_short_drift_in_a_valid_extreme_scenario_runs_or_refuses_it(tmp_path, rng,
                                                                      fidelity):
    """Fields at the ends of their ranges together (a 0.1 g object under a 1e-4 kg m ERM
    at 1000 Hz): the run ends with finite numbers, or a cross-field check refuses it."""
    sections = _override({name: field_value(rng, name, kind, valid=True)
                          for name, kind in rng.sample(scenario_fields(), 3)})
    out = tmp_path / "drift.json"
    status, stdout, stderr = _run(
        ["drift", "--frequency-hz", str(valid_value(rng, BASE_FREQUENCY)), "--seconds",
         "0.05", "--fidelity", fidelity, "--scenario-text", yaml_scalar(sections), "--json",
         str(out)], tmp_path)
    if status == 2:
        assert stderr.count("\n") == 1
        return
    assert status == 0 and _no_nan(stdout), stdout
    json.loads(out.read_text(), parse_constant=_refuse)


BASE_FREQUENCY = numeric_range(next(a for a in options("drift") if a.dest == "frequency_hz"))


def _refuse(constant):
    raise ValueError(f"not strict JSON: {constant}")


@WHOLE_RUNS
@given(st.integers(0, 2**32 - 1))
def test_the_fuzz_script_s_cases_end_cleanly(tmp_path, seed):
    """A sample of scripts/fuzz_cli.py's hostile command lines, run whole."""
    rng = random.Random(seed)
    case = random_case(rng)
    while case.argv[0] in ("camera", "sil", "campaign"):  # seconds of start-up each
        case = random_case(rng)
    for name, data in case.files.items():
        (tmp_path / name).write_bytes(data)
    status, stdout, stderr = _run(case.argv, tmp_path)
    assert "Traceback" not in stderr
    if status == 2:
        assert stderr.strip().splitlines()[-1].startswith("vfm-drake"), stderr
    else:
        assert status == 0 and _no_nan(stdout), (case.argv, stdout)
