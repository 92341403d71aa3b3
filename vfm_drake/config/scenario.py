"""Scenario parameters of the VFM simulation, with every default and its source in one place.

A scenario is a tree of dataclasses loaded from YAML with
``pydrake.common.yaml.yaml_load_typed``; the shipped default lives in
``vfm_drake/data/default_scenario.yaml`` and only overrides what it names. All quantities
are SI unless the field name says otherwise (``_hz``, ``_deg``, ``_mm``).

The paper (Binyamin et al., arXiv:2412.14899) gives few physical parameters: the grip
force of its FEM (3 N), the vibration frequencies (168 Hz rotation, 240 Hz constant
translation) and the objects. The ERM eccentric moment m*l, the friction coefficients, the
preload f_b and the finger radius r_d are ours; each is justified beside its field.
"""


import dataclasses as dc
import math
from importlib import resources
from typing import Optional, Sequence

from pydrake.common.yaml import yaml_load_typed

from vfm_drake.config.checks import finite, positive, require
from vfm_drake.config.controller import ControllerParams, validate_controller
from vfm_drake.errors import InputError

FIDELITIES = ("cycle", "averaged")
AVERAGED_RESISTANCES = ("calibrated", "none")


@dc.dataclass
class ObjectParams:
    """The grasped object: a catalogue entry (vfm_drake/config/objects.py: disk, rectangle, card,
    ruler, phone), or a custom uniform lamina when ``outline_m`` is given."""

    name: str = "disk"
    # Custom outline [m]: convex, counter-clockwise (x, y) vertices in the body frame; it
    # is shifted so that its centroid (the COM) is the origin. Empty: the catalogue's.
    outline_m: list[list[float]] = dc.field(default_factory=list)
    # For a custom outline: thickness [m] and mass [kg].
    thickness_m: float = 0.0
    mass_kg: float = 0.0


@dc.dataclass
class ErmParams:
    """The eccentric-rotating-mass vibration motor inside the VFM shaft (eqs. 3-4)."""

    # m*l of eqs. 3-4 [kg*m], as felt at the contact. A 10 x 3.4 mm coin ERM (the paper's
    # Pololu part; Precision Microdrives 310-101 class) is rated 0.8 G on a 100 g test sled
    # at 12000 rpm: 0.78 N / (1257 rad/s)^2 = 5e-7 kg*m at the motor. The VFM's bending plate
    # amplifies it (paper, section II-A); we take a gain of 2.4 so that the paper's 168 Hz
    # rotation frequency is above the slip threshold (eq. 9) at the COM for every object it
    # used, the 172 g phone included.
    eccentric_moment_kg_m: float = 1.2e-6
    # First-order lag of the rotor speed [s]. Coin ERMs reach 90 % speed in about 40-50 ms
    # (datasheet "start time"), i.e. tau = 45 ms / ln 10 ~ 20 ms.
    spin_up_time_constant_s: float = 0.020
    # Coasting down has no drive torque, only bearing and air drag: datasheet "stop times"
    # are about twice the start times.
    spin_down_time_constant_s: float = 0.040
    # Amplitude of the normal force f_n relative to the in-plane force f_v. Eqs. 3-4 have 1;
    # the bending plate may transmit the normal component less well (DESIGN.md section 3).
    normal_force_ratio: float = 1.0


@dc.dataclass
class SteeringParams:
    """The geared DC motor turning the VFM shaft under the firmware's position loop."""

    # From the public VFM firmware (DESIGN.md section 1; its main.cpp and Controller.cpp):
    # PI on encoder counts, output clipped to +-360 and mapped to PWM duty +-1.
    gear_ratio: float = 200.0
    encoder_lines_per_motor_rev: int = 14
    proportional_gain_per_count: float = 5.0
    integral_gain_per_count_s: float = 1.0
    output_limit: float = 360.0
    # The firmware's loop runs free (its PID's Ts is 10 us); 1 kHz is ours, far above the
    # loop's bandwidth of about 10 Hz.
    control_period_s: float = 0.001
    # Output-shaft no-load speed [rad/s]: a 6 V micro metal gearmotor at about 200:1 runs
    # near 150 rpm = 15.7 rad/s.
    no_load_speed_rad_s: float = 15.7
    # Mechanical time constant of the small DC motor with the shaft reflected through the
    # gearbox [s]; 10-30 ms is typical for micro gearmotors.
    motor_time_constant_s: float = 0.020
    # PWM duty below which the gearmotor does not overcome its friction; micro gearmotors
    # start at about 5 % of their rated voltage. It gives the loop a dead band of
    # 0.05 * 360 / 5 = 3.6 counts, which the integral term then works off.
    breakaway_duty: float = 0.05

    @property
    def counts_per_rev(self) -> float:
        """Encoder counts per output-shaft revolution (2800 with the defaults)."""
        return self.encoder_lines_per_motor_rev * self.gear_ratio


