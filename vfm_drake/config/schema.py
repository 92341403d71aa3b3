"""The scenario's schema: a tree of dataclasses, every default with its unit and source.

``vfm_drake.config.loading`` reads it from YAML with ``pydrake.common.yaml.yaml_load_typed``
(the shipped ``vfm_drake/data/default_scenario.yaml`` names only what it changes). All
quantities are SI unless the field's name says otherwise (``_hz``, ``_deg``, ``_px``).
The paper (Binyamin et al., arXiv:2412.14899) gives the grip force of its FEM, the
vibration frequencies and the objects; the other physical parameters are ours, each
justified beside its field (docs/design.md, "Scenario parameters").
"""

# No "from __future__ import annotations" here: yaml_load_typed reads the real types.
import dataclasses as dc

from vfm_drake.config.controller import ControllerParams
from vfm_drake.config.uncertainty import UncertaintyParams

FIDELITIES = ("cycle", "averaged", "multibody")
MULTIBODY_DRIVES = ("force", "orbit")
NORMAL_MODELS = ("quasi_static", "compliant")
AVERAGED_RESISTANCES = ("calibrated", "none")
KERNELS = ("compiled", "python")
CAMERA_MODES = ("pose_noise", "rendered")
CAMERA_RENDERERS = ("sprite", "vtk")
CORNER_REFINEMENTS = ("subpix", "apriltag")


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

    # m*l of eqs. 3-4 [kg m] as felt at the contact: a coin ERM's 5e-7 at the motor times
    # a bending-plate gain of 2.4 (ours; docs/design.md, "ERM force source").
    eccentric_moment_kg_m: float = 1.2e-6
    # Rotor-speed lag spinning up [s]: coin ERMs reach 90 % speed in 40-50 ms (datasheet
    # start time), tau = 45 ms / ln 10.
    spin_up_time_constant_s: float = 0.020
    # Coasting down [s]: datasheet stop times are about twice the start times.
    spin_down_time_constant_s: float = 0.040
    # Amplitude of f_n relative to f_v: 1 in eqs. 3-4; the bending plate may transmit the
    # normal component less well (docs/design.md, "ERM force source"). Negative: the rotor
    # spins the other way, f_n = +|k_n| m l w^2 sin(vartheta) as eq. 4 is printed, the sense
    # in which the compliant normal law (contact.normal_model) drifts the disk and the
    # rectangle along +theta (docs/multibody.md).
    normal_force_ratio: float = 1.0
    # The multibody reference's force drive (simulation.multibody_drive: force,
    # docs/multibody.md) only. The mass the ERM's rotating force shakes [kg]: the ERM
    # (a 10 x 3.4 mm coin motor weighs 0.9-1.2 g), its PLA housing at the shaft's tip
    # beyond the bending plate (~1.5 g) and the TPU sleeve over it (~1 g); ours, 4 g.
    housing_mass_kg: float = 0.004
    # The housing's mount (the bending plate and sleeve) along the shaft direction and the
    # grasp axis [N/m]: soft, 31 Hz with the 4 g housing, well below the 150-300 Hz drive,
    # so that the housing moves as the free body whose momentum balance eqs. 3-4 presume
    # (within 5 % at 150 Hz) and adds no resonance of its own to the plate's gain that
    # eccentric_moment_kg_m already carries (estimate, ours; docs/multibody.md).
    mount_stiffness_n_m: float = 150.0
    # Its damping [N s/m]: a damping ratio of ~0.1 with the housing (estimate, ours).
    mount_damping_n_s_m: float = 0.15


@dc.dataclass
class SteeringParams:
    """The geared DC motor turning the VFM shaft under the firmware's position loop."""

    # The public VFM firmware's loop (docs/design.md, "Steering actuator"): PI on encoder
    # counts, output clipped to +-output_limit and mapped to PWM duty +-1.
    gear_ratio: float = 200.0
    encoder_lines_per_motor_rev: int = 14
    proportional_gain_per_count: float = 5.0
    integral_gain_per_count_s: float = 1.0
    output_limit: float = 360.0
    # Loop tick [s], ours (the firmware's loop runs free): far above its ~10 Hz bandwidth.
    control_period_s: float = 0.001
    # Output-shaft no-load speed [rad/s]: a 6 V micro metal gearmotor at 200:1, ~150 rpm.
    no_load_speed_rad_s: float = 15.7
    # Mechanical time constant, shaft reflected through the gearbox [s]: 10-30 ms is
    # typical of micro gearmotors.
    motor_time_constant_s: float = 0.020
    # PWM duty below which the gearmotor does not start (~5 % of its rated voltage): a dead
    # band of 0.05 * 360 / 5 = 3.6 counts, which the integral term works off.
    breakaway_duty: float = 0.05

    @property
    def counts_per_rev(self) -> float:
        """Encoder counts per output-shaft revolution (2800 with the defaults)."""
        return self.encoder_lines_per_motor_rev * self.gear_ratio


