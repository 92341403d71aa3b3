"""identify: the least-squares fit of named scenario fields to a probe log
(``vfm-drake identify``).

The log is re-simulated (replay_log) with its recorded commands, each fitted segment
from its recorded start pose; the residuals are the differences between the
simulated and the measured poses at the frames' capture times, x and y in units of the
scenario's camera.pose_noise.position_sigma_m and psi in units of its
orientation_sigma_deg. scipy.optimize.least_squares (trust region reflective, the
fields' ranges as bounds) fits the fields, each scaled by its starting value; the
Jacobian is forward differences, the perturbed parameter sets simulated in parallel on
the worker processes.

At the optimum, with J the Jacobian in the scaled parameters and s^2 = sum(r^2) / (m - n)
the residuals' variance, the covariance is s^2 (J^T J)^-1 and each field's 95 %
interval is +- 1.96 of its standard deviation. A flat direction is an eigenvector of the
column-normalised J^T J whose eigenvalue is below FLAT_EIGENVALUE of the largest: a
combination of the fields the log cannot tell apart, reported with its weights.
"""

from __future__ import annotations

import contextlib
import dataclasses as dc
import multiprocessing

import numpy as np
from scipy.optimize import least_squares

from vfm_drake.calibration.probe_log import ProbeLog
from vfm_drake.calibration.replay import replay_log, with_fields, wrap
from vfm_drake.config import Scenario
from vfm_drake.config.ranges import SCENARIO_RANGES
from vfm_drake.errors import InputError

