"""The scenario's ``uncertainty`` section: the ranges [low, high] from which ``vfm-drake
robustness`` draws each trial's physics, uniformly (latency_frames: a whole number of
frames, each equally likely). The defaults' sources are beside each field and in
docs/robustness.md; the other commands ignore the section.

UNCERTAIN is the table of what each range sets: the scenario field it draws (or, for
``kinetic_friction_ratio`` and ``camera_noise_scale``, scales) and the range the drawn value
must lie in.
"""

# No "from __future__ import annotations" here: yaml_load_typed reads the real types.
import dataclasses as dc

from vfm_drake.config.checks import Range, require
from vfm_drake.config.ranges import SCENARIO_RANGES


@dc.dataclass
class UncertaintyParams:
    """Uniform ranges [low, high] of the uncertain physics, SI units."""

    # The sleeve's contact patch [m]: "0" (the scenario's smallest patch, 10 um: a point
    # contact, no torsional friction) to 2 mm (a Hertz estimate gives 0.6 mm, 2 mm allows
    # for the sleeve flattening; the default is 2 mm).
    contact_patch_radius_m: list[float] = dc.field(default_factory=lambda: [1e-5, 0.002])
    # Static friction of dry polymer pairs (TPU sleeve on PLA, PVC, steel, glass): 0.5-0.8.
    static_friction: list[float] = dc.field(default_factory=lambda: [0.5, 0.8])
    # mu_k / mu_s: kinetic friction 10-20 % below static for those pairs; ours, 0-30 %.
    kinetic_friction_ratio: list[float] = dc.field(default_factory=lambda: [0.7, 1.0])
    # The grasp's preload f_b [N]: the paper says it "can be only coarsely modified"; ours,
    # half to one and a half times the default 0.5 N.
    grip_force_n: list[float] = dc.field(default_factory=lambda: [0.25, 0.75])
    # m l at the contact [kg m]: the default 1.2e-6 is a coin ERM's 5e-7 (datasheets vary by
    # about 20 %) times a guessed plate gain of 2.4; ours, a third either way.
    eccentric_moment_kg_m: list[float] = dc.field(default_factory=lambda: [0.8e-6, 1.6e-6])
    # The pose_noise sigmas as a multiple of those measured on rendered frames
    # (perception-check: 0.56 mm, 0.47 deg); ours, half to twice: a real camera, its
    # lighting and its calibration are not the renderer's.
    camera_noise_scale: list[float] = dc.field(default_factory=lambda: [0.5, 2.0])
    # Whole frames of latency: USB webcams deliver a frame 1-3 frame periods (17-50 ms at
    # 60 Hz) after its exposure; ours from 0.
    latency_frames: list[int] = dc.field(default_factory=lambda: [0, 3])
    # Probability that a frame is lost: ours, up to one in five (a busy USB bus, motion
    # blur beyond detection).
    dropout_probability: list[float] = dc.field(default_factory=lambda: [0.0, 0.2])


# uncertainty field -> (the scenario field it sets, or None when it scales one; the range
# of its values).
UNCERTAIN = {
    "contact_patch_radius_m": ("contact.contact_patch_radius_m",
                               SCENARIO_RANGES["contact.contact_patch_radius_m"]),
    "static_friction": ("contact.static_friction", SCENARIO_RANGES["contact.static_friction"]),
    "kinetic_friction_ratio": (None, Range(0.0, 1.0, low_open=True, note="(mu_k <= mu_s)")),
    "grip_force_n": ("contact.grip_force_n", SCENARIO_RANGES["contact.grip_force_n"]),
    "eccentric_moment_kg_m": ("erm.eccentric_moment_kg_m",
                              SCENARIO_RANGES["erm.eccentric_moment_kg_m"]),
    "camera_noise_scale": (None, Range(0.0, 100.0)),
    "latency_frames": ("camera.latency_frames", SCENARIO_RANGES["camera.latency_frames"]),
    "dropout_probability": ("camera.dropout_probability",
                            SCENARIO_RANGES["camera.dropout_probability"]),
}


def validate_uncertainty(uncertainty: UncertaintyParams) -> None:
    """Each range is [low, high] with low <= high, both in the range of what it sets;
    InputError naming the first bad one."""
    for name, (_, allowed) in UNCERTAIN.items():
        value = getattr(uncertainty, name)
        field = f"uncertainty.{name}"
        require(isinstance(value, list) and len(value) == 2
                and all(allowed.contains(v) for v in value), field,
                f"[low, high], each {allowed.describe()}", value)
        require(value[0] <= value[1], field,
                "[low, high] with low <= high", value)
