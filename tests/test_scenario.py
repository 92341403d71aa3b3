"""The scenario: layering (shipped defaults, the user's file, --scenario-text overrides),
the schema's types, and validation naming the bad field."""

import dataclasses as dc

import pytest
from pydrake.common.yaml import yaml_dump

import vfm_drake.config as config
from vfm_drake.config import (
    ControllerParams,
    Scenario,
    load_scenario,
    scenario_as_dict,
    schema,
    validate_scenario,
)
from vfm_drake.errors import InputError


def test_overrides_layer_over_the_file_in_order(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text("contact:\n  static_friction: 0.7\ncontroller:\n  duty_cycle: 0.3\n")
    scenario = load_scenario(str(path), overrides=[
        "{controller: {duty_cycle: 0.4}}",
        "{controller: {duty_cycle: 0.45}, camera: {mode: rendered}}"])
    assert scenario.controller.duty_cycle == 0.45  # the last layer wins
    assert scenario.contact.static_friction == 0.7  # the file's, untouched by overrides
    assert scenario.camera.mode == "rendered"
    defaults = load_scenario()
    assert scenario.contact.kinetic_friction == defaults.contact.kinetic_friction
    assert scenario.object.name == defaults.object.name == "disk"  # the shipped default
    assert scenario.controller.pulse_period_s == ControllerParams().pulse_period_s


@pytest.mark.parametrize("override, message", [
    ("{controller: {duty_cycel: 0.4}}", r"--scenario-text.*duty_cycel"),
    ("{contact: {kinetic_friction: 0.9}}", r"contact\.kinetic_friction = 0\.9.*<= contact"),
    ("{camera: {width_px: 12.5}}", r"--scenario-text"),
])
def test_a_bad_override_is_one_line_naming_it(override, message):
    with pytest.raises(InputError, match=message) as error:
        load_scenario(overrides=[override])
    assert "\n" not in str(error.value)


def test_a_missing_file_is_named(tmp_path):
    with pytest.raises(InputError, match=r"--scenario .*nope\.yaml: cannot be read"):
        load_scenario(str(tmp_path / "nope.yaml"))


def test_scenario_as_dict_loads_back_as_the_same_scenario():
    """What the JSON outputs record is a complete scenario: fed back as an override it
    gives the run's scenario again."""
    scenario = load_scenario(overrides=["{object: {name: card}, controller: {duty_cycle: 0.4}}"])
    recorded = scenario_as_dict(scenario)
    again = load_scenario(overrides=[yaml_dump(recorded)])
    assert scenario_as_dict(again) == recorded


def _field_types(cls):
    for f in dc.fields(cls):
        yield f"{cls.__name__}.{f.name}", f.type
        if dc.is_dataclass(f.type):
            yield from _field_types(f.type)


def test_the_schema_holds_real_types():
    """yaml_load_typed reads each field's type: a string annotation (what
    ``from __future__ import annotations`` would leave) is not a type to it."""
    strings = [name for name, t in _field_types(Scenario) if isinstance(t, str)]
    assert not strings, strings


def test_the_package_exports_every_section():
    sections = {t.__name__ for _, t in _field_types(Scenario) if dc.is_dataclass(t)}
    assert sections | {"Scenario"} <= set(config.__all__)
    assert sections == {name for name in vars(schema) if name.endswith("Params")} | {
        "InitialState", "ControllerParams"}
    assert all(hasattr(config, name) for name in config.__all__)


@pytest.mark.parametrize("section, field, value, message", [
    ("simulation", "fused_block_period_s", 0.0105,
     r"fused_block_period_s.*whole multiple of steering\.control_period_s"),
    ("simulation", "cycle_time_step_s", 3e-4, r"cycle_time_step_s.*16 steps per 300 Hz"),
    ("simulation", "cycle_time_step_s", 0.01 / 75,  # divides the block, not the tick
     r"cycle_time_step_s.*whole divisor of steering\.control_period_s"),
    ("simulation", "averaged_time_step_s", 2.5e-3,
     r"averaged_time_step_s.*whole multiple of steering\.control_period_s"),
    ("steering", "breakaway_duty", 1.0, r"steering\.breakaway_duty = 1\.0.*in \[0, 1\)"),
    ("erm", "normal_force_ratio", 1.1, r"erm\.normal_force_ratio.*in \[-1, 1\]"),
    ("initial_state", "r_m", -0.01, r"initial_state\.r_m"),
])
def test_bad_model_parameters_name_the_field(scenario, section, field, value, message):
    setattr(getattr(scenario, section), field, value)
    with pytest.raises(InputError, match=message):
        validate_scenario(scenario)


@pytest.mark.parametrize("field, value, message", [
    ("mode", "stereo", "camera.mode"),
    ("renderer", "ray_tracer", "camera.renderer"),
    ("frame_rate_hz", 0.0, "camera.frame_rate_hz"),
    ("width_px", 8, "camera.width_px"),
    ("latency_frames", -1, "camera.latency_frames"),
    ("dropout_probability", 1.0, "camera.dropout_probability"),
    ("corner_refinement", "none", "camera.corner_refinement"),
    ("position_m", [0.0, 0.0, -0.1], "camera.position_m"),
])
def test_bad_camera_parameters_name_the_field(scenario, field, value, message):
    setattr(scenario.camera, field, value)
    with pytest.raises(InputError, match=message.replace(".", r"\.")):
        validate_scenario(scenario)


@pytest.mark.parametrize("field, value, message", [
    ("id", 50, r"camera\.marker\.id.*\[0, 49\]"),
    ("dictionary", "DICT_9X9", r"camera\.marker\.dictionary"),
    ("size_m", 0.3, r"camera\.marker\.size_m.*label"),
    ("offset_m", [0.099, 0.0], r"camera\.marker\.size_m.*label"),
])
def test_bad_marker_parameters_name_the_field(scenario, field, value, message):
    scenario.camera.marker.size_m = 0.04
    setattr(scenario.camera.marker, field, value)
    with pytest.raises(InputError, match=message):
        validate_scenario(scenario)


def test_bad_degradation_and_noise_name_the_field(scenario):
    scenario.camera.degradation.resolution_scale = 0.0
    with pytest.raises(InputError, match=r"camera\.degradation\.resolution_scale"):
        validate_scenario(scenario)
    scenario.camera.degradation.resolution_scale = 1.0
    scenario.camera.pose_noise.position_sigma_m = -1e-3
    with pytest.raises(InputError, match=r"camera\.pose_noise\.position_sigma_m"):
        validate_scenario(scenario)


def test_missing_calibration_file_is_caught_by_validation(scenario, tmp_path):
    scenario.camera.calibration_file = str(tmp_path / "nope.yaml")
    with pytest.raises(InputError, match=r"camera\.calibration_file"):
        validate_scenario(scenario)
