"""load_scenario: the shipped defaults, the user's file and ``--scenario-text`` overrides,
layered through yaml_load_typed and validated; scenario_as_dict for the JSON outputs."""

from __future__ import annotations

import dataclasses as dc
from importlib import resources
from typing import Optional, Sequence

from pydrake.common.yaml import yaml_load_typed

from vfm_drake.config.schema import Scenario
from vfm_drake.config.validation import validate_scenario
from vfm_drake.errors import InputError

DEFAULT_SCENARIO_RESOURCE = "default_scenario.yaml"


def load_scenario(filename: Optional[str] = None, *, overrides: Sequence[str] = ()
                  ) -> Scenario:
    """Loads the shipped default scenario, then the user's YAML file over it (if given),
    then each YAML text of ``overrides`` over that in turn (``--scenario-text '{controller:
    {duty_cycle: 0.4}}'``): every layer names only the fields it changes.

    Raises InputError (one line, naming the field) on unknown keys, wrong types, values out
    of range or a missing file.
    """
    text = resources.files("vfm_drake.data").joinpath(DEFAULT_SCENARIO_RESOURCE).read_text()
    scenario = _load_yaml(text, Scenario(), "the default scenario")
    if filename is not None:
        try:
            with open(filename, encoding="utf-8") as f:
                text = f.read()
        except OSError as e:
            raise InputError(f"--scenario {filename}: cannot be read ({e.strerror})") from None
        scenario = _load_yaml(text, scenario, filename)
    for text in overrides:
        scenario = _load_yaml(text, scenario, "--scenario-text")
    return validate_scenario(scenario)


def _load_yaml(text: str, defaults: Scenario, where: str) -> Scenario:
    """``text`` read over ``defaults``; a parse or type error becomes one InputError line
    naming ``where`` the text came from."""
    try:
        return yaml_load_typed(schema=Scenario, data=text or "{}", defaults=defaults)
    except (RuntimeError, ValueError, TypeError, AssertionError) as e:
        message = " ".join(str(e).split()) or type(e).__name__
        raise InputError(f"scenario {where}: {message}") from None


def scenario_as_dict(scenario: Scenario) -> dict:
    """Every parameter of the scenario, SI units, for the JSON outputs."""
    return dc.asdict(scenario)
