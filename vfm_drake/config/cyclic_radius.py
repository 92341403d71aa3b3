"""The scenario's cyclic radius r_c: ``controller.cyclic_radius_m: auto`` (the default)
resolved from the drift field for the object, omega_o and grip
(vfm_drake.physics.cyclic_radius), or the number given.

Where a circle holds (the drift under theta = pi outward at the middle of the band
(r*, r_s), and that radius beyond the steering's hold radius, inside which phi_hat is
mostly noise and the shaft cannot be aimed along r-hat) auto is that radius: the disk at
168 Hz, 11.41 mm. Where none holds (the card, the ruler and the rectangle at 168 Hz,
whose drift is inward everywhere inside their outlines, and the phone, whose band ends
at 1.95 mm), no radius sustains the circle: the rotation is the paper's transient (the
kick's spin while the circle falls into O), from the paper's example circle, 7.75 mm,
capped by the outline. Further out the circle falls in as surely, but the way back to O
turns the object more (the lever arm of the contact's force about the COM is r: the
rectangle from 38 mm turned 195 degrees on its way back)."""

from __future__ import annotations

import dataclasses as dc
import math

from vfm_drake.config.objects import thin_object_from_params
from vfm_drake.errors import InputError
from vfm_drake.physics import cyclic_radius
from vfm_drake.physics.averaged import load_calibration

AUTO = "auto"
FIELD = "controller.cyclic_radius_m"
# The paper's example circle (section III-B, the cyclic motion's figure) [m].
PAPER_CYCLIC_RADIUS_M = 0.00775


def drift_field_inputs(scenario) -> dict:
    """The keyword arguments of vfm_drake.physics.cyclic_radius's functions for the
    scenario: its object, contact, ERM, omega_o and averaged calibration table."""
    return dict(thin_object=thin_object_from_params(scenario.object),
                contact=scenario.contact, erm=scenario.erm,
                frequency_hz=scenario.controller.rotation_frequency_hz,
                calibration=load_calibration(scenario.simulation.averaged_calibration_file))


def shaft_drift_speed(scenario):
    """The function (frequency_hz, r_m) -> the averaged law's drift speed [m/s] along the
    shaft of the scenario's object at rest with its COM r_m from O, the motor at
    frequency_hz (negative in the reverse-drift zone): PoseFilter's prior for a drive's
    drift velocity."""
    inputs = drift_field_inputs(scenario)

    def speed(frequency_hz: float, r_m: float) -> float:
        # Under theta = pi the shaft points along -r-hat: the drift along it is -rdot.
        return -cyclic_radius.radial_drift_m_s(
            r_m=r_m, **{**inputs, "frequency_hz": frequency_hz})
    return speed


def drop_limit_m(scenario) -> float:
    """The largest r_c [m] that keeps the contact inside the outline through the kick:
    physics.cyclic_radius.outline_limit_m (the inradius less the drift at O over the
    kick's Delta_t) less the drift at O over the slew's first quarter turn, from theta_dt
    to pi / 2 at the shaft's no-load speed (the shaft still points outward; the kick runs
    into ROTATE with the motor on), less eps_r (``controller.position_tolerance_m``), by
    which the way out may end past r_c: it stops once the estimate reaches r_c, the
    estimate good to eps_r (PoseFilter's validity bound); the ruler's measurements behind
    it: docs/cyclic.md, "Table II"."""
    c, inputs = scenario.controller, drift_field_inputs(scenario)
    inward_at_o = max(0.0, -cyclic_radius.radial_drift_m_s(r_m=0.0, **inputs))
    quarter_turn_s = (0.5 * math.pi - abs(c.kick_angle_rad)) / scenario.steering.no_load_speed_rad_s
    return (cyclic_radius.outline_limit_m(kick_duration_s=c.kick_duration_s, **inputs)
            - inward_at_o * max(0.0, quarter_turn_s) - c.position_tolerance_m)


