"""identify: the least-squares fit of named scenario fields to a probe log
(``vfm-drake identify``).

The log is re-simulated (replay_log) with its recorded commands, each fitted segment
from its recorded start pose; the residuals are the differences between the
simulated and the measured poses at the frames' capture times less the pose delay, x and
y in units of the scenario's camera.pose_noise.position_sigma_m and psi in units of its
orientation_sigma_deg. scipy.optimize.least_squares (trust region reflective, the
fields' ranges as bounds) fits the fields, each scaled by its starting value, and the
pose delay (how late the estimates are stamped against the commands: the camera's and
the command's latencies on a real rig, about half a 10 ms block early in simulation,
where the estimator reads a block's end state); the Jacobian is forward differences, the
perturbed parameter sets simulated in parallel on the worker processes.

Each segment's start pose is the mean of its rest's still last frames, whose own error
is common to all its frames and changes its dynamics (a COM a tenth of a millimetre off
the contact turns differently): each start's error (x, y, psi) is fitted too, the rest's
frames (against the corrected start) counted with the action's.

At the optimum, with J the Jacobian in the scaled variables and s^2 = sum(r^2) / (m - n)
the residuals' variance, the covariance is s^2 (J^T J)^-1; its block of the fields and
the delay (the start errors marginalised) gives each a standard deviation and a 95 %
interval of +- 1.96 of it. A flat direction is an eigenvector of the fields' block (in
units of their starting values) whose 95 % interval exceeds +- FLAT_RELATIVE: a
combination of the fields the log cannot tell apart, reported with its weights.
"""

from __future__ import annotations

import contextlib
import dataclasses as dc
import math

import numpy as np

from vfm_drake.calibration.probe_log import ProbeLog
from vfm_drake.calibration.replay import replay_log, with_fields, wrap
from vfm_drake.calibration.restarts import minimise
from vfm_drake.config import Scenario
from vfm_drake.config.ranges import SCENARIO_RANGES
from vfm_drake.errors import InputError
from vfm_drake.experiments.engine import spawn_pool

# Relative step of the forward-difference Jacobian: above the stick-slip events' jitter,
# below the parameters' meaningful changes (1 % read the valley of mu_s, grip and patch
# radius as more curved than it is: a SIL fit stopped at grip -10.9 %, -2.8 % with 3 %).
DIFF_STEP = 0.03
# A combination of the fields is flat when its 95 % interval exceeds +- this fraction of
# their values (the accuracy).
FLAT_RELATIVE = 0.10
# The pose estimates' delay, fitted with the fields: how late a frame's estimate is
# stamped against the commands (the camera's exposure, transfer and detection, the
# command's way to the motor) [s]; its range and the scale of its fitted variable.
DELAY = "pose delay [s]"
DELAY_RANGE_S = (-0.05, 0.5)
DELAY_SCALE_S = 0.1
# The kinetic friction's ratio to the static one, when both are fitted.
RATIO_RANGE = (0.01, 1.0)
Z_95 = 1.959964


@dc.dataclass
class FieldEstimate:
    """One fitted field: its starting and fitted values, standard deviation and 95 %
    interval (the field's units)."""

    field: str
    start: float
    value: float
    sigma: float
    low: float
    high: float


@dc.dataclass
class Identification:
    """A fit's result: the estimates of the fields and of the pose delay, the residual
    RMS of every segment (in the camera's sigmas) before and after, the flat directions
    (weights by field), the fitted scenario, and the measured and predicted poses of each
    segment (for the figure)."""

    estimates: list
    delay: FieldEstimate
    segments: list           # dicts: index, name, kind, rms_start, rms_fitted
    flat_directions: list    # dicts: interval_95, weights {field: weight}
    scenario: Scenario
    evaluations: int
    cost_start: float
    cost_fitted: float
    predictions: list        # (SegmentData, start poses, fitted poses)

    def summary(self) -> dict:
        return {"estimates": [dc.asdict(e) for e in self.estimates],
                "delay": dc.asdict(self.delay),
                "segments": self.segments, "flat_directions": self.flat_directions,
                "evaluations": self.evaluations, "cost_start": self.cost_start,
                "cost_fitted": self.cost_fitted}


