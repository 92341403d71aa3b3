"""validate_scenario: every field in its physical range (vfm_drake.config.ranges), then the
constraints between fields: friction (mu_k <= mu_s), the patch on the finger and under the
object, the start on the object, the model steps and the fused block, the averaged
model's calibration table, the marker on the object's face.

Each check raises InputError naming the first bad field, its value and what is allowed
(vfm_drake.config.checks). The marker is checked with the perception kernels that will
print and find it, a custom outline with the geometry that will simulate it.
"""

from __future__ import annotations

import functools
import math

from vfm_drake.config import ranges, schema
from vfm_drake.config.averaged_table import check_averaged_calibration
from vfm_drake.config.checks import (
    check_range,
    finite,
    not_allowed,
    one_of,
    require,
    whole_multiple,
)
from vfm_drake.config.controller import validate_controller
from vfm_drake.config.objects import OBJECT_CATALOGUE, thin_object_from_params
from vfm_drake.config.uncertainty import validate_uncertainty
from vfm_drake.errors import InputError
from vfm_drake.perception.camera_model import read_calibration
from vfm_drake.perception.marker import (
    aruco_dictionary,
    dictionary_names,
    label_fits,
    marker_geometry,
)
from vfm_drake.physics.workspace import object_has_contact

# The smallest marker [m] the estimator is asked to find.
MIN_MARKER_SIZE_M = 0.005
# A custom outline's shortest edge [m]: shorter ones are repeated vertices.
MIN_EDGE_M = 1e-6
# Fields checked only for a custom object (a catalogue object has its own).
_CUSTOM_OBJECT_FIELDS = ("object.thickness_m", "object.mass_kg")


def validate_scenario(scenario: schema.Scenario) -> schema.Scenario:
    """Checks every field's range and the constraints between fields; raises InputError
    naming the first bad field. Returns ``scenario`` itself."""
    _check_choices(scenario)
    for field, allowed in ranges.SCENARIO_RANGES.items():
        if field not in _CUSTOM_OBJECT_FIELDS:
            check_range(_value(scenario, field), field, allowed)
    _check_contact(scenario.contact)
    thin_object = _check_object(scenario.object, scenario.contact)
    _check_start(scenario.initial_state, thin_object)
    _check_simulation(scenario.simulation, scenario.steering)
    check_averaged_calibration(scenario)
    validate_controller(scenario.controller)
    for field, allowed in ranges.CONTROLLER_RANGES.items():
        check_range(_value(scenario, field), field, allowed)
    _check_camera(scenario.camera)
    _check_marker(scenario.camera.marker, scenario.object, thin_object)
    validate_uncertainty(scenario.uncertainty)
    return scenario


def _value(scenario, field: str):
    """The value of a dotted field name ("camera.marker.size_m")."""
    return functools.reduce(getattr, field.split("."), scenario)


def _check_choices(scenario: schema.Scenario) -> None:
    sim, cam = scenario.simulation, scenario.camera
    one_of(sim.fidelity, "simulation.fidelity", schema.FIDELITIES)
    one_of(sim.averaged_resistance, "simulation.averaged_resistance",
           schema.AVERAGED_RESISTANCES)
    one_of(sim.kernels, "simulation.kernels", schema.KERNELS)
    one_of(sim.multibody_drive, "simulation.multibody_drive", schema.MULTIBODY_DRIVES)
    one_of(scenario.contact.normal_model, "contact.normal_model", schema.NORMAL_MODELS)
    require(sim.fused or scenario.contact.normal_model == "quasi_static",
            "contact.normal_model", "quasi_static with simulation.fused: false (the "
            "compliant law's normal state lives in the fused system)",
            scenario.contact.normal_model)
    if sim.fidelity == "multibody":  # the plant's joints start at rest
        for name in ("rdot_m_s", "phidot_rad_s", "psidot_rad_s"):
            require(getattr(scenario.initial_state, name) == 0.0, f"initial_state.{name}",
                    "0 with simulation.fidelity multibody (its plant starts at rest)",
                    getattr(scenario.initial_state, name))
    one_of(cam.mode, "camera.mode", schema.CAMERA_MODES)
    one_of(cam.renderer, "camera.renderer", schema.CAMERA_RENDERERS)
    one_of(cam.corner_refinement, "camera.corner_refinement", schema.CORNER_REFINEMENTS)