@dc.dataclass
class ContactParams:
    """The VFM contact: preload, friction and the finger's radius (eqs. 6-10)."""

    # Preload f_b [N] of the two fingers on the object. The paper's FEM used 3 N; its
    # gripper "can only be coarsely modified". 3 N would put the slip threshold of eq. 9
    # above 250 Hz for every object, so we take a light grasp of 0.5 N.
    grip_force_n: float = 0.5
    # Dry polymer pairs (TPU sleeve on PLA, card PVC, steel, glass) have static friction
    # 0.5-0.8 and kinetic friction 10-20 % lower; DESIGN.md section 3 uses 0.6 / 0.5.
    static_friction: float = 0.6
    kinetic_friction: float = 0.5
    # Radius r_d of the vibrating finger [m], the lever arm of the tilt couple (eq. 7): the
    # shaft houses a 10 mm ERM inside a PLA wall and a TPU sleeve, about 16 mm across.
    finger_radius_m: float = 0.008
    # Radius of the patch through which the sleeve rubs the object [m]; it sets the
    # torsional friction (DESIGN.md section 3). The paper assumes torsional friction
    # negligible and reports experiments that bear it out (section II-B-2): the soft
    # sleeve's patch is much smaller than the finger. A Hertz contact of the rounded TPU
    # tip (E ~ 26 MPa, radius r_d) under ~1.3 N is 0.6 mm in radius; we take 2 mm to allow
    # for the sleeve's flattening.
    contact_patch_radius_m: float = 0.002

    @property
    def torsion_radius_m(self) -> float:
        """Torsional radius rho of the patch's limit surface [m].

        A uniformly loaded disk of radius a resists a pure spin with mu f_N (2/3) a, so its
        ellipsoidal limit surface (Howe & Cutkosky 1996) scales torque by rho = 2/3 a.
        """
        return 2.0 / 3.0 * self.contact_patch_radius_m


@dc.dataclass
class InitialState:
    """The initial state: the object's polar COM coordinates and orientation in frame O,
    and the shaft's angle (0 = homed, along O's +x axis)."""

    r_m: float = 0.0
    phi_rad: float = 0.0
    psi_rad: float = 0.0
    rdot_m_s: float = 0.0
    phidot_rad_s: float = 0.0
    psidot_rad_s: float = 0.0
    shaft_angle_rad: float = 0.0


@dc.dataclass
class SimulationParams:
    """How the station is integrated."""

    # "cycle" resolves every vibration cycle; "averaged" is the paper's reduction with a
    # cycle-averaged resistance (DESIGN.md section 3).
    fidelity: str = "cycle"
    # Step of the cycle model [s]: 16 kHz, 53 steps per cycle at 300 Hz; the drift speed
    # differs from a 4 us reference by under 2 % (tests/test_physics_acceptance.py). It is
    # the steering tick over a power of two, so that the separate systems' update times
    # coincide exactly in floating point and their updates are simultaneous, as the fused
    # system assumes.
    cycle_time_step_s: float = 6.25e-5
    # Step of the averaged model [s], a whole multiple of the steering loop's tick. 1 ms:
    # a rotating object's orbit drifts outward by an amount that scales with the step
    # (1.3 mm/s at 5 ms, 0.2 mm/s at 1 ms for the disk spinning at 9 rad/s).
    averaged_time_step_s: float = 1.0e-3
    # "calibrated": the resistance fitted from the cycle model; "none": exactly eqs. 11-13.
    averaged_resistance: str = "calibrated"
    # The averaged model's calibration table; empty = the one shipped in vfm_drake/data,
    # made from the default friction coefficients by 'vfm-drake calibrate-averaged'.
    averaged_calibration_file: str = ""
    # One fused LeafSystem per step block (fast) or the separate LeafSystems (inspectable);
    # both give the same trajectory (tests/test_station.py).
    fused: bool = True
    # Inputs are sampled once per block of the fused system [s]; a whole multiple of both
    # model steps and of the steering tick, and shorter than the 60 Hz camera period.
    fused_block_period_s: float = 0.01
    # The fused system's loop compiled by numba, or interpreted (the reference, 20-60x
    # slower): vfm_drake/physics/jit.py.
    kernels: str = "compiled"


