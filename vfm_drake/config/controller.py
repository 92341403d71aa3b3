"""The controller's parameters: Algorithm 1 of the paper, the position law of eq. 14 and
our additions, with every default and its source (docs/design.md, "Scenario parameters")."""

# No "from __future__ import annotations" here: yaml_load_typed reads the real types.
import dataclasses as dc
import math
import typing

from vfm_drake.config.checks import check_range, positive, require
from vfm_drake.config.ranges import CYCLIC_RADIUS_M

TRANSLATION_MODES = ("duty", "constant")


@dc.dataclass
class ControllerParams:
    """Algorithm 1 of the paper, the position law of eq. 14 (section II-C) and our
    additions (docs/design.md, "Algorithm 1", "Controller additions" and "Scenario
    parameters"). Grouped by concern; the YAML keys are the field names under
    ``controller:``."""

    # -- Algorithm 1 as printed --------------------------------------------------------
    # The supervisor's update period [s]: the paper's camera tracks at 60 Hz.
    period_s: float = 1.0 / 60.0
    # Tolerances eps_r [m] and eps_psi [rad] (paper, section III-B: 1 mm and 1 degree).
    position_tolerance_m: float = 0.001
    orientation_tolerance_rad: float = math.radians(1.0)
    # Rotation (lines 6-11): omega_o [Hz] (paper: 168 Hz), the cyclic radius r_c [m]
    # reached before the kick, the kick angle theta_dt [rad] (paper: pi/6 to pi/4; the
    # middle, 5 pi/24) and its duration Delta_t [s] (paper: 0.1 s). r_c "auto" is the
    # middle of the band where the drift under theta = pi is outward, for the object at
    # omega_o (config/cyclic_radius.py; the disk at 168 Hz: 11.41 mm); a number [m] is
    # used as given (the paper's example circle is 7.75 mm, inside the disk's inward
    # band: the circle falls into O).
    rotation_frequency_hz: float = 168.0
    cyclic_radius_m: typing.Union[str, float] = "auto"
    kick_angle_rad: float = 5.0 * math.pi / 24.0
    kick_duration_s: float = 0.1
    # From the kick on the shaft is aimed by psi_hat plus the COM's bearing in the body,
    # averaged over this long [s] (control/circle.py): 60 frames cut the bearing's noise
    # (2.9 deg a frame at 11 mm) below half a degree.
    body_bearing_window_s: float = 1.0
    # The paper always kicks the same way. With kick_short_way the kick's sign is chosen
    # so that the object turns the short way to psi_g; kick_spin_sign is the sign of the
    # spin a positive kick gives (+1 in this model: the shaft's slew to +theta_dt and on to
    # pi drags the object counter-clockwise through the patch).
    kick_short_way: bool = True
    kick_spin_sign: float = 1.0
    # Translation (lines 2-5, 12-22): "duty" is the pulsed drive Omega(t) (paper: 50 %
    # duty); "constant" the paper's comparison at a constant 240 Hz. The pulse period is
    # ours (the paper gives none): 0.1 s.
    translation: str = "duty"
    translation_frequency_hz: float = 240.0
    duty_cycle: float = 0.5
    pulse_period_s: float = 0.1
    # -- Steering (aiming.py, steering_frame.py; the pose from estimation/pose_filter.py) -
    # Within this distance [m] of the target the shaft is held: four standard deviations
    # of the default pose noise (0.5 mm).
    steering_hold_radius_m: float = 0.002
    # The shaft's command is sampled this often [s]: the firmware's command period (the
    # hardware station's command_period_s), so that an aim from the pose filter's
    # prediction (the rotation's psi) moves the shaft between camera frames.
    steering_period_s: float = 0.01
    # The shaft command leads the measured shaft by at most this [rad]: the firmware's PI
    # saturates at 9.3 deg of error, and at full speed (15.7 rad/s) the shaft turns 9 deg
    # in one 10 ms command period.
    steering_max_lead_rad: float = math.radians(20.0)
    # A running translation whose direction has swung further than this [rad] from the
    # measured shaft starts again through a pause.
    max_running_slew_rad: float = math.radians(90.0)
    # A running translation whose object spins faster than this [rad/s] starts again
    # through a pause (aiming.runaway_spin): six times the settle rate; a translation
    # turns the object only by its aims' drag.
    max_running_spin_rad_s: float = math.radians(30.0)
    # -- Pauses between phases (pause.py) ----------------------------------------------
    # Each rest lasts at least phase_pause_s [s] and until psidot_hat, the pose filter's,
    # is below settle_rate_rad_s (5 deg/s; the filter's psidot noise is 1.2 deg/s with the
    # default pose noise, and it is unknown while above half the settle rate), at most
    # max_settle_s [s]; at most max_aims_per_pause aims of the shaft per pause.
    phase_pause_s: float = 0.2
    settle_rate_rad_s: float = math.radians(5.0)
    max_settle_s: float = 2.0
    max_aims_per_pause: int = 4
    # -- Stopping the rotation (rotation_stop.py) --------------------------------------
    # The coast deceleration beta [rad/s^2] the first stop predicts with (then learnt from
    # each coast): near the 100 mm disk's mu_k F_0 rho / I_O (2.2 rad/s^2 in this model;
    # the rectangle's 14), the slowest of the catalogue to stop; up to
    # max_rotations rotations in all; the way out to r_c gives up after
    # max_circle_initiation_s [s] (the disk needs about 2 s).
    coast_deceleration_rad_s2: float = 3.0
    max_rotations: int = 4
    max_circle_initiation_s: float = 10.0
    # ROTATE stops as stalled once psidot_hat is within settle_rate_rad_s this long [s]
    # after it began: the kick's slew to theta = pi takes 0.16 s at the shaft's full speed.
    rotation_stall_s: float = 0.5
    # -- Fine alignment (fine_alignment.py; False = Algorithm 1 as printed) -------------
    # The rotation need only bring psi within alignment_range_rad of psi_g; then strokes of
    # the shaft (each at most alignment_stroke_rad, turned at alignment_rate_rad_s: the
    # disk sticks to the patch below about 1 rad/s) finish it, up to max_alignment_strokes:
    # after max_rotations ALIGN may start up to half a turn off (where no circle holds the
    # rotation is a transient), which takes 18 strokes where a stroke turns the object by
    # half of it (the card), then 3 to finish (each leaves half: 10 -> 1.2 deg) and one for
    # an aim's drag (docs/design.md, "Controller additions").
    fine_alignment: bool = True
    alignment_range_rad: float = math.radians(20.0)
    alignment_stroke_rad: float = math.radians(20.0)
    alignment_rate_rad_s: float = 0.3
    max_alignment_strokes: int = 22
    # -- Failures ----------------------------------------------------------------------
    # A trial fails (motor off, reason reported) after timeout_s [s], or when the marker
    # has been lost for longer than max_estimate_loss_s [s].
    timeout_s: float = 120.0
    max_estimate_loss_s: float = 1.0


