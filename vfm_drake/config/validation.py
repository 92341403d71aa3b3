"""validate_scenario: every field's range, section by section, and the constraints between
fields (the model steps and the fused block; the marker on the object's face).

Each check raises InputError naming the first bad field, its value and what is allowed
(vfm_drake.config.checks). The marker is checked with the perception kernels that will
print and find it, and a custom outline with the geometry that will simulate it.
"""

from __future__ import annotations

import dataclasses as dc
import math

from vfm_drake.config import schema
from vfm_drake.config.checks import (
    finite,
    in_range,
    integer_in_range,
    one_of,
    positive,
    require,
    whole_multiple,
)
from vfm_drake.config.controller import validate_controller
from vfm_drake.config.objects import OBJECT_CATALOGUE, thin_object_from_params
from vfm_drake.errors import InputError
from vfm_drake.perception.camera_model import read_calibration
from vfm_drake.perception.marker import (
    aruco_dictionary,
    dictionary_names,
    label_fits,
    marker_geometry,
)

# The cycle model's coarsest step [s]: at least 16 steps per 300 Hz cycle.
MAX_CYCLE_TIME_STEP_S = 2e-4
# The smallest marker [m] the estimator is asked to find.
MIN_MARKER_SIZE_M = 0.005


def validate_scenario(scenario: schema.Scenario) -> schema.Scenario:
    """Checks every field's range; raises InputError naming the first bad field. Returns
    ``scenario`` itself."""
    _check_object(scenario.object)
    _check_erm(scenario.erm)
    _check_steering(scenario.steering)
    _check_contact(scenario.contact)
    _check_initial_state(scenario.initial_state)
    _check_simulation(scenario.simulation, scenario.steering)
    validate_controller(scenario.controller)
    _check_camera(scenario.camera)
    _check_marker(scenario.camera.marker, scenario.object)
    _check_degradation(scenario.camera.degradation)
    _check_pose_noise(scenario.camera.pose_noise)
    return scenario


def _check_object(obj: schema.ObjectParams) -> None:
    if not obj.outline_m:
        require(obj.name in OBJECT_CATALOGUE, "object.name",
                "one of " + ", ".join(OBJECT_CATALOGUE) + " (or give object.outline_m)",
                obj.name)
        return
    positive(obj.thickness_m, "object.thickness_m")
    positive(obj.mass_kg, "object.mass_kg")
    try:
        thin_object_from_params(obj)
    except ValueError as e:
        raise InputError(f"object.outline_m is not allowed: {e}") from None


def _check_erm(erm: schema.ErmParams) -> None:
    positive(erm.eccentric_moment_kg_m, "erm.eccentric_moment_kg_m")
    positive(erm.spin_up_time_constant_s, "erm.spin_up_time_constant_s")
    positive(erm.spin_down_time_constant_s, "erm.spin_down_time_constant_s")
    in_range(erm.normal_force_ratio, "erm.normal_force_ratio", 0, 1)


def _check_steering(st: schema.SteeringParams) -> None:
    for name in ("gear_ratio", "proportional_gain_per_count", "output_limit", "control_period_s",
                 "no_load_speed_rad_s", "motor_time_constant_s"):
        positive(getattr(st, name), f"steering.{name}")
    in_range(st.breakaway_duty, "steering.breakaway_duty", 0, 1, high_open=True)
    integer_in_range(st.encoder_lines_per_motor_rev, "steering.encoder_lines_per_motor_rev", 1)
    require(math.isfinite(st.integral_gain_per_count_s) and st.integral_gain_per_count_s >= 0,
            "steering.integral_gain_per_count_s", "a finite number >= 0",
            st.integral_gain_per_count_s)


def _check_contact(c: schema.ContactParams) -> None:
    require(math.isfinite(c.grip_force_n) and c.grip_force_n >= 0, "contact.grip_force_n",
            "a finite number >= 0", c.grip_force_n)
    positive(c.static_friction, "contact.static_friction")
    positive(c.kinetic_friction, "contact.kinetic_friction")
    require(c.kinetic_friction <= c.static_friction, "contact.kinetic_friction",
            f"<= contact.static_friction ({c.static_friction})", c.kinetic_friction)
    positive(c.finger_radius_m, "contact.finger_radius_m")
    positive(c.contact_patch_radius_m, "contact.contact_patch_radius_m")


def _check_initial_state(s: schema.InitialState) -> None:
    for f in dc.fields(schema.InitialState):
        finite(getattr(s, f.name), f"initial_state.{f.name}")
    require(s.r_m >= 0, "initial_state.r_m", ">= 0", s.r_m)