CAMERA_MODES = ("pose_noise", "rendered")
CORNER_REFINEMENTS = ("subpix", "apriltag")


@dc.dataclass
class MarkerParams:
    """The ArUco marker printed on the object's top face (vfm_drake/perception/marker.py)."""

    # A 4x4 dictionary has the largest modules for a given marker size, which matters at
    # the camera's 0.7 mm per pixel; 50 ids are plenty for one object.
    dictionary: str = "DICT_4X4_50"
    # The only id the estimator accepts: any other marker in view is ignored.
    id: int = 0
    # Side of the black square [m]; 0 = the largest up to 40 mm whose white-bordered label
    # fits on the object (40 mm; 13 mm on the 20 mm ruler). The paper gives no size.
    size_m: float = 0.0
    # Centre of the marker in the object's body frame B [m] (B's origin is the COM) and its
    # rotation about B's z [deg]: the marker-to-COM offset the estimator undoes.
    offset_m: list[float] = dc.field(default_factory=lambda: [0.0, 0.0])
    yaw_deg: float = 0.0


@dc.dataclass
class ImageDegradationParams:
    """What makes the rendered image as poor as a real one (DESIGN.md section 4). With the
    defaults the estimator's mean error is about half the paper's 1.5 mm and 1 degree
    (README, "Perception"; `vfm-drake perception-check` measures it)."""

    # Effective resolution as a fraction of the image size, in (0, 1]: the frame is
    # area-averaged down and scaled back up. A cheap webcam's 60 Hz mode is often a binned
    # or upscaled readout with soft optics; 0.4 (256 x 192 real pixels, 1.7 mm per pixel
    # at the object) is near the poorest image in which the 40 mm marker is still found in
    # over 99 % of the poses (0.3: 91 %, 0.25: 67 %). The paper's 1.5 mm and 1 degree
    # are not reached by image quality alone: a poorer image loses the marker first
    # (README, "Perception").
    resolution_scale: float = 0.4
    # Gaussian blur sigma [px]: defocus and the 60 Hz exposure's motion smear, about one
    # pixel.
    blur_sigma_px: float = 1.0
    # Additive Gaussian sensor noise [8-bit grey levels]: a small-pixel CMOS sensor at
    # indoor light and high gain, about 3 % of full scale.
    noise_sigma_levels: float = 8.0
    # Exposure gain on the rendered intensities (1 = as rendered, clipped at 255): indoor
    # light under a short 60 Hz exposure leaves the image a little dark.
    exposure_gain: float = 0.7


@dc.dataclass
class PoseNoiseParams:
    """The pose_noise mode's model of the estimator's error: independent Gaussian errors
    on the COM's x and y in O and on psi, per frame. The defaults match the rendered
    mode's measured error with the default degradation (README, "Perception")."""

    # 500 rendered frames of the disk (`vfm-drake perception-check --frames 500`): mean
    # COM error 0.70 mm = sigma sqrt(pi / 2), orientation RMS 0.47 degree.
    position_sigma_m: float = 0.00056
    orientation_sigma_deg: float = 0.47


@dc.dataclass
class CameraParams:
    """The overhead camera and the pose estimator (DESIGN.md section 4)."""

    # "pose_noise": no rendering, the estimate is the true pose plus noise (fast, for
    # campaigns; the default, so runs keep the dynamics' speed). "rendered": RgbdSensor
    # images through ArucoPoseEstimator, 10-20 ms of rendering and 2-5 ms of estimation
    # per frame.
    mode: str = "pose_noise"
    # The paper's camera tracks at 60 Hz (section III).
    frame_rate_hz: float = 60.0
    # Image size [px] and vertical field of view [deg]: a 640x480 USB camera at 60 Hz with
    # a typical 45 degree lens. The paper gives neither.
    width_px: int = 640
    height_px: int = 480
    vertical_fov_deg: float = 45.0
    # Position of the camera in O [m]; it looks straight down O's -z. 0.40 m above the
    # contact sees 0.44 x 0.33 m, the whole disk anywhere within 60 mm of the contact.
    position_m: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.40])
    # The estimator's intrinsics and X_OC: an OpenCV calibration YAML
    # (vfm_drake/perception/camera_model.py); empty = exactly the simulated camera's.
    calibration_file: str = ""
    # Corner refinement: "subpix" (cv2.cornerSubPix, about 2 ms a frame) or "apriltag"
    # (cv2.aruco's AprilTag refinement: about 40 ms a frame, too slow for 60 Hz here).
    corner_refinement: str = "subpix"
    # Whole frames between a frame's capture and its estimate's release: exposure, USB
    # transfer and detection take about one 60 Hz frame on a webcam pipeline.
    latency_frames: int = 1
    # Probability that a frame is lost (dropped by the driver, motion-blurred beyond
    # detection): the estimate then holds and measurement_valid is 0. Ours: 0.
    dropout_probability: float = 0.0
    # Seed of the image noise, the pose noise and the dropouts (each frame draws from
    # (seed, frame index), so runs are reproducible).
    seed: int = 0
    marker: MarkerParams = dc.field(default_factory=MarkerParams)
    degradation: ImageDegradationParams = dc.field(default_factory=ImageDegradationParams)
    pose_noise: PoseNoiseParams = dc.field(default_factory=PoseNoiseParams)


