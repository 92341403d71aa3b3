"""Algorithm1Supervisor's decisions on its state vector, for numba to compile
(``simulation.kernels: compiled``): the update, the aim and the steering sampler of
supervisor.py and supervisor_steering.py, which stay the reference (``kernels: python``)
and document what each step decides and why. Each function here is the method of the
same name there, the same operations on the same values in the same order, the state
record's fields read and written as slots of the vector (supervisor_slots.py), so the two
give the same trajectories bit for bit (tests/test_supervisor_kernel.py).

The entry points take the state vector ``s`` (SIZE floats), the estimate's ``source``: the
PoseFilter's state, predicted here by pose_filter_kernels.estimate under the motor command
of ``s`` (``from_filter``), or the 7 estimate values themselves; ``p``, a
SupervisorKernelParams; ``filter_params``, the filter's kernel parameters; and
``scratch`` (SCRATCH floats: the last state returned, the estimate, the command). Frame O;
angles [rad], times [s], distances [m].
"""

from __future__ import annotations

import math

from vfm_drake.control import aiming, circle, pause, readings, rotation_stop, supervisor_ports
from vfm_drake.control import supervisor_slots as slot
from vfm_drake.control.fine_alignment import forward_offset
from vfm_drake.control.phases import Failure, Phase
from vfm_drake.control.slew_drag import RESOLUTION, re_aim_diverges
from vfm_drake.control.steering_frame import nearest_branch
from vfm_drake.control.supervisor_ports import COPIED_OUTPUTS
from vfm_drake.estimation.pose_filter_kernels import estimate
from vfm_drake.physics.jit import constants_from, hypot, jitable

(_MOVE_TO_COM, _INITIATE_CIRCLE, _KICK, _ROTATE, _RETURN_TO_COM, _ALIGN, _MOVE_TO_GOAL, _DONE,
 _FAILED) = (float(phase) for phase in Phase)
_TIMEOUT, _ESTIMATE_LOST = float(Failure.TIMEOUT), float(Failure.ESTIMATE_LOST)
_NO_PHASE = -1.0  # _exit's "stay"
_FORWARD = float(slot.Stroke.FORWARD)
# The output groups (COPIED_OUTPUTS' order): their first slot and size.
constants_from(supervisor_ports)
OUTPUT_GROUPS = tuple((slot.LAYOUT.index(field), size) for _, field, size in COPIED_OUTPUTS)
_ESTIMATE, _COMMAND = slot.SIZE, slot.SIZE + 7  # scratch's parts after the last state
SCRATCH = slot.SIZE + 10


@jitable
def _same(a: float, b: float) -> bool:
    """Whether ``a`` and ``b`` are the same float: equal with the same sign, or both nan
    (their payloads aside)."""
    if a != a or b != b:
        return a != a and b != b
    return a == b and math.copysign(1.0, a) == math.copysign(1.0, b)


@jitable
def _translation(phase: float) -> bool:
    return phase == _MOVE_TO_COM or phase == _RETURN_TO_COM or phase == _MOVE_TO_GOAL


@jitable
def _stopped(phase: float) -> bool:
    return phase == _DONE or phase == _FAILED


@jitable
def _estimate(s, source, from_filter: bool, t: float, filter_params, scratch):
    """The estimate's 7 values at ``t`` into scratch (SupervisorInputs._estimate)."""
    out = scratch[_ESTIMATE:_ESTIMATE + 7]
    if from_filter:
        command = scratch[_COMMAND:_COMMAND + 3]
        command[0], command[1], command[2] = s[slot.FREQUENCY], s[slot.DUTY], s[slot.PULSE_PERIOD]
        estimate(source, t, command, True, filter_params, out)
    else:
        for k in range(7):
            out[k] = source[k]
    return out