def check_fields(fields, scenario: Scenario) -> list[str]:
    """The dotted names ``fields`` (e.g. "contact.grip_force_n"), each a float field of the
    scenario with a positive value and a range; raises InputError naming the first that
    is not."""
    checked = []
    for field in fields:
        value = _field_value(scenario, field)
        if dc.is_dataclass(value):
            raise InputError(f"--params {field} is a section, not a field: name one of "
                             + ", ".join(f"{field}.{f.name}" for f in dc.fields(value)))
        if not isinstance(value, float) or value <= 0.0:
            raise InputError(f"--params {field} = {value!r} is not allowed: a fitted field "
                             "must be a positive number")
        if field not in SCENARIO_RANGES:
            raise InputError(f"--params {field} is not allowed: it has no range to fit in "
                             "(vfm_drake/config/ranges.py)")
        if field in checked:
            raise InputError(f"--params {field} is given twice")
        checked.append(field)
    if not checked:
        raise InputError("--params is empty: name at least one scenario field")
    return checked


def _field_value(scenario, field: str):
    node = scenario
    path = field.split(".")
    for depth, name in enumerate(path):
        if not dc.is_dataclass(node) or name not in {f.name for f in dc.fields(node)}:
            where = ".".join(path[:depth]) or "the scenario"
            choices = ", ".join(f.name for f in dc.fields(node)) if dc.is_dataclass(
                node) else "none (not a section)"
            raise InputError(f"--params {field} is not a scenario field: {where}'s fields "
                             f"are {choices}")
        node = getattr(node, name)
    return node


def check_fidelity(fields, scenario: Scenario) -> None:
    """The averaged model's table is made for fixed friction coefficients and normal
    ratio: refuses fitting them with it."""
    fixed = ("contact.static_friction", "contact.kinetic_friction", "erm.normal_force_ratio")
    named = [f for f in fields if f in fixed]
    if scenario.simulation.fidelity == "averaged" and named:
        raise InputError(f"--params {named[0]} cannot be fitted with --fidelity averaged: "
                         "its calibration table is made for fixed friction coefficients; "
                         "use --fidelity cycle")


# The worker processes' data, set once by _start_worker.
_WORKER: dict = {}


def _start_worker(scenario, fields, log) -> None:
    _WORKER.update(scenario=scenario, fields=fields, log=log)


def _log_residuals(job) -> list:
    """The residuals of every segment (in a worker) for ``job``: the fields' values, the
    pose delay [s] and the start errors (one x [m], y [m], psi [rad] row per segment)."""
    values, delay, start_errors = job
    w = _WORKER
    scenario = feasible(with_fields(w["scenario"], dict(zip(w["fields"], values))))
    return residuals(scenario, w["log"], delay_s=delay, start_errors=start_errors)


def feasible(scenario: Scenario) -> Scenario:
    """``scenario`` with the kinetic friction coefficient at most the static one (the
    contact law's premise; a trial point of the fit beyond it is projected back)."""
    contact = scenario.contact
    if contact.kinetic_friction <= contact.static_friction:
        return scenario
    return dc.replace(scenario, contact=dc.replace(
        contact, kinetic_friction=contact.static_friction))


def pose_weights(scenario: Scenario) -> np.ndarray:
    """1 / sigma of x, y [1/m] and psi [1/rad]: the camera.pose_noise model's."""
    noise = scenario.camera.pose_noise
    return np.array([1.0 / noise.position_sigma_m, 1.0 / noise.position_sigma_m,
                     1.0 / np.radians(noise.orientation_sigma_deg)])


def residuals(scenario: Scenario, log: ProbeLog, delay_s: float = 0.0,
              start_errors=None) -> list:
    """Each fitted segment's weighted residuals (x, y, psi per frame of its hold, against
    its start, then of its action; see the module), the estimates ``delay_s`` [s] late,
    each start corrected by its row of ``start_errors`` (None: none)."""
    errors = np.zeros((len(log.segments), 3)) if start_errors is None else start_errors
    weights = pose_weights(scenario)
    rows = []
    for segment, predicted, error in zip(log.segments, replay_log(
            scenario, log, delay_s, errors), errors):
        start = np.asarray(segment.start[:3]) + error
        difference = np.vstack([start - segment.hold_poses, predicted - segment.poses])
        difference[:, 2] = wrap(difference[:, 2])
        rows.append((difference * weights).ravel())
    return rows


