"""The cyclic motion of the paper's figure (section III-B): Algorithm 1's rotation from O,
trial by trial, and whether the circle of radius r_c is sustained.

Each trial starts with the COM near O (within eps_r, random direction) at a random
orientation and runs Algorithm 1 towards psi_g = psi_0 + 180 degrees with an orientation
tolerance of zero, no early stop for the coast (an infinite coast deceleration), no fine
alignment and one rotation, so that the supervisor stays in ROTATE (theta = pi at omega_o)
once it has kicked, until the circle collapses into O. A trial
sustains the cyclic motion when, from the start of ROTATE, the object turns at least one
full turn (360 degrees: any goal orientation is then reachable with the paper's same-way
kick) while its COM stays within 15 % of r_c (issue 12's criterion); ``turns`` is how far
psi turned before r first left that band (or the trial ended).
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np

from vfm_drake.config import InitialState, Scenario
from vfm_drake.config.cyclic_radius import resolve_cyclic_radius
from vfm_drake.control.phases import Phase
from vfm_drake.experiments.engine import Engine, run_ordered
from vfm_drake.trial import run_trial

CSV_FIELDS = ("trial", "seed", "sustained", "turns", "r_min_mm", "r_max_mm",
              "rotation_deg_s", "rotate_start_s", "band_left_s")
TURNS = 1.0
RADIUS_BAND = 0.15


def cyclic_trial(*, scenario: Scenario, seed: int, seconds: float) -> tuple[dict, object]:
    """One trial; returns (row, ManipulationResult)."""
    scenario = resolve_cyclic_radius(scenario)
    rng = np.random.default_rng(seed)
    c = scenario.controller
    r0 = c.position_tolerance_m * rng.uniform()
    phi0, psi0 = rng.uniform(-math.pi, math.pi, 2)
    scenario = dc.replace(
        scenario, initial_state=InitialState(r_m=r0, phi_rad=phi0, psi_rad=psi0),
        controller=dc.replace(c, orientation_tolerance_rad=1e-12, timeout_s=seconds,
                              coast_deceleration_rad_s2=math.inf, fine_alignment=False,
                              max_rotations=1),
        camera=dc.replace(scenario.camera, seed=seed))
    result = run_trial(scenario=scenario, goal=(0.0, 0.0, psi0 + math.pi))
    rotating = result.phases == Phase.ROTATE
    row = {"trial": 0, "seed": seed, "sustained": False, "turns": 0.0, "r_min_mm": math.nan,
           "r_max_mm": math.nan, "rotation_deg_s": math.nan, "rotate_start_s": math.nan,
           "band_left_s": math.nan}
    if np.any(rotating):
        states, times = result.states[rotating], result.times[rotating]
        outside = np.flatnonzero(np.abs(states[:, 0] / c.cyclic_radius_m - 1) > RADIUS_BAND)
        last = max(outside[0] - 1, 0) if len(outside) else len(times) - 1  # the last inside
        r, psi = states[:last + 1, 0], states[:last + 1, 2]
        turns = abs(psi[-1] - psi[0]) / (2 * math.pi)
        row.update(
            turns=float(turns), r_min_mm=1e3 * float(r.min()), r_max_mm=1e3 * float(r.max()),
            rotation_deg_s=math.degrees((psi[-1] - psi[0]) / max(times[last] - times[0], 1e-9)),
            rotate_start_s=float(times[0]),
            band_left_s=float(times[outside[0]]) if len(outside) else math.nan,
            sustained=bool(turns >= TURNS))
    return row, result


def _cyclic_job(job) -> tuple:
    """Trial k of (scenario, k, seed, seconds): (its row, its result if k is 0 else None:
    only the figure's trial sends its logs back)."""
    scenario, k, seed, seconds = job
    row, result = cyclic_trial(scenario=scenario, seed=seed, seconds=seconds)
    return {**row, "trial": k}, result if k == 0 else None


def run_cyclic(*, scenario: Scenario, trials: int, seed: int, seconds: float,
               engine: Engine = Engine(), progress=None) -> tuple[dict, list, object]:
    """``trials`` trials with seeds seed*1000 + k on ``engine``; returns (summary, rows,
    the first trial's ManipulationResult for the figure)."""
    scenario = resolve_cyclic_radius(scenario)
    done = run_ordered(engine, _cyclic_job,
                       [(scenario, k, seed * 1000 + k, seconds) for k in range(trials)],
                       progress=progress)
    rows, first = [row for row, _ in done], done[0][1]
    summary = {"object": scenario.object.name, "fidelity": scenario.simulation.fidelity,
               "trials": trials, "cyclic_radius_mm": 1e3 * scenario.controller.cyclic_radius_m,
               "sustained": sum(row["sustained"] for row in rows),
               "sustained_fraction": sum(row["sustained"] for row in rows) / trials}
    return summary, rows, first