def _check_simulation(sim: schema.SimulationParams, st: schema.SteeringParams) -> None:
    """The fields, and the steps' alignment: the fused block is a whole multiple of every
    step, the cycle step divides the steering tick, the averaged step is a multiple of it."""
    one_of(sim.fidelity, "simulation.fidelity", schema.FIDELITIES)
    one_of(sim.averaged_resistance, "simulation.averaged_resistance",
           schema.AVERAGED_RESISTANCES)
    positive(sim.cycle_time_step_s, "simulation.cycle_time_step_s")
    require(sim.cycle_time_step_s <= MAX_CYCLE_TIME_STEP_S, "simulation.cycle_time_step_s",
            f"<= {MAX_CYCLE_TIME_STEP_S:g} s (at least 16 steps per 300 Hz cycle)",
            sim.cycle_time_step_s)
    positive(sim.averaged_time_step_s, "simulation.averaged_time_step_s")
    positive(sim.fused_block_period_s, "simulation.fused_block_period_s")
    one_of(sim.kernels, "simulation.kernels", schema.KERNELS)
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
    one_of(cam.mode, "camera.mode", schema.CAMERA_MODES)
    positive(cam.frame_rate_hz, "camera.frame_rate_hz")
    require(cam.frame_rate_hz <= 1000, "camera.frame_rate_hz", "<= 1000 Hz",
            cam.frame_rate_hz)
    integer_in_range(cam.width_px, "camera.width_px", 16, 4096)
    integer_in_range(cam.height_px, "camera.height_px", 16, 4096)
    in_range(cam.vertical_fov_deg, "camera.vertical_fov_deg", 1, 150, unit="deg")
    require(len(cam.position_m) == 3 and all(math.isfinite(v) for v in cam.position_m)
            and cam.position_m[2] > 0.02, "camera.position_m",
            "[x, y, z] with z > 0.02 m (above the object)", cam.position_m)
    if cam.calibration_file:
        read_calibration(cam.calibration_file)  # InputError naming camera.calibration_file
    one_of(cam.corner_refinement, "camera.corner_refinement", schema.CORNER_REFINEMENTS)
    integer_in_range(cam.latency_frames, "camera.latency_frames", 0, 60)
    in_range(cam.dropout_probability, "camera.dropout_probability", 0, 1, high_open=True)
    integer_in_range(cam.seed, "camera.seed", 0)


def _check_marker(m: schema.MarkerParams, obj: schema.ObjectParams) -> None:
    """The marker's fields, and its printed label on the (already checked) object's face."""
    require(m.dictionary in dictionary_names(), "camera.marker.dictionary",
            "a cv2.aruco predefined dictionary such as DICT_4X4_50", m.dictionary)
    ids = aruco_dictionary(m.dictionary).bytesList.shape[0]
    require(isinstance(m.id, int) and 0 <= m.id < ids, "camera.marker.id",
            f"an integer in [0, {ids - 1}] for {m.dictionary}", m.id)
    in_range(m.size_m, "camera.marker.size_m", 0, 0.5, unit="m", note="(0 = automatic)")
    require(len(m.offset_m) == 2 and all(math.isfinite(v) for v in m.offset_m),
            "camera.marker.offset_m", "[x, y] in m", m.offset_m)
    finite(m.yaw_deg, "camera.marker.yaw_deg")
    thin_object = thin_object_from_params(obj)
    geometry = marker_geometry(m, thin_object)
    require(label_fits(thin_object, geometry), "camera.marker.size_m",
            f"small enough, with offset_m, for the {geometry.label_size_m * 1e3:.1f} mm "
            f"label to lie on the {obj.name}'s face", m.size_m)
    require(geometry.size_m >= MIN_MARKER_SIZE_M, "camera.marker.size_m",
            f"at least {MIN_MARKER_SIZE_M * 1e3:g} mm (the automatic size is "
            f"{geometry.size_m * 1e3:.1f} mm here: move offset_m towards the COM)", m.size_m)


def _check_degradation(d: schema.ImageDegradationParams) -> None:
    in_range(d.resolution_scale, "camera.degradation.resolution_scale", 0.05, 1)
    in_range(d.blur_sigma_px, "camera.degradation.blur_sigma_px", 0, 20, unit="px")
    in_range(d.noise_sigma_levels, "camera.degradation.noise_sigma_levels", 0, 128,
             unit="grey levels")
    in_range(d.exposure_gain, "camera.degradation.exposure_gain", 0, 10, low_open=True)


def _check_pose_noise(n: schema.PoseNoiseParams) -> None:
    in_range(n.position_sigma_m, "camera.pose_noise.position_sigma_m", 0, 0.1, unit="m")
    in_range(n.orientation_sigma_deg, "camera.pose_noise.orientation_sigma_deg", 0, 90,
             unit="deg")
