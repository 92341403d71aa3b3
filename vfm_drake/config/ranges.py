"""The physical range of every numeric scenario field, each with its source, and the caps
of what a command may ask for (durations, counts).

A range is not a tolerance for what the model handles well: it is what a VFM, its objects
and its camera can physically be, so that a value outside it (a 1 kg m eccentric moment, a
friction coefficient of 1e6, a 1e-12 s step) is a typing error, refused before a run with
a line naming the field. "Ours" marks a bound we chose, with the reason; the defaults and
their sources are in vfm_drake/config/schema.py (docs/design.md, "Scenario parameters").
"""

from __future__ import annotations

import math

from vfm_drake.config.checks import Range

# --- Caps of a run (the command line's options and the scenario's durations) ---------
# Simulated time of one run [s]: ours, an hour; Table I's trials time out at 120 s and
# the cycle model runs ~1 s simulated per wall second, so an hour is an hour's wait.
MAX_SIMULATED_S = 3600.0
# Wall-clock time of a hardware process asked to stop by itself (driver, sil, camera
# --seconds) [s]: ours, one day (without --seconds they run until a signal).
MAX_WALL_S = 86400.0
# Trials of one command: ours, 100 tables of the paper's 100 trials (Table I).
MAX_TRIALS = 10000
# Seeds: numpy's SeedSequence takes any integer >= 0; ours, a 32-bit one.
MAX_SEED = 2**32 - 1
# The ERM's drive frequency [Hz]: the firmware's 0x22 request carries at most 1000 Hz
# (vfm_drake.hardware.can_protocol.MAX_FREQUENCY_HZ; a test keeps the two equal), far
# above a coin ERM's ~250 Hz at its rated voltage.
MAX_FREQUENCY_HZ = 1000.0
# The ERM's pulse period [s]: what the 0x22 request's whole milliseconds in a uint16 hold.
PULSE_PERIOD_S = Range(0.001, 65.535, "s", note="(whole ms of the firmware's uint16)")
# Any angle [rad]: the same pose modulo a turn; ours, ten turns either way.
ANGLE_RAD = Range(-20 * math.pi, 20 * math.pi, "rad")
# A custom outline's vertices: the catalogue's disk has 256; ours, four times that.
MAX_OUTLINE_VERTICES = 1024
# A custom object's density [kg/m^3], mass / (area * thickness): from expanded polystyrene
# (~15) to osmium (22,590), the densest element.
DENSITY_KG_M3 = Range(10.0, 23000.0, "kg/m^3", note="(foam to osmium)")
# A custom outline's extent [m]: no vertex further than this from the COM; ours, a
# tray's half-width (the paper's largest object is the 180 mm ruler).
MAX_OUTLINE_RADIUS_M = 0.5


def _positive_up_to(high: float, unit: str) -> Range:
    return Range(0.0, high, unit, low_open=True)


