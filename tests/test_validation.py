"""The scenario's validation layer: every numeric field has a physical range, the shipped
scenario and catalogue lie inside them, meaningless values and contradictions between
fields are refused with one line naming the field, the value and what is allowed."""

import dataclasses as dc

import pytest

from vfm_drake.config import OBJECT_CATALOGUE, ControllerParams, Scenario, load_scenario, ranges
from vfm_drake.config.validation import validate_scenario
from vfm_drake.errors import InputError
from vfm_drake.hardware import can_protocol

# Numeric fields checked by config/controller.py's validate_controller alone (a sign, a
# magnitude below pi, a choice of +-1, a fraction).
CHECKED_BY_THE_CONTROLLER = {"controller.kick_angle_rad", "controller.kick_spin_sign",
                             "controller.duty_cycle"}
# The marker's id: below its dictionary's size (50 for DICT_4X4_50).
CHECKED_WITH_THE_DICTIONARY = {"camera.marker.id"}


def _numeric_fields(cls, prefix=""):
    for f in dc.fields(cls):
        if dc.is_dataclass(f.type):
            yield from _numeric_fields(f.type, f"{prefix}{f.name}.")
        elif f.type in (int, float):
            yield f"{prefix}{f.name}"


def test_every_numeric_field_has_a_range():
    declared = set(ranges.SCENARIO_RANGES) | set(ranges.CONTROLLER_RANGES)
    missing = set(_numeric_fields(Scenario)) - declared - CHECKED_BY_THE_CONTROLLER - (
        CHECKED_WITH_THE_DICTIONARY)
    assert not missing


def test_every_range_names_a_field():
    """A renamed field cannot leave its range behind unchecked."""
    fields = set(_numeric_fields(Scenario))
    assert set(ranges.SCENARIO_RANGES) <= fields
    assert {name.split(".", 1)[1] for name in ranges.CONTROLLER_RANGES} <= {
        f.name for f in dc.fields(ControllerParams)}


def test_the_shipped_scenario_and_every_catalogue_object_are_valid():
    for name in OBJECT_CATALOGUE:
        for fidelity in ("cycle", "averaged"):
            load_scenario(overrides=[f"{{object: {{name: {name}}}, simulation: "
                                     f"{{fidelity: {fidelity}}}}}"])


def test_the_motor_limits_are_the_firmware_s():
    """The scenario's and the command line's frequency and pulse period are what the
    firmware's 0x22 request can carry (vfm_drake.hardware.can_protocol)."""
    assert ranges.MAX_FREQUENCY_HZ == can_protocol.MAX_FREQUENCY_HZ
    assert (ranges.PULSE_PERIOD_S.low, ranges.PULSE_PERIOD_S.high) == (
        can_protocol.MIN_PULSE_PERIOD_S, can_protocol.MAX_PULSE_PERIOD_S)


TRIANGLE = "[[0, 0], [0.05, 0], [0, 0.05]]"


@pytest.mark.parametrize("override, message", [
    ("{erm: {eccentric_moment_kg_m: 1}}",
     r"erm\.eccentric_moment_kg_m = 1\.0 .*\[1e-08, 0\.0001\] kg m"),
    (f"{{object: {{outline_m: {TRIANGLE}, thickness_m: 0.002, mass_kg: 1e6}}}}",
     r"object\.mass_kg = 1000000\.0 .*\[0\.0001, 5\] kg"),
    (f"{{object: {{outline_m: {TRIANGLE}, thickness_m: 0.002, mass_kg: 1e-12}}}}",
     r"object\.mass_kg = 1e-12"),
    (f"{{object: {{outline_m: {TRIANGLE}, thickness_m: 0.002, mass_kg: 4}}}}",  # 1.6e6 kg/m^3
     r"object\.mass_kg = 4\.0 .*density in \[10, 23000\] kg/m\^3.*here 1\.6e\+06"),
    ("{object: {outline_m: [[0, 0], [.nan, 0], [0, 0.05]], thickness_m: 0.002, mass_kg: 0.01}}",
     r"object\.outline_m\[1\] = \[nan, 0\.0\] .*finite"),
    ("{object: {outline_m: [[0, 0], [0, 0], [0, 0.05]], thickness_m: 0.002, mass_kg: 0.01}}",
     r"object\.outline_m\[0\].*from the next vertex"),
    ("{object: {outline_m: [[0, 0], [0.05, 0], [0.1, 0]], thickness_m: 0.002, mass_kg: 0.01}}",
     r"object\.outline_m.*enclosing an area"),
    ("{object: {mass_kg: 0.5}}", r"object\.mass_kg = 0\.5 .*unless object\.outline_m"),
    ("{contact: {static_friction: 1e6}}", r"contact\.static_friction = 1000000\.0 .*\[0\.01, 2\]"),
    ("{contact: {kinetic_friction: 0.7}}",
     r"contact\.kinetic_friction = 0\.7 .*<= contact\.static_friction \(0\.6\)"),
    ("{contact: {kinetic_friction: 1e-300}}", r"contact\.kinetic_friction = 1e-300"),
    ("{contact: {contact_patch_radius_m: 0.009}}",
     r"contact\.contact_patch_radius_m = 0\.009 .*< contact\.finger_radius_m"),
    ("{object: {name: ruler}, contact: {finger_radius_m: 0.02, contact_patch_radius_m: 0.011}}",
     r"contact\.contact_patch_radius_m = 0\.011 .*ruler's inradius \(10 mm\)"),
    ("{contact: {grip_force_n: 0}}", r"contact\.grip_force_n = 0\.0 .*\[0\.01, 50\] N"),
    ("{steering: {gear_ratio: 1e308}}", r"steering\.gear_ratio = 1e\+308 .*\[1, 1000\]"),
    ("{simulation: {cycle_time_step_s: 1e-12}}",
     r"simulation\.cycle_time_step_s = 1e-12 .*\[1e-06, 0\.0002\] s"),
    ("{initial_state: {r_m: 0.2}}", r"initial_state\.r_m = 0\.2 .*contact lies on the disk"),
    ("{controller: {timeout_s: 1e9}}", r"controller\.timeout_s = 1000000000\.0 .*3600\] s"),
    ("{controller: {translation_frequency_hz: 1e308}}",
     r"controller\.translation_frequency_hz .*\(0, 1000\] Hz"),
    ("{camera: {seed: -1}}", r"camera\.seed = -1 .*\[0, 4294967295\]"),
])
def test_meaningless_values_are_one_line_naming_the_field_and_the_range(override, message):
    with pytest.raises(InputError, match=message) as error:
        load_scenario(overrides=[override])
    assert "\n" not in str(error.value)