@dc.dataclass
class ContactParams:
    """The VFM contact: preload, friction and the finger's radius (eqs. 6-10)."""

    # Preload f_b [N]. Ours, a light grasp: the paper's FEM used 3 N, which would put eq. 9's
    # slip threshold above 250 Hz for every object.
    grip_force_n: float = 0.5
    # Dry polymer pairs (TPU sleeve on PLA, PVC, steel, glass): static friction 0.5-0.8,
    # kinetic 10-20 % lower (docs/design.md, "Contact law").
    static_friction: float = 0.6
    kinetic_friction: float = 0.5
    # Radius r_d of the vibrating finger [m], the lever arm of eq. 7's tilt couple: a 10 mm
    # ERM inside a PLA wall and a TPU sleeve, about 16 mm across.
    finger_radius_m: float = 0.008
    # Radius of the sleeve's contact patch [m], setting the torsional friction: a Hertz
    # estimate gives 0.6 mm, 2 mm allows for the sleeve flattening (docs/design.md, "Contact law").
    contact_patch_radius_m: float = 0.002
    # The normal load of the cycle law (vfm_drake/physics/normal_contact.py,
    # docs/multibody.md): "quasi_static" is eq. 6 clipped at zero; "compliant" resolves
    # the object's motion along the grasp axis on the pad's sleeve and the grip, with
    # flights and impacts. The fields below serve "compliant" only.
    normal_model: str = "quasi_static"
    # The sleeve's contact stiffness k_c [N/m]: Hertz's tangent stiffness 1.5 F / delta
    # of the 8 mm TPU-capped finger on a flat object at the static load F = 1.26 N (the
    # disk's f_b + M g), with TPU 95A's E = 26 MPa, nu = 0.45 (estimate, ours).
    pad_stiffness_n_m: float = 4.0e4
    # The sleeve's force law K delta^n, with k_c its tangent at the object's own rest load
    # f_b + M g: 1 linear (Drake's point contact), 1.5 Hertz (a sphere on a flat), 2 a
    # hydroelastic sphere (the multibody reference's). Ours, 1: the simplest, and the
    # multibody comparison shows what n changes (docs/multibody.md).
    pad_force_exponent: float = 1.0
    # Hunt-Crossley dissipation d of the sleeve [s/m]: f_c = k_c delta (1 + d delta').
    # From TPU's loss factor eta ~ 0.1 at 100-300 Hz (estimate): eta k_c / w = k_c d
    # delta_0 at 200 Hz and delta_0 = 1.26 N / k_c give d ~ 2.5 s/m; ours, 2.
    pad_dissipation_s_m: float = 2.0
    # The grip's stiffness k_g [N/m] behind the passive finger: the gripper's jaw and its
    # adaptive linkage, not the steel roller ball; order 1e3 N/m (estimate, ours). Its
    # bounce frequency with the 78 g disk, 18 Hz, is far below the vibration's: results
    # barely depend on it (docs/multibody.md).
    grip_stiffness_n_m: float = 1.0e3
    # The grip's damping c_g [N s/m]: a damping ratio of ~0.1 with the disk on k_g
    # (estimate, ours).
    grip_damping_n_s_m: float = 2.0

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
    # cycle-averaged resistance (docs/design.md, "Averaged model").
    fidelity: str = "cycle"
    # Step of the cycle model [s]: 16 kHz, 53 steps per 300 Hz cycle; the steering tick over
    # a power of two, so that the separate systems' updates coincide exactly, as fused does.
    cycle_time_step_s: float = 6.25e-5
    # Step of the averaged model [s], a whole multiple of the steering tick; a spinning
    # object's orbit drifts outward in proportion to it (0.2 mm/s at 1 ms).
    averaged_time_step_s: float = 1.0e-3
    # "multibody": the grasp in Drake's MultibodyPlant (vfm_drake/plants/
    # multibody_reference.py, docs/multibody.md), a reference for spot checks that runs
    # 0.05-0.2x real time; its SAP step [s] (the disk's drift there is within 5 % of its
    # value at 2.5e-5 s).
    multibody_time_step_s: float = 5.0e-5
    # The multibody pad's mesh: elements across the rest patch's radius (about 1 mm). The
    # drift barely changes from 1 to 3 while the cost triples (docs/multibody.md).
    multibody_patch_elements: float = 1.0
    # How the multibody pad is driven: "force", the ERM's rotating force on the housing
    # (erm.housing_mass_kg) on its compliant mount (erm.mount_*); "orbit", the pad moved
    # on the orbit (m l / M) of the object's mass M by stiff slides, the cycle law's
    # reading of eqs. 3-4 (docs/multibody.md compares the two).
    multibody_drive: str = "force"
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
    # The fused system's loop and the pose filter's arithmetic compiled by numba, or
    # interpreted (the reference, the same trajectory 20-60x slower): physics/jit.py.
    kernels: str = "compiled"


