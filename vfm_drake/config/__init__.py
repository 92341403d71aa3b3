"""The scenario: its schema (dataclasses with units and sources), loading from YAML, its
validation, and the catalogue of objects. Everything a run needs is a ``Scenario``.

- ``schema``: the dataclasses (``controller``: ControllerParams, the controller's own;
  ``uncertainty``: UncertaintyParams, the ranges the robustness study draws from).
- ``loading``: load_scenario (defaults, file, overrides), scenario_as_dict.
- ``validation``: validate_scenario, with the field checks of ``checks``.
- ``objects``: the catalogue of thin objects, and a scenario's object as a ThinObject.
"""

from vfm_drake.config.controller import TRANSLATION_MODES, ControllerParams
from vfm_drake.config.loading import load_scenario, scenario_as_dict
from vfm_drake.config.objects import OBJECT_CATALOGUE, get_object, thin_object_from_params
from vfm_drake.config.schema import (
    AVERAGED_RESISTANCES,
    CAMERA_MODES,
    CORNER_REFINEMENTS,
    FIDELITIES,
    CameraParams,
    ContactParams,
    ErmParams,
    ImageDegradationParams,
    InitialState,
    MarkerParams,
    ObjectParams,
    PoseNoiseParams,
    Scenario,
    SimulationParams,
    SteeringParams,
)
from vfm_drake.config.uncertainty import UncertaintyParams
from vfm_drake.config.validation import validate_scenario

__all__ = [
    "AVERAGED_RESISTANCES", "CAMERA_MODES", "CORNER_REFINEMENTS", "FIDELITIES",
    "OBJECT_CATALOGUE", "TRANSLATION_MODES",
    "CameraParams", "ContactParams", "ControllerParams", "ErmParams",
    "ImageDegradationParams", "InitialState", "MarkerParams", "ObjectParams",
    "PoseNoiseParams", "Scenario", "SimulationParams", "SteeringParams", "UncertaintyParams",
    "get_object", "load_scenario", "scenario_as_dict", "thin_object_from_params",
    "validate_scenario",
]