SCENARIO_RANGES: dict[str, Range] = {
    # A custom thin object (with object.outline_m): a sheet of paper is 0.1 mm, the
    # paper's phone 7.85 mm; ours, 10 um to 50 mm.
    "object.thickness_m": Range(1e-5, 0.05, "m"),
    # The paper's objects weigh 14-172 g (Table II); ours, 0.1 g to 5 kg (a tablet is
    # 0.5 kg, 5 kg is beyond any parallel gripper's in-hand payload).
    "object.mass_kg": Range(1e-4, 5.0, "kg"),
    # m l of eqs. 3-4 [kg m]: the default 1.2e-6 is a coin ERM's 5e-7 times the plate's
    # gain 2.4; ours, 1e-8 to 1e-4 (a 20 g mass at 5 mm, more than fits the 16 mm finger).
    "erm.eccentric_moment_kg_m": Range(1e-8, 1e-4, "kg m"),
    # Rotor lags [s]: coin ERMs start in 40-100 ms (tau 20-45 ms); ours, 1 ms to 1 s.
    "erm.spin_up_time_constant_s": Range(1e-3, 1.0, "s"),
    "erm.spin_down_time_constant_s": Range(1e-3, 1.0, "s"),
    # f_n / f_v: 1 in eqs. 3-4; the plate may pass the normal component less, not more;
    # negative is the other spin sense.
    "erm.normal_force_ratio": Range(-1.0, 1.0),
    # The housing the ERM shakes (multibody force drive): ours, from the bare 1 g motor
    # (0.5 g) to a 200 g finger, heavier than any object of the paper's (172 g).
    "erm.housing_mass_kg": Range(5e-4, 0.2, "kg"),
    # Its mount: from a rubber band (1 N/m) to a stiff PLA cantilever (1e7 N/m, a 16 mm
    # shaft 30 mm long is ~1e6 N/m); damping up to 100 N s/m (ours).
    "erm.mount_stiffness_n_m": Range(1.0, 1e7, "N/m"),
    "erm.mount_damping_n_s_m": Range(0.0, 100.0, "N s/m"),
    # Micro metal gearmotors are sold from 5:1 to 1000:1.
    "steering.gear_ratio": Range(1.0, 1000.0),
    # Magnetic encoders have 3-14 lines, optical ones up to a few thousand.
    "steering.encoder_lines_per_motor_rev": Range(1, 10000, integer=True),
    # The firmware's PI on counts (default 5 and 1): ours, up to where one count of error
    # saturates the output many times over.
    "steering.proportional_gain_per_count": Range(1e-3, 1e4),
    "steering.integral_gain_per_count_s": Range(0.0, 1e4),
    # The PI's output scale, 360 in the firmware: a 16-bit PWM compare holds at most 65535.
    "steering.output_limit": Range(1.0, 65535.0),
    # Loop tick [s]: ours, 0.1 ms (a microcontroller's loop) to 10 ms (the fused block; the
    # loop's bandwidth is ~10 Hz).
    "steering.control_period_s": Range(1e-4, 0.01, "s"),
    # Output-shaft no-load speed [rad/s]: 1000:1 at 6 V is ~3 rad/s, 5:1 ~650 rad/s.
    "steering.no_load_speed_rad_s": Range(0.1, 1000.0, "rad/s"),
    "steering.motor_time_constant_s": Range(1e-4, 1.0, "s"),
    "steering.breakaway_duty": Range(0.0, 1.0, high_open=True),
    # The grasp's preload f_b [N] (paper, section II-A: both fingers exert f_b "to establish
    # a grasp"; its FEM used 3 N). 0 N is no grasp: the fingers only touch and nothing holds
    # the object once the grasp axis leaves the vertical; ours, 10 mN (about a gram-force,
    # finer than a gripper's force control: the paper says f_b "can be only coarsely
    # modified") to 50 N, above which the default ERM meets eq. 9 at no frequency up to
    # the firmware's 1000 Hz (m l w^2 = 47 N there).
    "contact.grip_force_n": Range(0.01, 50.0, "N", note="(a grasp's preload)"),
    # Dry friction: PTFE on steel 0.04, rubber on glass up to ~2; beyond is adhesion.
    "contact.static_friction": Range(0.01, 2.0),
    "contact.kinetic_friction": Range(0.01, 2.0),
    # The finger's radius r_d [m]: 8 mm; ours, 1 to 50 mm spans any gripper's finger.
    "contact.finger_radius_m": Range(1e-3, 0.05, "m"),
    # The sleeve's contact patch [m]: a Hertz estimate gives 0.6 mm (ours, from 10 um);
    # it also lies inside the finger (a cross-field check).
    "contact.contact_patch_radius_m": Range(1e-5, 0.05, "m"),
    # The normal law's sleeve and grip (vfm_drake/config/schema.py has the estimates):
    # contact stiffness from a 1 mm foam pad (1e2 N/m) to steel on steel (1e9 N/m);
    # Hunt-Crossley dissipation 0 (elastic) to 100 s/m (a restitution near 0 at 1 cm/s);
    # the grip from nothing to a rigid jaw (1e8 N/m), damping up to 1e3 N s/m.
    "contact.pad_stiffness_n_m": Range(1e2, 1e9, "N/m"),
    "contact.pad_dissipation_s_m": Range(0.0, 100.0, "s/m"),
    # The sleeve's force exponent: 1 (linear) to 2 (a hydroelastic sphere); ours, up to 3.
    "contact.pad_force_exponent": Range(1.0, 3.0),
    "contact.grip_stiffness_n_m": Range(0.0, 1e8, "N/m"),
    "contact.grip_damping_n_s_m": Range(0.0, 1e3, "N s/m"),
    # The start (ours): the COM within the outline's extent, any angle, and speeds well
    # above what the VFM gives (drift of mm/s to cm/s, spins of a few rad/s).
    "initial_state.r_m": Range(0.0, MAX_OUTLINE_RADIUS_M, "m"),
    "initial_state.phi_rad": ANGLE_RAD,
    "initial_state.psi_rad": ANGLE_RAD,
    "initial_state.rdot_m_s": Range(-1.0, 1.0, "m/s"),
    "initial_state.phidot_rad_s": Range(-100.0, 100.0, "rad/s"),
    "initial_state.psidot_rad_s": Range(-100.0, 100.0, "rad/s"),
    "initial_state.shaft_angle_rad": ANGLE_RAD,
    # The cycle model's step [s]: at least 16 steps per 300 Hz cycle (2e-4); ours, at most
    # 1 MHz (a finer step resolves nothing more and a run would take days).
    "simulation.cycle_time_step_s": Range(1e-6, 2e-4, "s",
                                          note="(at least 16 steps per 300 Hz cycle)"),
    # The multibody reference's step [s]: as the cycle model's.
    "simulation.multibody_time_step_s": Range(1e-6, 2e-4, "s",
                                              note="(at least 16 steps per 300 Hz cycle)"),
    # Elements across the multibody pad's patch: ours, from a coarse 0.5 to a fine 10
    # (1e5 tetrahedra in the 8 mm sphere).
    "simulation.multibody_patch_elements": Range(0.5, 10.0),
    # The averaged step [s]: a spinning orbit drifts out in proportion to it (0.2 mm/s at
    # 1 ms); ours, 0.1 ms to the block.
    "simulation.averaged_time_step_s": Range(1e-4, 0.01, "s"),
    # Inputs are sampled once per block [s]: shorter than the camera's 60 Hz period.
    "simulation.fused_block_period_s": Range(1e-3, 1.0 / 60.0, "s"),
    # The camera (schema: a 640x480 USB camera at 60 Hz, 0.40 m above the contact).
    "camera.frame_rate_hz": Range(1.0, 1000.0, "Hz"),
    "camera.width_px": Range(16, 4096, "px", integer=True),
    "camera.height_px": Range(16, 4096, "px", integer=True),
    "camera.vertical_fov_deg": Range(1.0, 150.0, "deg"),
    "camera.latency_frames": Range(0, 60, integer=True),
    "camera.dropout_probability": Range(0.0, 1.0, high_open=True),
    "camera.seed": Range(0, MAX_SEED, integer=True),
    # 0 = automatic; ours, at most a 0.5 m marker.
    "camera.marker.size_m": Range(0.0, 0.5, "m", note="(0 = automatic)"),
    "camera.marker.yaw_deg": Range(-360.0, 360.0, "deg"),
    # Image degradation (schema: measured against perception-check).
    "camera.degradation.resolution_scale": Range(0.05, 1.0),
    "camera.degradation.blur_sigma_px": Range(0.0, 20.0, "px"),
    "camera.degradation.noise_sigma_levels": Range(0.0, 128.0, "grey levels"),
    "camera.degradation.exposure_gain": Range(0.0, 10.0, low_open=True),
    "camera.pose_noise.position_sigma_m": Range(0.0, 0.1, "m"),
    "camera.pose_noise.orientation_sigma_deg": Range(0.0, 90.0, "deg"),
}