@dc.dataclass
class Scenario:
    """Everything a simulation run needs; see the dataclasses above for units."""

    object: ObjectParams = dc.field(default_factory=ObjectParams)
    erm: ErmParams = dc.field(default_factory=ErmParams)
    steering: SteeringParams = dc.field(default_factory=SteeringParams)
    contact: ContactParams = dc.field(default_factory=ContactParams)
    initial_state: InitialState = dc.field(default_factory=InitialState)
    simulation: SimulationParams = dc.field(default_factory=SimulationParams)
    controller: ControllerParams = dc.field(default_factory=ControllerParams)
    camera: CameraParams = dc.field(default_factory=CameraParams)


def validate_scenario(scenario: Scenario) -> Scenario:
    """Checks every field's range; raises InputError naming the first bad field."""
    from vfm_drake.config.objects import OBJECT_CATALOGUE, thin_object_from_params

    obj = scenario.object
    if obj.outline_m:
        positive(obj.thickness_m, "object.thickness_m")
        positive(obj.mass_kg, "object.mass_kg")
        try:
            thin_object_from_params(obj)
        except ValueError as e:
            raise InputError(f"object.outline_m is not allowed: {e}") from None
    else:
        require(obj.name in OBJECT_CATALOGUE, "object.name",
                 "one of " + ", ".join(OBJECT_CATALOGUE) + " (or give object.outline_m)",
                 obj.name)
    erm = scenario.erm
    positive(erm.eccentric_moment_kg_m, "erm.eccentric_moment_kg_m")
    positive(erm.spin_up_time_constant_s, "erm.spin_up_time_constant_s")
    positive(erm.spin_down_time_constant_s, "erm.spin_down_time_constant_s")
    require(math.isfinite(erm.normal_force_ratio) and 0 <= erm.normal_force_ratio <= 1,
             "erm.normal_force_ratio", "in [0, 1]", erm.normal_force_ratio)
    st = scenario.steering
    for name in ("gear_ratio", "proportional_gain_per_count", "output_limit", "control_period_s",
                 "no_load_speed_rad_s", "motor_time_constant_s"):
        positive(getattr(st, name), f"steering.{name}")
    require(math.isfinite(st.breakaway_duty) and 0 <= st.breakaway_duty < 1,
             "steering.breakaway_duty", "in [0, 1)", st.breakaway_duty)
    require(st.encoder_lines_per_motor_rev >= 1, "steering.encoder_lines_per_motor_rev",
             "an integer >= 1", st.encoder_lines_per_motor_rev)
    require(math.isfinite(st.integral_gain_per_count_s) and st.integral_gain_per_count_s >= 0,
             "steering.integral_gain_per_count_s", "a finite number >= 0",
             st.integral_gain_per_count_s)
    c = scenario.contact
    require(math.isfinite(c.grip_force_n) and c.grip_force_n >= 0, "contact.grip_force_n",
             "a finite number >= 0", c.grip_force_n)
    positive(c.static_friction, "contact.static_friction")
    positive(c.kinetic_friction, "contact.kinetic_friction")
    require(c.kinetic_friction <= c.static_friction, "contact.kinetic_friction",
             f"<= contact.static_friction ({c.static_friction})", c.kinetic_friction)
    positive(c.finger_radius_m, "contact.finger_radius_m")
    positive(c.contact_patch_radius_m, "contact.contact_patch_radius_m")
    for f in dc.fields(InitialState):
        finite(getattr(scenario.initial_state, f.name), f"initial_state.{f.name}")
    require(scenario.initial_state.r_m >= 0, "initial_state.r_m", ">= 0",
             scenario.initial_state.r_m)
    sim = scenario.simulation
    require(sim.fidelity in FIDELITIES, "simulation.fidelity", " or ".join(FIDELITIES),
             sim.fidelity)
    require(sim.averaged_resistance in AVERAGED_RESISTANCES, "simulation.averaged_resistance",
             " or ".join(AVERAGED_RESISTANCES), sim.averaged_resistance)
    positive(sim.cycle_time_step_s, "simulation.cycle_time_step_s")
    require(sim.cycle_time_step_s <= 2e-4, "simulation.cycle_time_step_s",
             "<= 2e-4 s (at least 16 steps per 300 Hz cycle)", sim.cycle_time_step_s)
    positive(sim.averaged_time_step_s, "simulation.averaged_time_step_s")
    positive(sim.fused_block_period_s, "simulation.fused_block_period_s")
    require(sim.kernels in ("compiled", "python"), "simulation.kernels", "compiled or python",
            sim.kernels)
    for name, step in (("steering.control_period_s", st.control_period_s),
                       ("simulation.averaged_time_step_s", sim.averaged_time_step_s),
                       ("simulation.cycle_time_step_s", sim.cycle_time_step_s)):
        ratio = sim.fused_block_period_s / step
        require(abs(ratio - round(ratio)) < 1e-9 and round(ratio) >= 1,
                 "simulation.fused_block_period_s",
                 f"a whole multiple of {name} ({step} s)", sim.fused_block_period_s)
    ratio = st.control_period_s / sim.cycle_time_step_s
    require(abs(ratio - round(ratio)) < 1e-9, "simulation.cycle_time_step_s",
             f"a whole divisor of steering.control_period_s ({st.control_period_s} s)",
             sim.cycle_time_step_s)
    ratio = sim.averaged_time_step_s / st.control_period_s
    require(abs(ratio - round(ratio)) < 1e-9 and round(ratio) >= 1,
             "simulation.averaged_time_step_s",
             f"a whole multiple of steering.control_period_s ({st.control_period_s} s)",
             sim.averaged_time_step_s)
    validate_controller(scenario.controller)
    _validate_camera(scenario)
    return scenario


