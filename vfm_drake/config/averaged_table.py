"""The averaged model's calibration table, checked at validation: readable, a table, and
made for the scenario's friction.

The table (vfm_drake/physics/averaged.py) is a dimensionless drift law that depends on
contact.static_friction, contact.kinetic_friction and erm.normal_force_ratio; the shipped
one was made with the defaults. A scenario that changes them must bring its own table,
made by ``vfm-drake calibrate-averaged`` with the same scenario options.
"""

from __future__ import annotations

import math

from pydrake.common.yaml import yaml_load_typed

from vfm_drake.config import strict_yaml
from vfm_drake.errors import InputError
from vfm_drake.physics.averaged import AveragedCalibration, load_calibration

FIELD = "simulation.averaged_calibration_file"
# The table's fields that must match the scenario: (table field, scenario section, field).
_MATCHED = (("static_friction", "contact", "static_friction"),
            ("kinetic_friction", "contact", "kinetic_friction"),
            ("normal_force_ratio", "erm", "normal_force_ratio"))


def check_averaged_calibration(scenario) -> None:
    """InputError unless the calibration table named (if any) can be read and is a table,
    and, with ``simulation.fidelity: averaged``, unless the table (that one, else the
    shipped one) was made for the scenario's friction coefficients and normal ratio."""
    sim = scenario.simulation
    if sim.fidelity != "averaged":
        if sim.averaged_calibration_file:  # named, so meant to be read: it must be a table
            _read_table(sim.averaged_calibration_file)
        return
    table = _read_table(sim.averaged_calibration_file)
    _check_normal_law(table, scenario)
    if table.matches(scenario.contact, scenario.erm):
        return
    wrong = [(f"{section}.{name}", getattr(getattr(scenario, section), name),
              getattr(table, table_field)) for table_field, section, name in _MATCHED
             if not math.isclose(getattr(table, table_field),
                                 getattr(getattr(scenario, section), name),
                                 rel_tol=1e-9, abs_tol=1e-12)]
    source = sim.averaged_calibration_file or "the shipped table"
    raise InputError(
        "simulation.fidelity averaged needs a calibration table made for this scenario: "
        + ", ".join(f"{field} = {value!r} (the table's: {made!r})" for field, value, made
                    in wrong)
        + f" in {source}; make one with 'vfm-drake calibrate-averaged --output TABLE.yaml' "
        f"and the same --scenario/--scenario-text, then set {FIELD}: TABLE.yaml (or run "
        "--fidelity cycle)")


def _check_normal_law(table: AveragedCalibration, scenario) -> None:
    """A table made with the scenario's normal law: a compliant one for its object and
    its sleeve, grip, preload and ERM (vfm_drake/physics/averaged_calibration.py)."""
    from vfm_drake.physics.averaged_calibration import normal_parameters

    c = scenario.contact
    made = (table.normal_model, table.object_name if table.normal_model == "compliant" else "",
            [round(v, 12) for v in table.normal_parameters])
    wanted = (c.normal_model, scenario.object.name if c.normal_model == "compliant" else "",
              [round(v, 12) for v in normal_parameters(c, scenario.erm)])
    if made != wanted:
        source = scenario.simulation.averaged_calibration_file or "the shipped table"
        raise InputError(
            f"simulation.fidelity averaged needs a calibration table made for this "
            f"scenario's normal law: contact.normal_model = {c.normal_model!r}, object "
            f"{scenario.object.name!r} (the table's, in {source}: {table.normal_model!r}, "
            f"{table.object_name or 'any object'!r}, parameters {table.normal_parameters}); "
            "make one with 'vfm-drake calibrate-averaged --output TABLE.yaml' and the same "
            f"--scenario/--scenario-text, then set {FIELD}: TABLE.yaml")


def _read_table(filename: str) -> AveragedCalibration:
    if not filename:
        table = load_calibration()
    else:
        where = f"{FIELD} {filename}"
        text = strict_yaml.read_file(filename, where)
        strict_yaml.parse(text, where)
        try:
            table = yaml_load_typed(schema=AveragedCalibration, data=text or "{}")
        except (RuntimeError, ValueError, TypeError, AssertionError) as e:
            raise InputError(f"{where}: not a calibration table ("
                             f"{' '.join(str(e).split())})") from None
        _check_table(table, where)
    return table


def _check_table(table: AveragedCalibration, where: str) -> None:
    """At least two points, the amplitude ratios rising, every number finite."""
    a, v, b = table.amplitude_ratio, table.drift_speed_ratio, table.resistance_ratio
    problem = None
    if not (len(a) == len(v) == len(b) >= 2):
        problem = ("amplitude_ratio, drift_speed_ratio and resistance_ratio must have the "
                   "same length, at least 2")
    elif not all(math.isfinite(x) for x in (*a, *v, *b)):
        problem = "every number must be finite"
    elif any(later <= earlier for earlier, later in zip(a, a[1:])):
        problem = "amplitude_ratio must rise"
    elif any(x < 0 for x in b):
        problem = "resistance_ratio must be >= 0"
    if problem:
        raise InputError(f"{where}: not a calibration table ({problem}; make one with "
                         "'vfm-drake calibrate-averaged')")