def _check_contact(c: schema.ContactParams) -> None:
    require(c.kinetic_friction <= c.static_friction, "contact.kinetic_friction",
            f"<= contact.static_friction ({c.static_friction})", c.kinetic_friction)
    require(c.contact_patch_radius_m < c.finger_radius_m, "contact.contact_patch_radius_m",
            f"< contact.finger_radius_m ({c.finger_radius_m} m): the patch lies on the "
            "finger", c.contact_patch_radius_m)


def _check_object(obj: schema.ObjectParams, contact: schema.ContactParams):
    """The catalogue entry, or the custom outline's vertices, size, thickness, mass and
    density; and the object over the whole patch at its COM. Returns its ThinObject."""
    if not obj.outline_m:
        require(obj.name in OBJECT_CATALOGUE, "object.name",
                "one of " + ", ".join(OBJECT_CATALOGUE) + " (or give object.outline_m)",
                obj.name)
        for field in _CUSTOM_OBJECT_FIELDS:
            require(_value_of(obj, field) == 0.0, field, "0 unless object.outline_m is "
                    f"given (the {obj.name} has its own)", _value_of(obj, field))
    else:
        _check_outline(obj)
    thin_object = thin_object_from_params(obj)
    require(contact.contact_patch_radius_m < thin_object.inradius_m,
            "contact.contact_patch_radius_m", f"< the {obj.name}'s inradius "
            f"({thin_object.inradius_m * 1e3:.3g} mm): the object covers the patch",
            contact.contact_patch_radius_m)
    return thin_object


def _value_of(obj, field: str):
    return getattr(obj, field.split(".")[1])


def _check_outline(obj: schema.ObjectParams) -> None:
    outline = obj.outline_m
    require(isinstance(obj.name, str) and 0 < len(obj.name) <= 64 and obj.name.isprintable(),
            "object.name", "1 to 64 printable characters", obj.name)
    require(3 <= len(outline) <= ranges.MAX_OUTLINE_VERTICES, "object.outline_m",
            f"3 to {ranges.MAX_OUTLINE_VERTICES} [x, y] vertices", f"{len(outline)} vertices")
    limit = 2 * ranges.MAX_OUTLINE_RADIUS_M
    for i, vertex in enumerate(outline):
        require(len(vertex) == 2 and all(math.isfinite(v) and abs(v) <= limit for v in vertex),
                f"object.outline_m[{i}]", f"[x, y], finite, within {limit:g} m", vertex)
    for i, vertex in enumerate(outline):
        require(math.dist(vertex, outline[(i + 1) % len(outline)]) >= MIN_EDGE_M,
                f"object.outline_m[{i}]", f"{MIN_EDGE_M * 1e6:g} um or more from the next "
                "vertex", vertex)
    area = 0.5 * sum(a[0] * b[1] - b[0] * a[1] for a, b in zip(outline, outline[1:] + outline[:1]))
    require(area > MIN_EDGE_M ** 2, "object.outline_m", "counter-clockwise vertices enclosing "
            "an area", f"an area of {area:g} m^2")
    for field in _CUSTOM_OBJECT_FIELDS:  # a custom outline brings its own lamina
        allowed = ranges.SCENARIO_RANGES[field]
        require(allowed.contains(_value_of(obj, field)), field,
                f"{allowed.describe()} with a custom object.outline_m", _value_of(obj, field))
    try:
        thin_object = thin_object_from_params(obj)
    except ValueError as e:
        raise InputError(f"object.outline_m is not allowed: {e}") from None
    require(thin_object.circumradius_m <= ranges.MAX_OUTLINE_RADIUS_M, "object.outline_m",
            f"within {ranges.MAX_OUTLINE_RADIUS_M:g} m of its centroid",
            f"{thin_object.circumradius_m:g} m across from its centroid")
    density = obj.mass_kg / (thin_object.area_m2 * obj.thickness_m)
    if not ranges.DENSITY_KG_M3.contains(density):
        raise not_allowed("object.mass_kg", obj.mass_kg, "such that the density "
                          f"{ranges.DENSITY_KG_M3.describe()}, here {density:.3g} kg/m^3")