def _validate_camera(scenario: Scenario) -> None:
    from vfm_drake.config.objects import thin_object_from_params
    from vfm_drake.perception.marker import (
        aruco_dictionary,
        dictionary_names,
        label_fits,
        marker_geometry,
    )

    cam = scenario.camera
    require(cam.mode in CAMERA_MODES, "camera.mode", " or ".join(CAMERA_MODES), cam.mode)
    positive(cam.frame_rate_hz, "camera.frame_rate_hz")
    require(cam.frame_rate_hz <= 1000, "camera.frame_rate_hz", "<= 1000 Hz",
             cam.frame_rate_hz)
    for name in ("width_px", "height_px"):
        value = getattr(cam, name)
        require(isinstance(value, int) and 16 <= value <= 4096, f"camera.{name}",
                 "an integer in [16, 4096]", value)
    require(math.isfinite(cam.vertical_fov_deg) and 1 <= cam.vertical_fov_deg <= 150,
             "camera.vertical_fov_deg", "in [1, 150] deg", cam.vertical_fov_deg)
    require(len(cam.position_m) == 3 and all(math.isfinite(v) for v in cam.position_m)
             and cam.position_m[2] > 0.02, "camera.position_m",
             "[x, y, z] with z > 0.02 m (above the object)", cam.position_m)
    if cam.calibration_file:
        from vfm_drake.perception.camera_model import read_calibration

        read_calibration(cam.calibration_file)  # InputError naming camera.calibration_file
    require(cam.corner_refinement in CORNER_REFINEMENTS, "camera.corner_refinement",
             " or ".join(CORNER_REFINEMENTS), cam.corner_refinement)
    require(isinstance(cam.latency_frames, int) and 0 <= cam.latency_frames <= 60,
             "camera.latency_frames", "an integer in [0, 60]", cam.latency_frames)
    require(math.isfinite(cam.dropout_probability) and 0 <= cam.dropout_probability < 1,
             "camera.dropout_probability", "in [0, 1)", cam.dropout_probability)
    require(isinstance(cam.seed, int) and cam.seed >= 0, "camera.seed", "an integer >= 0",
             cam.seed)
    m = cam.marker
    require(m.dictionary in dictionary_names(), "camera.marker.dictionary",
             "a cv2.aruco predefined dictionary such as DICT_4X4_50", m.dictionary)
    ids = aruco_dictionary(m.dictionary).bytesList.shape[0]
    require(isinstance(m.id, int) and 0 <= m.id < ids, "camera.marker.id",
             f"an integer in [0, {ids - 1}] for {m.dictionary}", m.id)
    require(math.isfinite(m.size_m) and 0 <= m.size_m <= 0.5, "camera.marker.size_m",
             "in [0, 0.5] m (0 = automatic)", m.size_m)
    require(len(m.offset_m) == 2 and all(math.isfinite(v) for v in m.offset_m),
             "camera.marker.offset_m", "[x, y] in m", m.offset_m)
    finite(m.yaw_deg, "camera.marker.yaw_deg")
    thin_object = thin_object_from_params(scenario.object)
    geometry = marker_geometry(m, thin_object)
    require(label_fits(thin_object, geometry),
             "camera.marker.size_m",
             f"small enough, with offset_m, for the {geometry.label_size_m * 1e3:.1f} mm "
             f"label to lie on the {scenario.object.name}'s face", m.size_m)
    require(geometry.size_m >= 0.005, "camera.marker.size_m",
             f"at least 5 mm (the automatic size is {geometry.size_m * 1e3:.1f} mm here: "
             "move offset_m towards the COM)", m.size_m)
    d = cam.degradation
    require(math.isfinite(d.resolution_scale) and 0.05 <= d.resolution_scale <= 1,
             "camera.degradation.resolution_scale", "in [0.05, 1]", d.resolution_scale)
    require(math.isfinite(d.blur_sigma_px) and 0 <= d.blur_sigma_px <= 20,
             "camera.degradation.blur_sigma_px", "in [0, 20] px", d.blur_sigma_px)
    require(math.isfinite(d.noise_sigma_levels) and 0 <= d.noise_sigma_levels <= 128,
             "camera.degradation.noise_sigma_levels", "in [0, 128] grey levels",
             d.noise_sigma_levels)
    require(math.isfinite(d.exposure_gain) and 0 < d.exposure_gain <= 10,
             "camera.degradation.exposure_gain", "in (0, 10]", d.exposure_gain)
    n = cam.pose_noise
    require(math.isfinite(n.position_sigma_m) and 0 <= n.position_sigma_m <= 0.1,
             "camera.pose_noise.position_sigma_m", "in [0, 0.1] m", n.position_sigma_m)
    require(math.isfinite(n.orientation_sigma_deg) and 0 <= n.orientation_sigma_deg <= 90,
             "camera.pose_noise.orientation_sigma_deg", "in [0, 90] deg",
             n.orientation_sigma_deg)