@jitable
def _read(s, source, from_filter: bool, t: float, shaft: float, filter_params, scratch):
    """SupervisorInputs.read."""
    e = _estimate(s, source, from_filter, t, filter_params, scratch)
    x, y, psi, vx, vy, psi_rate, valid = e[0], e[1], e[2], e[3], e[4], e[5], e[6]
    goal_x, goal_y = s[slot.GOAL_X], s[slot.GOAL_Y]
    return readings.Readings(
        t, valid > 0.5, hypot(x, y), math.atan2(y, x), psi, psi_rate, goal_x, goal_y,
        s[slot.GOAL_PSI], x, y, vx, vy,
        readings.translation_aim(x, y, s[slot.PHASE], goal_x, goal_y), shaft)


@jitable
def _drag_fraction(s, p) -> float:
    return slot.drag_fraction(s, slot.DRAG, p.orientation_tolerance_rad / RESOLUTION)


@jitable
def _enter(s, phase: float, now, p) -> None:
    aligned = s[slot.PHASE] == _ALIGN
    s[slot.PHASE], s[slot.PHASE_START] = phase, now.t
    s[slot.FREQUENCY] = 0.0
    aim_deadband = 0.0
    if phase == _ALIGN:
        slot.alignment_start(s)
    elif phase == _MOVE_TO_GOAL and aligned:
        aim_deadband = aiming.miss_deadband(readings.goal_distance(now),
                                            p.position_tolerance_m)
    elif phase == _KICK:
        s[slot.KICK_SIGN] = circle.kick_sign(now.psi, now.psi_goal, p)
        s[slot.BEARING] = circle.bearing_start(now.phi, now.psi)
    slot.pause_start(s, _stopped(phase) or phase == _KICK, aim_deadband, now.shaft)
    s[slot.DEADBAND] = slot.hold_deadband(s)


@jitable
def _re_aim_diverges(s, now, deadband_rad: float, p) -> bool:
    turn = aiming.slew(now.aim, now.shaft)
    if s[slot.PHASE] != _MOVE_TO_GOAL or abs(turn) <= deadband_rad:
        return False
    return re_aim_diverges(_drag_fraction(s, p), turn, now.r, readings.goal_distance(now))


@jitable
def _aim_again(s, now, p) -> bool:
    phase = s[slot.PHASE]
    if not _translation(phase) or s[slot.AIMS] >= p.max_aims_per_pause:
        return False
    return aiming.misses_target(now.aim, now.shaft, readings.target_distance(phase, now), p)


@jitable
def _pause_over(s, now, p) -> bool:
    s[slot.FREQUENCY], s[slot.DEADBAND] = 0.0, slot.hold_deadband(s)
    still = pause.at_rest(now.t - s[slot.PHASE_START], now.psi_rate, p)
    if s[slot.AIMED] > 0.5:
        if still:
            slot.aim_settled(s, slot.DRAG, now.psi, now.shaft)
        if still and _aim_again(s, now, p):
            if _re_aim_diverges(s, now, 0.0, p):
                _enter(s, _RETURN_TO_COM, now, p)
                return False
            slot.aim_released(s, slot.DRAG, now.psi, now.shaft)
            s[slot.DEADBAND], s[slot.PHASE_START] = 0.0, now.t
            s[slot.AIMS] += 1.0
            return False
        return still
    if still and now.valid:
        if (s[slot.COASTING] > 0.5 and slot.rotate_again(s, now.psi, now.psi_goal, p)
                and rotation_stop.on_circle(now.r, p)):
            _enter(s, _INITIATE_CIRCLE, now, p)
        elif _re_aim_diverges(s, now, s[slot.AIM_DEADBAND], p):
            _enter(s, _RETURN_TO_COM, now, p)
        else:
            slot.aim_released(s, slot.DRAG, now.psi, now.shaft)
            s[slot.DEADBAND] = s[slot.AIM_DEADBAND]
            s[slot.AIMED], s[slot.RELEASED], s[slot.PHASE_START] = 1.0, 1.0, now.t
            if s[slot.PHASE] == _ALIGN:
                s[slot.ALIGN_AIM] = now.aim
    return False


