"""The controller's parameters as the compiled supervisor's kernels take them
(supervisor_kernel.py): a NamedTuple of the ControllerParams fields its decisions read,
under the same names and types, so that the decision modules' functions (pause, aiming,
rotation_stop, circle, fine_alignment, slew_drag), written for a ControllerParams, read
either (numba compiles a NamedTuple, not a dataclass)."""

from __future__ import annotations

import typing


class SupervisorKernelParams(typing.NamedTuple):
    """ControllerParams' fields of the same names (config/controller.py: units there), and
    ``translation_duty``: the translations' duty cycle (``duty_cycle`` with the pulsed
    ``translation: duty``, else 1: continuous)."""

    period_s: float
    position_tolerance_m: float
    orientation_tolerance_rad: float
    rotation_frequency_hz: float
    cyclic_radius_m: float
    kick_angle_rad: float
    kick_duration_s: float
    body_bearing_window_s: float
    kick_short_way: bool
    kick_spin_sign: float
    translation_frequency_hz: float
    pulse_period_s: float
    steering_hold_radius_m: float
    max_running_slew_rad: float
    max_running_spin_rad_s: float
    phase_pause_s: float
    settle_rate_rad_s: float
    max_settle_s: float
    max_aims_per_pause: int
    max_rotations: int
    max_circle_initiation_s: float
    rotation_stall_s: float
    fine_alignment: bool
    alignment_range_rad: float
    alignment_stroke_rad: float
    alignment_rate_rad_s: float
    max_alignment_strokes: int
    timeout_s: float
    max_estimate_loss_s: float
    translation_duty: float


def supervisor_kernel_params(params) -> SupervisorKernelParams:
    """``params`` (a ControllerParams, its cyclic radius resolved to a number) for the
    kernels, each field converted to its annotated type (numba compiles for the types)."""
    values = {name: kind(getattr(params, name))
              for name, kind in typing.get_type_hints(SupervisorKernelParams).items()
              if name != "translation_duty"}
    duty = params.duty_cycle if params.translation == "duty" else 1.0
    return SupervisorKernelParams(**values, translation_duty=float(duty))