def _check_start(s: schema.InitialState, thin_object) -> None:
    require(object_has_contact(thin_object, (s.r_m, s.phi_rad, s.psi_rad, 0.0, 0.0, 0.0)),
            "initial_state.r_m", f"such that the contact lies on the {thin_object.name} "
            "(with initial_state.phi_rad and psi_rad)", s.r_m)


def _check_simulation(sim: schema.SimulationParams, st: schema.SteeringParams) -> None:
    """The steps' alignment: the fused block is a whole multiple of every step, the cycle
    step divides the steering tick, the averaged step is a multiple of it."""
    for name, step in (("steering.control_period_s", st.control_period_s),
                       ("simulation.averaged_time_step_s", sim.averaged_time_step_s),
                       ("simulation.cycle_time_step_s", sim.cycle_time_step_s)):
        require(whole_multiple(sim.fused_block_period_s, step), "simulation.fused_block_period_s",
                f"a whole multiple of {name} ({step} s)", sim.fused_block_period_s)
    require(whole_multiple(st.control_period_s, sim.cycle_time_step_s),
            "simulation.cycle_time_step_s",
            f"a whole divisor of steering.control_period_s ({st.control_period_s} s)",
            sim.cycle_time_step_s)
    require(whole_multiple(sim.averaged_time_step_s, st.control_period_s),
            "simulation.averaged_time_step_s",
            f"a whole multiple of steering.control_period_s ({st.control_period_s} s)",
            sim.averaged_time_step_s)


def _check_camera(cam: schema.CameraParams) -> None:
    require(len(cam.position_m) == 3 and all(math.isfinite(v) for v in cam.position_m)
            and all(abs(v) <= 1.0 for v in cam.position_m[:2])
            and 0.02 < cam.position_m[2] <= 2.0, "camera.position_m",
            "[x, y, z] with |x|, |y| <= 1 m and z in (0.02, 2] m (above the object)",
            cam.position_m)
    if cam.calibration_file:
        read_calibration(cam.calibration_file)  # InputError naming camera.calibration_file


def _check_marker(m: schema.MarkerParams, obj: schema.ObjectParams, thin_object) -> None:
    """The marker's fields, and its printed label on the (already checked) object's face."""
    require(m.dictionary in dictionary_names(), "camera.marker.dictionary",
            "a cv2.aruco predefined dictionary such as DICT_4X4_50", m.dictionary)
    ids = aruco_dictionary(m.dictionary).bytesList.shape[0]
    require(isinstance(m.id, int) and 0 <= m.id < ids, "camera.marker.id",
            f"an integer in [0, {ids - 1}] for {m.dictionary}", m.id)
    require(len(m.offset_m) == 2 and all(math.isfinite(v) and abs(v) <= 0.5
                                         for v in m.offset_m),
            "camera.marker.offset_m", "[x, y] in m, each within 0.5 m", m.offset_m)
    finite(m.yaw_deg, "camera.marker.yaw_deg")
    geometry = marker_geometry(m, thin_object)
    require(label_fits(thin_object, geometry), "camera.marker.size_m",
            f"small enough, with offset_m, for the {geometry.label_size_m * 1e3:.1f} mm "
            f"label to lie on the {obj.name}'s face", m.size_m)
    require(geometry.size_m >= MIN_MARKER_SIZE_M, "camera.marker.size_m",
            f"at least {MIN_MARKER_SIZE_M * 1e3:g} mm (the automatic size is "
            f"{geometry.size_m * 1e3:.1f} mm here: move offset_m towards the COM)", m.size_m)