# Relative step of the forward-difference Jacobian: above the stick-slip events' jitter,
# below the parameters' meaningful changes.
DIFF_STEP = 0.01
FLAT_EIGENVALUE = 1e-4
# least_squares' ftol and xtol: the cost's noise floor is its own chi-square spread (of
# the order of the square root of the frames), far above 1e-4 of it.
TOLERANCE = 1e-4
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
    """A fit's result: the estimates, the residual RMS of every segment (in the camera's
    sigmas) before and after, the flat directions (weights by field), the fitted scenario,
    and the measured and predicted poses of each segment (for the figure)."""

    estimates: list
    segments: list           # dicts: index, name, kind, rms_start, rms_fitted
    flat_directions: list    # dicts: eigenvalue_ratio, weights {field: weight}
    scenario: Scenario
    evaluations: int
    cost_start: float
    cost_fitted: float
    predictions: list        # (SegmentData, start poses, fitted poses)

    def summary(self) -> dict:
        return {"estimates": [dc.asdict(e) for e in self.estimates],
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


def _log_residuals(values) -> list:
    """The residuals of every segment for the fields at ``values`` (in a worker)."""
    w = _WORKER
    scenario = feasible(with_fields(w["scenario"], dict(zip(w["fields"], values))))
    return residuals(scenario, w["log"])


def feasible(scenario: Scenario) -> Scenario:
    """``scenario`` with the kinetic friction coefficient at most the static one (the
    contact law's premise; a trial point of the fit beyond it is projected back)."""
    contact = scenario.contact
    if contact.kinetic_friction <= contact.static_friction:
        return scenario
    return dc.replace(scenario, contact=dc.replace(
        contact, kinetic_friction=contact.static_friction))


def residuals(scenario: Scenario, log: ProbeLog) -> list:
    """Each fitted segment's weighted residuals (x, y, psi per frame; see the module)."""
    noise = scenario.camera.pose_noise
    weights = np.array([1.0 / noise.position_sigma_m, 1.0 / noise.position_sigma_m,
                        1.0 / np.radians(noise.orientation_sigma_deg)])
    rows = []
    for segment, predicted in zip(log.segments, replay_log(scenario, log)):
        error = predicted - segment.poses
        error[:, 2] = wrap(error[:, 2])
        rows.append((error * weights).ravel())
    return rows


def identify(*, log: ProbeLog, scenario: Scenario, fields, workers: int = 1,
             max_evaluations: int = 30, progress=None) -> Identification:
    """Fits ``fields`` (check_fields) of ``scenario`` to ``log``'s segments on ``workers``
    processes; ``progress`` gets a line per Jacobian. See the module for the method."""
    fields = check_fields(fields, scenario)
    check_fidelity(fields, scenario)
    start = np.array([_field_value(scenario, f) for f in fields])
    lower = np.array([SCENARIO_RANGES[f].low for f in fields]) / start
    upper = np.array([SCENARIO_RANGES[f].high for f in fields]) / start
    calls = {"evaluations": 0}
    with contextlib.ExitStack() as stack:
        if workers > 1:
            pool = stack.enter_context(multiprocessing.get_context("spawn").Pool(
                min(workers, len(fields) + 1), initializer=_start_worker,
                initargs=(scenario, fields, log)))
            mapper = pool.map
        else:
            _start_worker(scenario, fields, log)
            mapper = map

        def evaluate(points) -> list:
            """The residual vector of each scaled point, the points simulated in
            parallel."""
            calls["evaluations"] += len(points)
            return [np.concatenate(parts) for parts in mapper(
                _log_residuals, [tuple(start * p) for p in points])]

        cache = {}

        def fun(p):
            key = tuple(p)
            if key not in cache:
                cache.clear()
                cache[key] = evaluate([p])[0]
            return cache[key]

        def jac(p):
            steps = DIFF_STEP * np.maximum(np.abs(p), 1e-3)
            base, *perturbed = evaluate([p] + [p + np.eye(len(p))[i] * steps[i]
                                               for i in range(len(p))])
            if progress:
                progress(f"cost {0.5 * base @ base:.6g} at " + ", ".join(
                    f"{f} = {v:.4g}" for f, v in zip(fields, start * p)))
            return np.column_stack([(r - base) / s for r, s in zip(perturbed, steps)])

        ones = np.ones(len(fields))
        initial = fun(ones)
        fit = least_squares(fun, ones, jac=jac, bounds=(lower, upper), x_scale="jac",
                            max_nfev=max_evaluations, method="trf", ftol=TOLERANCE,
                            xtol=TOLERANCE)
        jacobian = jac(fit.x)
        final = fun(fit.x)
    fitted_scenario = feasible(with_fields(scenario, dict(zip(fields, start * fit.x))))
    predictions = list(zip(log.segments, replay_log(scenario, log),
                           replay_log(fitted_scenario, log)))
    estimates, flat = _uncertainty(fields, start, fit.x, jacobian, final)
    edges = np.cumsum([0] + [3 * len(s.times) for s in log.segments])
    rows = [{"index": s.index, "name": s.name, "kind": s.kind,
             "rms_start": float(np.sqrt(np.mean(initial[a:b] ** 2))),
             "rms_fitted": float(np.sqrt(np.mean(final[a:b] ** 2)))}
            for s, a, b in zip(log.segments, edges, edges[1:])]
    return Identification(estimates=estimates, segments=rows, flat_directions=flat,
                          scenario=fitted_scenario, evaluations=calls["evaluations"],
                          cost_start=float(0.5 * initial @ initial),
                          cost_fitted=float(0.5 * final @ final), predictions=predictions)


def _uncertainty(fields, start, x, jacobian, final) -> tuple[list, list]:
    """The estimates with their intervals, and the flat directions."""
    m, n = jacobian.shape
    variance = float(final @ final) / max(1, m - n)
    information = jacobian.T @ jacobian
    covariance = variance * np.linalg.pinv(information)
    sigma = start * np.sqrt(np.clip(np.diag(covariance), 0.0, None))
    estimates = [FieldEstimate(field=f, start=float(s0), value=float(s0 * xi),
                               sigma=float(si), low=float(s0 * xi - Z_95 * si),
                               high=float(s0 * xi + Z_95 * si))
                 for f, s0, xi, si in zip(fields, start, x, sigma)]
    norms = np.sqrt(np.diag(information))
    norms[norms == 0.0] = 1.0
    eigenvalues, vectors = np.linalg.eigh(information / np.outer(norms, norms))
    largest = max(float(eigenvalues[-1]), 1e-300)
    flat = [{"eigenvalue_ratio": float(v / largest),
             "weights": {f: float(w) for f, w in zip(fields, vectors[:, i])
                         if abs(w) >= 0.1}}
            for i, v in enumerate(eigenvalues) if v / largest < FLAT_EIGENVALUE]
    return estimates, flat

