"""The controller's parameters: Algorithm 1 of the paper, the position law of eq. 14 and
our additions, with every default and its source."""

# No "from __future__ import annotations" here: yaml_load_typed reads the real types.
import dataclasses as dc
import math

from vfm_drake.config.checks import positive, require

TRANSLATION_MODES = ("duty", "constant")


@dc.dataclass
class ControllerParams:
    """Algorithm 1 of the paper and the position law of eq. 14 (section II-C)."""

    # The supervisor's update period [s]: the paper's camera tracks at 60 Hz.
    period_s: float = 1.0 / 60.0
    # Tolerances eps_r [m] and eps_psi [rad] (paper, section III-B: 1 mm and 1 degree).
    # In the translations the shaft also re-aims only when its line from the COM would miss
    # the target by more than eps_r (Algorithm1Supervisor's steering deadband).
    position_tolerance_m: float = 0.001
    orientation_tolerance_rad: float = math.radians(1.0)
    # Rotation (lines 6-11): the rotation frequency omega_o [Hz] (paper: 168 Hz), the
    # cyclic radius r_c [m] reached before the kick (the paper's example circle: 7.75 mm),
    # the kick angle theta_dt [rad] (paper: pi/6 to pi/4; we take the middle, 5 pi/24)
    # and its duration Delta_t [s] (paper: 0.1 s).
    rotation_frequency_hz: float = 168.0
    cyclic_radius_m: float = 0.00775
    kick_angle_rad: float = 5.0 * math.pi / 24.0
    kick_duration_s: float = 0.1
    # The paper always kicks the same way. With short_way the kick's sign is chosen so the
    # object turns the short way to psi_g; kick_spin_sign is the sign of the object's spin
    # that a positive kick gives (+1 in this model: the shaft's slew to +theta_dt and on to
    # pi drags the object counter-clockwise through the patch).
    kick_short_way: bool = True
    kick_spin_sign: float = 1.0
    # Translation (lines 2-5, 12-22): "duty" is the pulsed drive Omega(t) (paper: 50 %
    # duty); "constant" the paper's comparison at a constant 240 Hz. The pulses run at the
    # same 240 Hz; their period is ours (the paper gives none): 0.1 s, so that each 50 ms
    # pulse brings the ERM to 92 % speed (20 ms lag) and each pause sticks the contact.
    translation: str = "duty"
    translation_frequency_hz: float = 240.0
    duty_cycle: float = 0.5
    pulse_period_s: float = 0.1
    # Within this distance [m] of O (or of the goal, when steering to it) the supervisor
    # holds the shaft rather than follow a direction that is mostly the estimate's noise
    # there: four standard deviations of the default pose noise (0.5 mm).
    steering_hold_radius_m: float = 0.002
    # Eq. 14 steers from the mean COM position of this long [s] of estimates (12 frames:
    # the pose noise's 0.56 mm per axis falls to 0.16 mm), so that the direction to a
    # target a few mm away is not the noise's (PositionController).
    position_filter_window_s: float = 0.2
    # SteeringFrame's command leads the measured shaft by at most this [rad]: the
    # firmware's PI saturates at 9.3 deg of error, and at full speed (15.7 rad/s) the shaft
    # turns 9 deg in one 10 ms command period (the hardware station's 100 Hz), so 20 deg
    # keeps it at full speed, while a command further ahead would only wind up the
    # firmware's integral term (see SteeringFrame).
    steering_max_lead_rad: float = math.radians(20.0)
    # A translation whose direction has swung further than this [rad] from the shaft (the
    # object passed its target) pauses and re-aims with the motor off: with the motor on
    # such a slew can start a runaway, the spin it drags in carrying the object round O
    # while the shaft chases phi (the rectangle flew off in 6 of 100 constant-drive
    # Table I trials without this, 3 with it). Not lower: far from O the re-aim's own
    # drag turns the object about O and swings the direction again (a 45 deg slew turns
    # the rectangle by 8 deg, examples/shaft_slew_drag.py), and at 30 deg such re-aims
    # followed each other with the motor off.
    max_running_slew_rad: float = math.radians(90.0)
    # Between two phases the motor is off (Algorithm 1's "omega <- 0"): the object rests
    # at least phase_pause_s [s], the shaft turns to the next phase's direction, and the
    # object rests at least phase_pause_s again (the shaft's slews take about 0.1-0.2 s:
    # 15.7 rad/s, 20 ms lag). Each rest also lasts until the object has stopped turning:
    # psidot_hat [rad/s], the slope of psi_hat over rate_window_s [s], below
    # settle_rate_rad_s (5 deg/s; the slope's noise is about 2.4 deg/s with the default
    # 0.47 deg pose noise), for at most max_settle_s [s].
    phase_pause_s: float = 0.2
    rate_window_s: float = 0.2
    settle_rate_rad_s: float = math.radians(5.0)
    max_settle_s: float = 2.0
    # A translation's shaft is aimed again after the rest if its aim's slew has dragged
    # the object round O so far that the shaft's line misses the target by more than
    # eps_r; at most this many aims per pause.
    max_aims_per_pause: int = 4
    # Stopping the rotation (Algorithm1Supervisor): a spinning object coasts with the
    # motor off, braked only by the patch's torsional friction. The rotation stops early
    # by the coast psidot^2 / (2 beta). beta [rad/s^2] starts here and is learnt from each
    # coast; the default is this model's 100 mm disk, mu_k F_0 rho / I_O = 2.9 rad/s^2,
    # the slowest of the catalogue to stop (the rectangle: 14 rad/s^2), so that the first
    # stop is early rather than late. If the object settles outside the rotation's
    # tolerance (eps_psi, or alignment_range_rad with fine alignment) it is rotated
    # again, up to max_rotations rotations in all.
    coast_deceleration_rad_s2: float = 3.0
    max_rotations: int = 4
    # The way out to r_c (INITIATE_CIRCLE) gives up after this long [s]: omega_o cannot
    # take the object so far out (the phone: its slip threshold is 204 Hz at r_c). The
    # disk needs about 2 s. No rotation is tried again; the fine alignment turns it.
    max_circle_initiation_s: float = 10.0
    # Fine alignment (ours, phase ALIGN; False = Algorithm 1 as printed). Once at O the
    # rotation needs only bring psi within alignment_range_rad of psi_g; then, with the
    # motor off and the shaft pointing at the goal, strokes of the shaft finish it: the
    # shaft turns by the error (at most alignment_stroke_rad) at alignment_rate_rad_s,
    # slowly enough that the object sticks to the patch and turns with it (the disk needs
    # below about 1 rad/s), then slews straight back, the patch slipping, so that the
    # object keeps most of the turn (disk 94 %, rectangle 76 %:
    # examples/shaft_slew_drag.py). Up to max_alignment_strokes strokes.
    fine_alignment: bool = True
    alignment_range_rad: float = math.radians(20.0)
    alignment_stroke_rad: float = math.radians(20.0)
    alignment_rate_rad_s: float = 0.3
    max_alignment_strokes: int = 12
    # A trial fails (motor off, reason reported) after this long [s], or when the marker
    # has been lost for longer than max_estimate_loss_s [s].
    timeout_s: float = 120.0
    max_estimate_loss_s: float = 1.0