# The controller's cyclic radius [m] when given as a number (config/controller.py checks
# it: it may also be "auto").
CYCLIC_RADIUS_M = _positive_up_to(MAX_OUTLINE_RADIUS_M, "m")

# The controller's fields, beyond config/controller.py's validate_controller (which checks
# their signs): what they can physically be. Ours unless said; the paper's values in
# config/controller.py. To move into validate_controller with the controller's rewrite.
CONTROLLER_RANGES: dict[str, Range] = {
    "controller.period_s": Range(1e-3, 0.1, "s"),            # the camera tracks at 60 Hz
    "controller.position_tolerance_m": _positive_up_to(0.05, "m"),       # paper: 1 mm
    "controller.orientation_tolerance_rad": _positive_up_to(math.pi, "rad"),  # 1 degree
    "controller.rotation_frequency_hz": _positive_up_to(MAX_FREQUENCY_HZ, "Hz"),
    "controller.kick_duration_s": _positive_up_to(10.0, "s"),           # paper: 0.1 s
    "controller.translation_frequency_hz": _positive_up_to(MAX_FREQUENCY_HZ, "Hz"),
    "controller.pulse_period_s": PULSE_PERIOD_S,
    "controller.steering_hold_radius_m": _positive_up_to(0.05, "m"),
    "controller.steering_period_s": Range(1e-3, 0.1, "s"),  # the firmware's 10 ms
    "controller.body_bearing_window_s": _positive_up_to(60.0, "s"),
    "controller.steering_max_lead_rad": _positive_up_to(math.pi, "rad"),
    "controller.max_running_slew_rad": _positive_up_to(math.pi, "rad"),
    "controller.max_running_spin_rad_s": _positive_up_to(100.0, "rad/s"),
    "controller.phase_pause_s": _positive_up_to(60.0, "s"),
    "controller.settle_rate_rad_s": _positive_up_to(100.0, "rad/s"),
    "controller.max_settle_s": _positive_up_to(600.0, "s"),
    "controller.max_aims_per_pause": Range(1, 100, integer=True),
    "controller.coast_deceleration_rad_s2": _positive_up_to(1e4, "rad/s^2"),
    "controller.max_rotations": Range(1, 100, integer=True),
    "controller.max_circle_initiation_s": _positive_up_to(MAX_SIMULATED_S, "s"),
    "controller.rotation_stall_s": _positive_up_to(MAX_SIMULATED_S, "s"),
    "controller.alignment_range_rad": _positive_up_to(math.pi, "rad"),
    "controller.alignment_stroke_rad": _positive_up_to(math.pi, "rad"),
    "controller.alignment_rate_rad_s": _positive_up_to(100.0, "rad/s"),
    "controller.max_alignment_strokes": Range(1, 1000, integer=True),
    "controller.timeout_s": _positive_up_to(MAX_SIMULATED_S, "s"),
    "controller.max_estimate_loss_s": _positive_up_to(MAX_SIMULATED_S, "s"),
}