@jitable
def _exit(s, now, p) -> float:
    phase = s[slot.PHASE]
    at_o = now.r <= p.position_tolerance_m
    to_goal = _ALIGN if p.fine_alignment else _MOVE_TO_GOAL
    if phase == _MOVE_TO_COM and at_o:
        return to_goal if rotation_stop.rotated(now.psi, now.psi_goal, p) else _INITIATE_CIRCLE
    if phase == _INITIATE_CIRCLE and now.r >= p.cyclic_radius_m:
        return _KICK
    if phase == _KICK and now.t - s[slot.PHASE_START] >= p.kick_duration_s:
        return _ROTATE
    if phase == _RETURN_TO_COM and at_o:
        again = (not rotation_stop.rotated(now.psi, now.psi_goal, p)
                 and s[slot.ROTATIONS] < p.max_rotations)
        return _INITIATE_CIRCLE if again else to_goal
    if phase == _MOVE_TO_GOAL and readings.at_goal(now, p):
        return _DONE
    return _NO_PHASE


@jitable
def _run_phase(s, now, p) -> None:
    phase = s[slot.PHASE]
    rotating = phase == _ROTATE
    if (phase == _INITIATE_CIRCLE or phase == _KICK or rotating) and (
            (rotating and (rotation_stop.collapsed(now.r, p) or rotation_stop.spin_stalled(
                now.t - s[slot.PHASE_START], now.psi_rate, now.t - s[slot.RATE_KNOWN], p)))
            or rotation_stop.should_stop(now.psi, now.psi_rate, now.psi_goal,
                                         s[slot.COAST_DECELERATION], p)):
        slot.record_stop(s, now.psi, now.psi_rate)
        _enter(s, _RETURN_TO_COM, now, p)
        return
    if phase == _INITIATE_CIRCLE and rotation_stop.circle_initiation_stalled(
            now.t - s[slot.PHASE_START], p):
        slot.give_up(s, p)
        _enter(s, _RETURN_TO_COM, now, p)
        return
    if phase == _ALIGN:
        s[slot.FREQUENCY], s[slot.DEADBAND] = 0.0, 0.0
        if slot.alignment_step(
                s, now.t, now.psi, now.psi_rate, now.psi_goal, p, now.aim,
                aiming.miss_deadband(readings.goal_distance(now), p.position_tolerance_m)):
            _enter(s, _MOVE_TO_GOAL, now, p)
        return
    next_phase = _exit(s, now, p)
    if next_phase == _ROTATE:
        phase, s[slot.PHASE], s[slot.PHASE_START] = next_phase, next_phase, now.t
    elif next_phase != _NO_PHASE:
        _enter(s, next_phase, now, p)
        return
    if _translation(phase) and aiming.runaway_spin(now.psi_rate, p):
        _enter(s, phase, now, p)
        return
    near = readings.target_distance(phase, now)
    if near < p.steering_hold_radius_m:
        s[slot.DEADBAND] = math.inf
    elif _translation(phase):
        if aiming.runaway_slew(now.aim, now.shaft, p):
            _enter(s, phase, now, p)
            return
        s[slot.DEADBAND] = aiming.miss_deadband(near, p.position_tolerance_m)
        if phase == _MOVE_TO_GOAL and near < aiming.drag_hold_distance_m(
                _drag_fraction(s, p), p):
            s[slot.DEADBAND] = math.inf
    else:
        s[slot.DEADBAND] = 0.0
    if _translation(phase) or phase == _INITIATE_CIRCLE:
        s[slot.FREQUENCY], s[slot.DUTY] = p.translation_frequency_hz, p.translation_duty
    else:
        s[slot.FREQUENCY], s[slot.DUTY] = p.rotation_frequency_hz, 1.0
    s[slot.PULSE_PERIOD] = p.pulse_period_s