DEFAULT_SCENARIO_RESOURCE = "default_scenario.yaml"


def load_scenario(filename: Optional[str] = None, *, overrides: Sequence[str] = ()
                  ) -> Scenario:
    """Loads the shipped default scenario, then the user's YAML file over it (if given),
    then each YAML text of ``overrides`` over that in turn (``--scenario-text '{controller:
    {duty_cycle: 0.4}}'``): every layer names only the fields it changes.

    Raises InputError (one line, naming the field) on unknown keys, wrong types, values out
    of range or a missing file.
    """
    text = resources.files("vfm_drake.data").joinpath(DEFAULT_SCENARIO_RESOURCE).read_text()
    scenario = _load_yaml(text, Scenario(), "the default scenario")
    if filename is not None:
        try:
            with open(filename, encoding="utf-8") as f:
                text = f.read()
        except OSError as e:
            raise InputError(f"--scenario {filename}: cannot be read ({e.strerror})") from None
        scenario = _load_yaml(text, scenario, filename)
    for text in overrides:
        scenario = _load_yaml(text, scenario, "--scenario-text")
    return validate_scenario(scenario)


def _load_yaml(text: str, defaults: Scenario, where: str) -> Scenario:
    try:
        return yaml_load_typed(schema=Scenario, data=text or "{}", defaults=defaults)
    except (RuntimeError, ValueError, TypeError, AssertionError) as e:
        message = " ".join(str(e).split()) or type(e).__name__
        raise InputError(f"scenario {where}: {message}") from None


def scenario_as_dict(scenario: Scenario) -> dict:
    """Every parameter of the scenario, SI units, for the JSON outputs."""
    return dc.asdict(scenario)