@pytest.mark.parametrize("grip_n", [0.01, 0.5, 3.0, 50.0])
def test_a_grasp_s_preload_from_a_gram_force_to_50_n_is_accepted(grip_n):
    """The paper's FEM grasps with 3 N, ours with 0.5 N; 0 N is no grasp at all."""
    assert load_scenario(overrides=[f"{{contact: {{grip_force_n: {grip_n}}}}}"]
                         ).contact.grip_force_n == grip_n


def test_a_custom_object_of_a_real_material_is_accepted():
    """A 50 mm PLA triangle, 2 mm thick: 1.55 g at 1240 kg/m^3."""
    scenario = load_scenario(overrides=[
        f"{{object: {{name: tri, outline_m: {TRIANGLE}, thickness_m: 0.002, "
        "mass_kg: 0.0031}}"])
    assert scenario.object.name == "tri"


def test_the_averaged_model_refuses_a_table_made_for_other_friction_naming_the_way_out():
    with pytest.raises(InputError) as error:
        load_scenario(overrides=["{contact: {static_friction: 0.7}, simulation: "
                                 "{fidelity: averaged}}"])
    message = str(error.value)
    assert "contact.static_friction = 0.7 (the table's: 0.6)" in message
    assert "kinetic_friction" not in message  # only what differs
    assert "vfm-drake calibrate-averaged" in message
    assert "simulation.averaged_calibration_file" in message


def test_a_table_made_for_the_scenario_lets_the_averaged_model_run(tmp_path, capsys):
    """calibrate-averaged with the same scenario text makes a table the averaged model
    then accepts (a coarse one: 2 points of 10 cycles)."""
    from vfm_drake.cli import main

    friction = "{contact: {static_friction: 0.7}}"
    table = tmp_path / "table.yaml"
    assert main(["calibrate-averaged", "--points", "2", "--cycles", "10", "--output",
                 str(table), "--scenario-text", friction, "--scenario-text",
                 "{simulation: {fidelity: averaged}}", "--quiet"]) == 0
    scenario = load_scenario(overrides=[friction, "{simulation: {fidelity: averaged, "
                                        f"averaged_calibration_file: {table}}}}}"])
    assert scenario.contact.static_friction == 0.7
    assert main(["drift", "--frequency-hz", "240", "--seconds", "0.1", "--fidelity",
                 "averaged", "--scenario-text", friction, "--scenario-text",
                 f"{{simulation: {{averaged_calibration_file: {table}}}}}"]) == 0
    assert "mm/s along +x" in capsys.readouterr().out


@pytest.mark.parametrize("text, message", [
    ("static_friction: 0.6\n", r"not a calibration table \(amplitude_ratio"),
    ("amplitude_ratio: [1, 0.5]\ndrift_speed_ratio: [0, 0]\nresistance_ratio: [1, 1]\n",
     r"amplitude_ratio must rise"),
    ("amplitude_ratio: [1, 2]\ndrift_speed_ratio: [0, .nan]\nresistance_ratio: [1, 1]\n",
     r"every number must be finite"),
    ("spoon: 1\n", r"not a calibration table"),
    ("a: [1\n", r"is not YAML at line 2"),
])
def test_a_broken_calibration_table_is_named(tmp_path, text, message):
    table = tmp_path / "table.yaml"
    table.write_text(text)
    with pytest.raises(InputError, match=r"simulation\.averaged_calibration_file .*" + message):
        load_scenario(overrides=["{simulation: {fidelity: averaged, "
                                 f"averaged_calibration_file: {table}}}}}"])


def test_validation_returns_the_scenario_itself(scenario):
    assert validate_scenario(scenario) is scenario


# A field's unit by the suffix of its name (the schema's convention), longest first.
UNITS = (("_n_s_m", "N s/m"), ("_s_m", "s/m"), ("_n_m", "N/m"),
         ("_rad_s2", "rad/s^2"), ("_rad_s", "rad/s"), ("_m_s", "m/s"), ("_kg_m", "kg m"),
         ("_hz", "Hz"), ("_deg", "deg"), ("_rad", "rad"), ("_px", "px"), ("_kg", "kg"),
         ("_levels", "grey levels"), ("_s", "s"), ("_m", "m"), ("_n", "N"))


def test_every_message_gives_the_field_s_unit():
    """A field named ..._m is refused "in [a, b] m", ..._hz "in (a, b] Hz"."""
    for field, allowed in {**ranges.SCENARIO_RANGES, **ranges.CONTROLLER_RANGES}.items():
        unit = next((unit for suffix, unit in UNITS if field.endswith(suffix)), "")
        if field.endswith("_per_count_s"):  # a gain per (count s): no unit to print
            unit = ""
        assert allowed.unit == unit, field
        assert allowed.describe().startswith(("in [", "in (", "an integer in [")), field