def update(s, source, from_filter: bool, t: float, shaft: float, p, filter_params,
           scratch) -> int:
    """Algorithm1Supervisor._update on ``s`` (the next state, initialised to the current
    one) at ``t`` with the shaft's measured angle ``shaft`` (nan if unknown). Returns the
    output groups to copy from ``s`` (bit k: OUTPUT_GROUPS[k]): those whose slots changed,
    or all of them unless ``s`` arrived as the state this returned last (kept in
    scratch), whose copies the output groups then hold."""
    last = scratch[:slot.SIZE]
    synced = True
    for k in range(slot.SIZE):
        synced = synced and _same(s[k], last[k])
    now = _read(s, source, from_filter, t, shaft, filter_params, scratch)
    s[slot.LAST_VALID] = now.t if now.valid else s[slot.LAST_VALID]
    s[slot.RATE_KNOWN] = now.t if math.isfinite(now.psi_rate) else s[slot.RATE_KNOWN]
    if s[slot.PHASE] == _KICK or s[slot.PHASE] == _ROTATE:
        s[slot.BEARING] = circle.bearing_update(s[slot.BEARING], now.phi, now.psi, p)
    if not _stopped(s[slot.PHASE]):
        if now.t >= p.timeout_s:
            s[slot.FAILURE] = _TIMEOUT
        elif now.t - s[slot.LAST_VALID] > p.max_estimate_loss_s:
            s[slot.FAILURE] = _ESTIMATE_LOST
        if s[slot.FAILURE] != 0.0:
            _enter(s, _FAILED, now, p)
    if _stopped(s[slot.PHASE]):
        s[slot.FREQUENCY], s[slot.DEADBAND] = 0.0, slot.hold_deadband(s)
    elif not s[slot.PAUSED] > 0.5:
        _run_phase(s, now, p)
    elif _pause_over(s, now, p):
        s[slot.PAUSED], s[slot.PHASE_START] = 0.0, now.t
        _run_phase(s, now, p)
    changed = 0
    for k in range(len(OUTPUT_GROUPS)):
        start, size = OUTPUT_GROUPS[k]
        differs = not synced
        for i in range(start, start + size):
            differs = differs or s[i] != last[i]
        if differs:
            changed |= 1 << k
    for k in range(slot.SIZE):
        last[k] = s[k]
    return changed


@jitable  # an entry point, and called by steer
def aim(s, source, from_filter: bool, t: float, p, filter_params, scratch) -> float:
    """Algorithm1Supervisor._aim: the ``steering_aim`` [rad] of state ``s`` at ``t``."""
    phase = s[slot.PHASE]
    if s[slot.PAUSED] > 0.5 and math.isfinite(s[slot.HOLD]) and s[slot.RELEASED] < 0.5:
        return s[slot.HOLD]
    if phase == _ALIGN:
        offset = s[slot.OFFSET]
        if s[slot.STAGE] == _FORWARD:
            offset = forward_offset(s[slot.STROKE], t - s[slot.STAGE_START], p)
        return s[slot.ALIGN_AIM] + offset
    e = _estimate(s, source, from_filter, t, filter_params, scratch)
    x, y, psi = e[0], e[1], e[2]
    if phase == _INITIATE_CIRCLE:
        return math.atan2(y, x)
    if phase == _KICK or phase == _ROTATE:
        theta = math.pi if phase == _ROTATE else s[slot.KICK_SIGN] * p.kick_angle_rad
        return circle.rotation_aim(psi, s[slot.BEARING], theta)
    return readings.translation_aim(x, y, phase, s[slot.GOAL_X], s[slot.GOAL_Y])


def steer(s, alpha, source, from_filter: bool, t: float, p, filter_params, scratch) -> None:
    """SupervisorSteering._update: ``alpha`` (1, the next alpha, initialised to the
    current one) moved to the aim's nearest branch once the aim has left the deadband."""
    deadband = s[slot.DEADBAND]
    if deadband == math.inf:
        return
    wanted = nearest_branch(alpha[0], aim(s, source, from_filter, t, p, filter_params, scratch))
    if abs(wanted - alpha[0]) > deadband:
        alpha[0] = wanted
