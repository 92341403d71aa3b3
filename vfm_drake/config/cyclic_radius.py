"""The scenario's cyclic radius r_c: ``controller.cyclic_radius_m: auto`` (the default)
resolved from the drift field for the object, omega_o and grip
(vfm_drake.physics.cyclic_radius), or the number given."""

from __future__ import annotations

import dataclasses as dc

from vfm_drake.config.objects import thin_object_from_params
from vfm_drake.errors import InputError
from vfm_drake.physics import cyclic_radius
from vfm_drake.physics.averaged import load_calibration

AUTO = "auto"
FIELD = "controller.cyclic_radius_m"


def drift_field_inputs(scenario) -> dict:
    """The keyword arguments of vfm_drake.physics.cyclic_radius's functions for the
    scenario: its object, contact, ERM, omega_o and averaged calibration table."""
    return dict(thin_object=thin_object_from_params(scenario.object),
                contact=scenario.contact, erm=scenario.erm,
                frequency_hz=scenario.controller.rotation_frequency_hz,
                calibration=load_calibration(scenario.simulation.averaged_calibration_file))


def auto_cyclic_radius_m(scenario) -> float:
    """r_c [m] from the drift field (physics.cyclic_radius.cyclic_radius_m) for the
    scenario; InputError naming the field where the vibration at omega_o does not slip
    the contact even at O (no r* to place it by)."""
    try:
        return cyclic_radius.cyclic_radius_m(
            kick_duration_s=scenario.controller.kick_duration_s,
            **drift_field_inputs(scenario))
    except ValueError as e:
        raise InputError(f"{FIELD} = {AUTO!r} is not possible: {e}; give a radius in m or "
                         "raise controller.rotation_frequency_hz") from None


def resolve_cyclic_radius(scenario):
    """The scenario with ``controller.cyclic_radius_m`` a number [m]: ``auto`` resolved
    (auto_cyclic_radius_m), a number kept. Returns a copy; ``scenario`` is unchanged."""
    if scenario.controller.cyclic_radius_m != AUTO:
        return scenario
    return dc.replace(scenario, controller=dc.replace(
        scenario.controller, cyclic_radius_m=auto_cyclic_radius_m(scenario)))
