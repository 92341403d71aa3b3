"""load_scenario: the shipped defaults, the user's file and ``--scenario-text`` overrides,
each read strictly (vfm_drake.config.strict_yaml), checked against the schema's field
names and types (naming the field and its line), layered through yaml_load_typed and
validated; scenario_as_dict for the JSON outputs."""

from __future__ import annotations

import dataclasses as dc
import typing
from importlib import resources
from typing import Optional, Sequence

import yaml
from pydrake.common.yaml import yaml_load_typed

from vfm_drake.config import strict_yaml
from vfm_drake.config.schema import Scenario
from vfm_drake.config.validation import validate_scenario
from vfm_drake.errors import InputError

DEFAULT_SCENARIO_RESOURCE = "default_scenario.yaml"
# How much of an override's text an error quotes.
_QUOTED_CHARS = 40


def load_scenario(filename: Optional[str] = None, *, overrides: Sequence[str] = ()
                  ) -> Scenario:
    """Loads the shipped default scenario, then the user's YAML file over it (if given),
    then each YAML text of ``overrides`` over that in turn (``--scenario-text '{controller:
    {duty_cycle: 0.4}}'``): every layer names only the fields it changes.

    Raises InputError (one line, naming the file or text, the field and the line) on YAML
    that is not plain YAML or has a key twice, unknown keys, wrong types, values out of
    range or a file that cannot be read.
    """
    text = resources.files("vfm_drake.data").joinpath(DEFAULT_SCENARIO_RESOURCE).read_text()
    scenario = load_layer(text, Scenario(), "the default scenario")
    if filename is not None:
        where = f"--scenario {filename}"
        scenario = load_layer(strict_yaml.read_file(filename, where), scenario, where)
    for text in overrides:
        shown = text if len(text) <= _QUOTED_CHARS else text[:_QUOTED_CHARS] + "..."
        scenario = load_layer(text, scenario, f"--scenario-text {shown!r}")
    return validate_scenario(scenario)


def load_layer(text: str, defaults, where: str):
    """``text`` read over ``defaults`` (a dataclass); any error is one InputError naming
    ``where`` the text came from. Not validated."""
    data = strict_yaml.parse(text, where)
    if data is None:  # empty, or only comments
        return defaults
    if not isinstance(data, dict):
        raise InputError(f"{where}: must be a mapping of sections (e.g. "
                         f"{{contact: {{grip_force_n: 0.5}}}}), not {type(data).__name__}")
    check_fields(data, type(defaults), "", where)
    try:
        return yaml_load_typed(schema=type(defaults), data=text, defaults=defaults)
    except (RuntimeError, ValueError, TypeError, AssertionError, yaml.YAMLError) as e:
        message = " ".join(str(e).split()) or type(e).__name__
        raise InputError(f"{where}: {message}") from None


def check_fields(data: dict, schema, prefix: str, where: str) -> None:
    """Each key of ``data`` a field of the dataclass ``schema``, a section a mapping and a
    value of its field's type; InputError naming the dotted field and its line."""
    fields = {f.name: f.type for f in dc.fields(schema)}
    lines = getattr(data, "lines", {})
    for key, value in data.items():
        if not prefix and isinstance(key, str) and key.startswith("_"):
            continue  # yaml_load_typed drops the root's private keys (YAML templates)
        at = f"{where} line {lines.get(key, '?')}"
        field = f"{prefix}{key}"
        if key not in fields:
            section = f"{prefix[:-1]}'s" if prefix else "the scenario's"
            raise InputError(f"{at}: {field} is not a field: {section} are "
                             + ", ".join(fields))
        kind = fields[key]
        if dc.is_dataclass(kind):
            if not isinstance(value, dict):
                raise _wrong_type(at, field, value, "a mapping of its fields")
            check_fields(value, kind, field + ".", where)
        elif not _has_type(value, kind):
            raise _wrong_type(at, field, value, _TYPE_NAMES.get(kind, str(kind)))


_TYPE_NAMES = {float: "a number", int: "an integer", bool: "true or false",
               str: "a string",
               typing.Union[str, float]: "a word or a number with a decimal point",
               list[float]: "a list of numbers",
               list[list[float]]: "a list of [x, y] lists of numbers"}


def _has_type(value, kind) -> bool:
    """Whether yaml_load_typed turns ``value`` into ``kind`` without loss (its rules:
    int to float, integral float to int, numeric strings to numbers)."""
    if typing.get_origin(kind) is typing.Union:  # yaml_load_typed's sum types take no int
        options = typing.get_args(kind)
        if isinstance(value, int) and not isinstance(value, bool) and int not in options:
            return False
        return any(_has_type(value, option) for option in options)
    if typing.get_origin(kind) is list:
        (item,) = typing.get_args(kind)
        return isinstance(value, list) and all(_has_type(v, item) for v in value)
    if isinstance(value, bool) or kind is bool:
        return kind is bool and (isinstance(value, bool) or value in ("true", "false"))
    if kind is float:
        return isinstance(value, (int, float)) or (isinstance(value, str) and _parses(float, value))
    if kind is int:
        return (isinstance(value, int) or (isinstance(value, float) and value.is_integer())
                or (isinstance(value, str) and _parses(int, value)))
    return isinstance(value, kind)


def _parses(kind, text: str) -> bool:
    try:
        kind(text)
        return True
    except (ValueError, OverflowError):
        return False


def _wrong_type(at: str, field: str, value, allowed: str) -> InputError:
    shown = repr(value)
    shown = shown if len(shown) <= _QUOTED_CHARS else shown[:_QUOTED_CHARS] + "..."
    return InputError(f"{at}: {field} = {shown} is not allowed: must be {allowed}")


def scenario_as_dict(scenario: Scenario) -> dict:
    """Every parameter of the scenario, SI units, for the JSON outputs."""
    return dc.asdict(scenario)
