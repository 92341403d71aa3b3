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
from typing import Optional
import math
from importlib import resources

from pydrake.common.yaml import yaml_load_typed

from vfm_drake.errors import InputError

FIDELITIES = ("cycle", "averaged")
AVERAGED_RESISTANCES = ("calibrated", "none")


@dc.dataclass
class ObjectParams:
    """The grasped object: a catalogue entry (vfm_drake/objects.py: disk, rectangle, card,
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


@dc.dataclass
class Scenario:
    """Everything a simulation run needs; see the dataclasses above for units."""

    object: ObjectParams = dc.field(default_factory=ObjectParams)
    erm: ErmParams = dc.field(default_factory=ErmParams)
    steering: SteeringParams = dc.field(default_factory=SteeringParams)
    contact: ContactParams = dc.field(default_factory=ContactParams)
    initial_state: InitialState = dc.field(default_factory=InitialState)
    simulation: SimulationParams = dc.field(default_factory=SimulationParams)


def _require(condition: bool, field: str, allowed: str, value) -> None:
    if not condition:
        raise InputError(f"{field} = {value!r} is not allowed: must be {allowed}")


def _positive(value, field):
    _require(isinstance(value, (int, float)) and math.isfinite(value) and value > 0,
             field, "a finite number > 0", value)


def _finite(value, field):
    _require(isinstance(value, (int, float)) and math.isfinite(value), field,
             "a finite number", value)


def validate_scenario(scenario: Scenario) -> Scenario:
    """Checks every field's range; raises InputError naming the first bad field."""
    from vfm_drake.objects import OBJECT_CATALOGUE, thin_object_from_params

    obj = scenario.object
    if obj.outline_m:
        _positive(obj.thickness_m, "object.thickness_m")
        _positive(obj.mass_kg, "object.mass_kg")
        try:
            thin_object_from_params(obj)
        except ValueError as e:
            raise InputError(f"object.outline_m is not allowed: {e}") from None
    else:
        _require(obj.name in OBJECT_CATALOGUE, "object.name",
                 "one of " + ", ".join(OBJECT_CATALOGUE) + " (or give object.outline_m)",
                 obj.name)
    erm = scenario.erm
    _positive(erm.eccentric_moment_kg_m, "erm.eccentric_moment_kg_m")
    _positive(erm.spin_up_time_constant_s, "erm.spin_up_time_constant_s")
    _positive(erm.spin_down_time_constant_s, "erm.spin_down_time_constant_s")
    _require(math.isfinite(erm.normal_force_ratio) and 0 <= erm.normal_force_ratio <= 1,
             "erm.normal_force_ratio", "in [0, 1]", erm.normal_force_ratio)
    st = scenario.steering
    for name in ("gear_ratio", "proportional_gain_per_count", "output_limit", "control_period_s",
                 "no_load_speed_rad_s", "motor_time_constant_s"):
        _positive(getattr(st, name), f"steering.{name}")
    _require(math.isfinite(st.breakaway_duty) and 0 <= st.breakaway_duty < 1,
             "steering.breakaway_duty", "in [0, 1)", st.breakaway_duty)
    _require(st.encoder_lines_per_motor_rev >= 1, "steering.encoder_lines_per_motor_rev",
             "an integer >= 1", st.encoder_lines_per_motor_rev)
    _require(math.isfinite(st.integral_gain_per_count_s) and st.integral_gain_per_count_s >= 0,
             "steering.integral_gain_per_count_s", "a finite number >= 0",
             st.integral_gain_per_count_s)
    c = scenario.contact
    _require(math.isfinite(c.grip_force_n) and c.grip_force_n >= 0, "contact.grip_force_n",
             "a finite number >= 0", c.grip_force_n)
    _positive(c.static_friction, "contact.static_friction")
    _positive(c.kinetic_friction, "contact.kinetic_friction")
    _require(c.kinetic_friction <= c.static_friction, "contact.kinetic_friction",
             f"<= contact.static_friction ({c.static_friction})", c.kinetic_friction)
    _positive(c.finger_radius_m, "contact.finger_radius_m")
    _positive(c.contact_patch_radius_m, "contact.contact_patch_radius_m")
    for f in dc.fields(InitialState):
        _finite(getattr(scenario.initial_state, f.name), f"initial_state.{f.name}")
    _require(scenario.initial_state.r_m >= 0, "initial_state.r_m", ">= 0",
             scenario.initial_state.r_m)
    sim = scenario.simulation
    _require(sim.fidelity in FIDELITIES, "simulation.fidelity", " or ".join(FIDELITIES),
             sim.fidelity)
    _require(sim.averaged_resistance in AVERAGED_RESISTANCES, "simulation.averaged_resistance",
             " or ".join(AVERAGED_RESISTANCES), sim.averaged_resistance)
    _positive(sim.cycle_time_step_s, "simulation.cycle_time_step_s")
    _require(sim.cycle_time_step_s <= 2e-4, "simulation.cycle_time_step_s",
             "<= 2e-4 s (at least 16 steps per 300 Hz cycle)", sim.cycle_time_step_s)
    _positive(sim.averaged_time_step_s, "simulation.averaged_time_step_s")
    _positive(sim.fused_block_period_s, "simulation.fused_block_period_s")
    for name, step in (("steering.control_period_s", st.control_period_s),
                       ("simulation.averaged_time_step_s", sim.averaged_time_step_s),
                       ("simulation.cycle_time_step_s", sim.cycle_time_step_s)):
        ratio = sim.fused_block_period_s / step
        _require(abs(ratio - round(ratio)) < 1e-9 and round(ratio) >= 1,
                 "simulation.fused_block_period_s",
                 f"a whole multiple of {name} ({step} s)", sim.fused_block_period_s)
    ratio = st.control_period_s / sim.cycle_time_step_s
    _require(abs(ratio - round(ratio)) < 1e-9, "simulation.cycle_time_step_s",
             f"a whole divisor of steering.control_period_s ({st.control_period_s} s)",
             sim.cycle_time_step_s)
    ratio = sim.averaged_time_step_s / st.control_period_s
    _require(abs(ratio - round(ratio)) < 1e-9 and round(ratio) >= 1,
             "simulation.averaged_time_step_s",
             f"a whole multiple of steering.control_period_s ({st.control_period_s} s)",
             sim.averaged_time_step_s)
    return scenario


DEFAULT_SCENARIO_RESOURCE = "default_scenario.yaml"


def load_scenario(filename: Optional[str] = None) -> Scenario:
    """Loads the shipped default scenario, then the user's YAML file over it (if given).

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