def identify(*, log: ProbeLog, scenario: Scenario, fields, workers: int = 1,
             max_evaluations: int = 30, progress=None) -> Identification:
    """Fits ``fields`` (check_fields) of ``scenario`` to ``log``'s segments on ``workers``
    processes; ``progress`` gets a line per Jacobian. See the module for the method."""
    fields = check_fields(fields, scenario)
    check_fidelity(fields, scenario)
    count = len(log.segments)
    # The fitted variables x: the fields scaled by their starting values (x starts at 1;
    # with both friction coefficients, the kinetic one's variable is its ratio to the
    # static one, at most 1), the delay by DELAY_SCALE_S and the start errors by the
    # camera's sigmas (from 0).
    k = len(fields)
    starts = np.array([_field_value(scenario, f) for f in fields])
    ratio = _friction_ratio(fields)
    sigmas = 1.0 / pose_weights(scenario)
    scale = np.concatenate([starts, [DELAY_SCALE_S], np.tile(sigmas, count)])
    low, high = _field_bounds(fields, scenario)
    if ratio is not None:
        kinetic, static = ratio
        scale[kinetic] = starts[kinetic] / starts[static]
        low[kinetic], high[kinetic] = RATIO_RANGE
    x0 = np.concatenate([np.ones(k), np.zeros(1 + 3 * count)])
    lower = np.concatenate([low, [DELAY_RANGE_S[0]], np.full(3 * count, -np.inf)]) / scale
    upper = np.concatenate([high, [DELAY_RANGE_S[1]], np.full(3 * count, np.inf)]) / scale

    def physical(p) -> np.ndarray:
        """The fields' values and the delay at the scaled point ``p``."""
        v = scale[:k + 1] * p[:k + 1]
        if ratio is not None:
            v[ratio[0]] *= v[ratio[1]]
        return v

    sizes = [3 * (len(s.hold_poses) + len(s.times)) for s in log.segments]
    edges = np.cumsum([0] + sizes)
    calls = {"evaluations": 0}

    def job(p):
        v = physical(p)
        return tuple(v[:k]), float(v[k]), (scale[k + 1:] * p[k + 1:]).reshape(count, 3)

    with contextlib.ExitStack() as stack:
        if workers > 1:
            pool = stack.enter_context(spawn_pool(
                min(workers, k + 4), _start_worker, (scenario, fields, log)))
            mapper = pool.map
        else:
            _start_worker(scenario, fields, log)
            mapper = map

        def evaluate(points) -> list:
            """The residual vector of each scaled point, simulated in parallel."""
            calls["evaluations"] += len(points)
            return [np.concatenate(parts) for parts in mapper(_log_residuals,
                                                              [job(p) for p in points])]

        cache = {}

        def fun(p):
            key = tuple(p)
            if key not in cache:
                cache.clear()
                cache[key] = evaluate([p])[0]
            return cache[key]

        def jac(p):
            # Forward differences: one simulation per field and the delay, and three for
            # the start errors (every segment's x, y or psi at once: a segment's start
            # acts on that segment alone).
            steps = DIFF_STEP * np.maximum(np.abs(p), 1.0)
            columns = [np.eye(len(p))[i] * steps[i] for i in range(k + 1)]
            for c in range(3):
                column = np.zeros(len(p))
                column[k + 1 + c::3] = steps[k + 1 + c::3]
                columns.append(column)
            base, *perturbed = evaluate([p] + [p + column for column in columns])
            if progress:
                progress(f"cost {0.5 * base @ base:.6g} at " + ", ".join(
                    f"{f} = {v:.4g}" for f, v in zip([*fields, DELAY], physical(p))))
            jacobian = np.zeros((len(base), len(p)))
            for i in range(k + 1):
                jacobian[:, i] = (perturbed[i] - base) / steps[i]
            for c in range(3):
                change = perturbed[k + 1 + c] - base
                for segment in range(count):
                    rows = slice(edges[segment], edges[segment + 1])
                    column = k + 1 + 3 * segment + c
                    jacobian[rows, column] = change[rows] / steps[column]
            return jacobian

        initial = fun(x0)
        fit = minimise(fun, x0, jac, (lower, upper), max_evaluations, k + 1)
        jacobian = jac(fit.x)
        final = fun(fit.x)
    values, delay, start_errors = job(fit.x)
    fitted_scenario = feasible(with_fields(scenario, dict(zip(fields, values))))
    predictions = list(zip(log.segments, replay_log(scenario, log),
                           replay_log(fitted_scenario, log, delay, start_errors)))
    # The covariance of the fields and the delay in their own units (the start errors
    # marginalised), through the derivative of physical() at the optimum.
    covariance = _marginal_covariance(jacobian, final, k + 1)
    transform = np.diag(scale[:k + 1])
    if ratio is not None:
        kinetic, static = ratio
        transform[kinetic, kinetic] = scale[kinetic] * values[static]
        transform[kinetic, static] = scale[kinetic] * fit.x[kinetic] * scale[static]
    covariance = transform @ covariance @ transform.T
    *estimates, delay_estimate = _estimates(
        [*fields, DELAY], physical(x0), np.array([*values, delay]), covariance)
    # As applied: a kinetic friction fitted beyond the static one is the static one.
    estimates = [_as_applied(e, _field_value(fitted_scenario, e.field)) for e in estimates]
    relative = covariance[:k, :k] / np.outer(starts, starts)
    rows = [{"index": s.index, "name": s.name, "kind": s.kind,
             "rms_start": float(np.sqrt(np.mean(initial[a:b] ** 2))),
             "rms_fitted": float(np.sqrt(np.mean(final[a:b] ** 2)))}
            for s, a, b in zip(log.segments, edges, edges[1:])]
    return Identification(estimates=estimates, delay=delay_estimate, segments=rows,
                          flat_directions=_flat_directions(fields, relative),
                          scenario=fitted_scenario, evaluations=calls["evaluations"],
                          cost_start=float(0.5 * initial @ initial),
                          cost_fitted=float(0.5 * final @ final), predictions=predictions)