def circle_radius_m(scenario) -> tuple[float, bool]:
    """(r [m], holds): the middle of the outward band, capped by drop_limit_m
    (physics.cyclic_radius.cyclic_radius_m caps it by the outline), and whether the
    circle holds there (see the module's docstring). InputError naming the field where
    the vibration at omega_o does not slip the contact even at O (no drift field to
    place it in)."""
    inputs = drift_field_inputs(scenario)
    c = scenario.controller
    try:
        r_c = min(cyclic_radius.cyclic_radius_m(kick_duration_s=c.kick_duration_s, **inputs),
                  drop_limit_m(scenario))
    except ValueError as e:
        raise InputError(f"{FIELD} = {AUTO!r}: {e}") from None
    holds = (cyclic_radius.radial_drift_m_s(r_m=r_c, **inputs) > 0.0
             and r_c > c.steering_hold_radius_m)
    return r_c, holds


def auto_cyclic_radius_m(scenario) -> float:
    """r_c [m] for ``auto``: where the circle holds, circle_radius_m's; else (also where
    omega_o does not slip the contact even at O, or the averaged table has no reverse-drift
    zone, so that the drift under theta = pi is inward everywhere) the paper's 7.75 mm,
    capped by drop_limit_m (the module's docstring)."""
    inputs = drift_field_inputs(scenario)
    if cyclic_radius.has_reverse_drift_zone(inputs["calibration"]) and (
            cyclic_radius.slip_radius_m(**{k: v for k, v in inputs.items()
                                           if k != "calibration"}) > 0.0):
        r_c, holds = circle_radius_m(scenario)
        if holds:
            return r_c
    return min(PAPER_CYCLIC_RADIUS_M, drop_limit_m(scenario))


def resolve_cyclic_radius(scenario):
    """The scenario with ``controller.cyclic_radius_m`` a number [m]: ``auto`` resolved
    (auto_cyclic_radius_m), a number kept. Returns a copy; ``scenario`` is unchanged."""
    if scenario.controller.cyclic_radius_m != AUTO:
        return scenario
    return dc.replace(scenario, controller=dc.replace(
        scenario.controller, cyclic_radius_m=auto_cyclic_radius_m(scenario)))


def drift_field_summary(scenario, *, points: int = 41) -> dict:
    """What ``vfm-drake cyclic-radius`` prints, SI units: r* [m], r_s [m], the outline's
    cap (drop_limit_m) [m], the circle's radius and whether it holds (circle_radius_m),
    r_c (auto) [m], the drift there [m/s], the omega_o band [Hz] that puts r* inside the
    outline (from r* = 0 to r* = the cap), and the drift profile: ``points`` radii from O to the
    inradius or 1.25 r_s, whichever is smaller, with the radial drift under theta = pi at
    rest [m/s] (positive outward)."""
    inputs = drift_field_inputs(scenario)
    r_c = auto_cyclic_radius_m(scenario)
    circle, holds = circle_radius_m(scenario)
    reversal = cyclic_radius.r_star(**inputs)
    cap = drop_limit_m(scenario)
    drift_at_r_c = cyclic_radius.radial_drift_m_s(r_m=r_c, **inputs)
    band_inputs = {k: v for k, v in inputs.items() if k != "frequency_hz"}
    slip = cyclic_radius.slip_radius_m(**{k: v for k, v in inputs.items()
                                          if k != "calibration"})
    reach = min(inputs["thin_object"].inradius_m, 1.25 * slip)
    radii = [reach * k / (points - 1) for k in range(points)]
    profile = [{"r_m": r, "drift_m_s": cyclic_radius.radial_drift_m_s(r_m=r, **inputs)}
               for r in radii]
    return {"object": scenario.object.name, "frequency_hz": inputs["frequency_hz"],
            "r_star_m": reversal, "slip_radius_m": slip,
            "outline_limit_m": cap, "cyclic_radius_m": r_c, "drift_at_r_c_m_s": drift_at_r_c,
            "circle_radius_m": circle, "circle_holds": holds,
            "circle_band_hz": [cyclic_radius.reversal_frequency_hz(r_m=0.0, **band_inputs),
                               cyclic_radius.reversal_frequency_hz(r_m=cap, **band_inputs)],
            "profile": profile}