_POSITIVE = ("period_s", "position_tolerance_m", "orientation_tolerance_rad",
             "rotation_frequency_hz", "kick_duration_s",
             "translation_frequency_hz", "pulse_period_s", "timeout_s", "phase_pause_s",
             "steering_hold_radius_m", "steering_max_lead_rad",
             "body_bearing_window_s", "steering_period_s", "max_running_spin_rad_s",
             "max_running_slew_rad", "settle_rate_rad_s", "max_settle_s",
             "coast_deceleration_rad_s2", "alignment_range_rad", "alignment_stroke_rad",
             "alignment_rate_rad_s", "max_estimate_loss_s", "max_circle_initiation_s",
             "rotation_stall_s")
_COUNTS = ("max_rotations", "max_alignment_strokes", "max_aims_per_pause")
_FLAGS = ("kick_short_way", "fine_alignment")


def validate_controller(ctrl: ControllerParams) -> None:
    """Checks every controller field's range; raises InputError naming the first bad field."""
    for name in _POSITIVE:
        positive(getattr(ctrl, name), f"controller.{name}")
    for name in _COUNTS:
        value = getattr(ctrl, name)
        require(isinstance(value, int) and not isinstance(value, bool) and value > 0,
                f"controller.{name}", "a whole number > 0", value)
    for name in _FLAGS:
        require(isinstance(getattr(ctrl, name), bool), f"controller.{name}", "true or false",
                getattr(ctrl, name))
    if isinstance(ctrl.cyclic_radius_m, str):
        require(ctrl.cyclic_radius_m == "auto", "controller.cyclic_radius_m",
                "auto or a radius in m", ctrl.cyclic_radius_m)
    else:
        check_range(ctrl.cyclic_radius_m, "controller.cyclic_radius_m", CYCLIC_RADIUS_M)
    require(math.isfinite(ctrl.kick_angle_rad) and 0 < abs(ctrl.kick_angle_rad) < math.pi,
             "controller.kick_angle_rad", "in (0, pi) in magnitude", ctrl.kick_angle_rad)
    require(ctrl.kick_spin_sign in (1.0, -1.0), "controller.kick_spin_sign", "+1 or -1",
             ctrl.kick_spin_sign)
    require(ctrl.translation in TRANSLATION_MODES, "controller.translation",
             " or ".join(TRANSLATION_MODES), ctrl.translation)
    require(math.isfinite(ctrl.duty_cycle) and 0 < ctrl.duty_cycle <= 1,
             "controller.duty_cycle", "in (0, 1]", ctrl.duty_cycle)