def _as_applied(estimate: FieldEstimate, value: float) -> FieldEstimate:
    shift = value - estimate.value
    return dc.replace(estimate, value=value, low=estimate.low + shift,
                      high=estimate.high + shift)


def _marginal_covariance(jacobian, final, kept: int) -> np.ndarray:
    """s^2 (J^T J)^-1's block of the first ``kept`` variables (the start errors
    marginalised), s^2 the residuals' variance."""
    m, n = jacobian.shape
    variance = float(final @ final) / max(1, m - n)
    return (variance * np.linalg.pinv(jacobian.T @ jacobian))[:kept, :kept]


def _estimates(names, starts, values, covariance) -> list:
    """Each fitted value with its standard deviation and 95 % interval from
    ``covariance`` (in the values' units)."""
    sigma = np.sqrt(np.clip(np.diag(covariance), 0.0, None))
    return [FieldEstimate(field=f, start=float(a), value=float(b), sigma=float(d),
                          low=float(b - Z_95 * d), high=float(b + Z_95 * d))
            for f, a, b, d in zip(names, starts, values, sigma)]


def _flat_directions(names, relative) -> list:
    """The combinations of the fields the log cannot pin to FLAT_RELATIVE: the
    eigenvectors of their covariance ``relative`` (in units of their starting values)
    whose 95 % interval exceeds +- FLAT_RELATIVE, as weights by name (those of 0.1 or
    more) with that interval."""
    variances, vectors = np.linalg.eigh(relative)
    return [{"interval_95": float(Z_95 * math.sqrt(max(v, 0.0))),
             "weights": {f: float(w) for f, w in zip(names, vectors[:, i]) if abs(w) >= 0.1}}
            for i, v in enumerate(variances) if Z_95 * math.sqrt(max(v, 0.0)) > FLAT_RELATIVE]


def _friction_ratio(fields):
    """(index of the kinetic friction, of the static) when both are fitted, else None."""
    names = ("contact.kinetic_friction", "contact.static_friction")
    if all(n in fields for n in names):
        return tuple(fields.index(n) for n in names)
    return None


def _field_bounds(fields, scenario: Scenario) -> tuple[np.ndarray, np.ndarray]:
    """Each field's range; a friction coefficient fitted without the other is bounded by
    it (kinetic at most static)."""
    low = np.array([SCENARIO_RANGES[f].low for f in fields])
    high = np.array([SCENARIO_RANGES[f].high for f in fields])
    contact = scenario.contact
    for i, f in enumerate(fields):
        if f == "contact.kinetic_friction" and "contact.static_friction" not in fields:
            high[i] = min(high[i], contact.static_friction)
        if f == "contact.static_friction" and "contact.kinetic_friction" not in fields:
            low[i] = max(low[i], contact.kinetic_friction)
    return low, high