@dc.dataclass
class MarkerParams:
    """The ArUco marker printed on the object's top face (vfm_drake/perception/marker.py)."""

    # cv2.aruco dictionary: 4x4 has the largest modules for a marker's size, which counts
    # at the camera's 0.7 mm per pixel; 50 ids are plenty for one object.
    dictionary: str = "DICT_4X4_50"
    # The only id the estimator accepts: any other marker in view is ignored.
    id: int = 0
    # Side of the black square [m]; 0 = the largest up to 40 mm whose white-bordered label
    # fits on the object's face (13 mm on the 20 mm ruler). The paper gives no size.
    size_m: float = 0.0
    # Centre of the marker in the object's body frame B [m] (B's origin is the COM) and its
    # rotation about B's z [deg]: the marker-to-COM offset the estimator undoes.
    offset_m: list[float] = dc.field(default_factory=lambda: [0.0, 0.0])
    yaw_deg: float = 0.0


@dc.dataclass
class ImageDegradationParams:
    """What makes the rendered image as poor as a real one (docs/design.md, "Perception"):
    with the defaults the estimator's mean error is about half the paper's 1.5 mm and 1
    degree (`vfm-drake perception-check` measures it)."""

    # Effective resolution as a fraction of the image size, in (0, 1] (a binned or upscaled
    # webcam readout): 0.4 is near the poorest that still finds the 40 mm marker in 99 %.
    resolution_scale: float = 0.4
    # Gaussian blur sigma [px]: defocus and the 60 Hz exposure's motion smear.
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
    on the COM's x and y in O and on psi, per frame, matching the rendered mode's measured
    error with the default degradation (docs/design.md, "Perception")."""

    # 500 rendered frames of the disk (`vfm-drake perception-check --frames 500`): mean
    # COM error 0.70 mm = sigma sqrt(pi / 2), orientation RMS 0.47 degree.
    position_sigma_m: float = 0.00056
    orientation_sigma_deg: float = 0.47


@dc.dataclass
class CameraParams:
    """The overhead camera and the pose estimator (docs/design.md, "Perception")."""

    # "pose_noise": no rendering, the true pose plus noise (fast, for campaigns); "rendered":
    # RgbdSensor images through ArucoPoseEstimator (about 20 ms a frame).
    mode: str = "pose_noise"
    # How the rendered mode draws a frame: "vtk", RenderEngineVtk each frame (25 ms at
    # 640x480 in software OpenGL); "sprite", the same engine's background and object
    # rendered once and the object warped by its plane's homography each frame (1.4 ms;
    # systems/sprite_renderer.py), so the SIL keeps the camera's rate.
    renderer: str = "sprite"
    # The paper's camera tracks at 60 Hz (section III).
    frame_rate_hz: float = 60.0
    # Image size [px] and vertical field of view [deg]: a 640x480 USB camera at 60 Hz with
    # a typical 45 degree lens. The paper gives neither.
    width_px: int = 640
    height_px: int = 480
    vertical_fov_deg: float = 45.0
    # Position of the camera in O [m], looking straight down O's -z: 0.40 m above the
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
    # Probability that a frame is lost (dropped by the driver, blurred beyond detection):
    # the estimate then holds and measurement_valid is 0. Ours: 0.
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
    # The ranges vfm-drake robustness draws from (config/uncertainty.py).
    uncertainty: UncertaintyParams = dc.field(default_factory=UncertaintyParams)