def validate_controller(ctrl: ControllerParams) -> None:
    """Checks every controller field's range; raises InputError naming the first bad field."""
    for name in ("period_s", "position_tolerance_m", "orientation_tolerance_rad",
                 "rotation_frequency_hz", "cyclic_radius_m", "kick_duration_s",
                 "translation_frequency_hz", "pulse_period_s", "timeout_s", "phase_pause_s",
                 "steering_hold_radius_m", "steering_max_lead_rad",
                 "position_filter_window_s", "max_running_slew_rad",
                 "rate_window_s", "settle_rate_rad_s", "max_settle_s",
                 "coast_deceleration_rad_s2", "max_rotations", "alignment_range_rad",
                 "alignment_stroke_rad", "alignment_rate_rad_s", "max_alignment_strokes",
                 "max_estimate_loss_s", "max_aims_per_pause", "max_circle_initiation_s"):
        positive(getattr(ctrl, name), f"controller.{name}")
    require(math.isfinite(ctrl.kick_angle_rad) and 0 < abs(ctrl.kick_angle_rad) < math.pi,
             "controller.kick_angle_rad", "in (0, pi) in magnitude", ctrl.kick_angle_rad)
    require(ctrl.kick_spin_sign in (1.0, -1.0), "controller.kick_spin_sign", "+1 or -1",
             ctrl.kick_spin_sign)
    require(ctrl.translation in TRANSLATION_MODES, "controller.translation",
             " or ".join(TRANSLATION_MODES), ctrl.translation)
    require(math.isfinite(ctrl.duty_cycle) and 0 < ctrl.duty_cycle <= 1,
             "controller.duty_cycle", "in (0, 1]", ctrl.duty_cycle)
