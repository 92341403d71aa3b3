"""The scenario: its schema (dataclasses with units and sources), loading from YAML, its
validation, and the catalogue of objects. Everything a run needs is a ``Scenario``."""

from vfm_drake.config.objects import OBJECT_CATALOGUE, get_object, thin_object_from_params  # noqa: F401
from vfm_drake.config.scenario import *  # noqa: F401,F403
