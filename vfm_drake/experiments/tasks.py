"""Table II: the paper's three tasks, 10 trials each, fixed goals, random starts.

The paper gives the tasks, not their geometry; ours, with the success criteria:

- ``card``, into an ATM-like slot along +x of O: the card ends aligned with the slot
  (psi_g = 0, its long side along x) with its COM on the slot's axis, 10 mm out. Success:
  within 2 degrees of the slot's direction and 2 mm of its axis, so that the 85.6 mm card
  enters a slot 4 mm wider than its 54 mm.
- ``ruler``, tip to a target point: the ruler's tip (the end of its long axis, 90 mm from
  the COM) to the point 95 mm along +x of O, the COM 5 mm out. Success: the tip within
  3 mm of the target.
- ``phone``, handed over at a target pose: the COM 2 mm along +y, turned 90 degrees
  (inside the phone's 2.9 mm workspace: its 172 g make f_d large). Success: within 5 mm
  and 5 degrees.

``max_r_c_mm`` is the largest cyclic radius the object allows: the contact traces a circle
of radius r_c about the COM in a full turn, which must stay inside the outline (its
inradius). The paper's Table II gives 50, 20 and 75 mm, apparently the objects' widths.
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np

from vfm_drake.config import InitialState, ObjectParams, Scenario
from vfm_drake.config.objects import get_object
from vfm_drake.experiments.engine import Engine, run_ordered
from vfm_drake.physics.angles import wrap_to_pi
from vfm_drake.physics.workspace import workspace_radius_m
from vfm_drake.trial import run_trial

CSV_FIELDS = ("task", "trial", "seed", "success", "task_error", "position_error_mm",
              "orientation_error_deg", "reason", "sim_seconds")


def _card(final, goal):
    lateral = abs(final[0] * math.sin(final[1]))
    angle = abs(math.degrees(wrap_to_pi(final[2] - goal[2])))
    return angle <= 2.0 and lateral <= 0.002, f"{angle:.2f} deg, {1e3 * lateral:.2f} mm off axis"


def _ruler(final, goal):
    tip = np.array([final[0] * math.cos(final[1]) + 0.090 * math.cos(final[2]),
                    final[0] * math.sin(final[1]) + 0.090 * math.sin(final[2])])
    miss = float(np.linalg.norm(tip - [0.095, 0.0]))
    return miss <= 0.003, f"tip {1e3 * miss:.2f} mm from the target"


def _phone(final, goal):
    dx = final[0] * math.cos(final[1]) - goal[0] * math.cos(goal[1])
    dy = final[0] * math.sin(final[1]) - goal[0] * math.sin(goal[1])
    angle = abs(math.degrees(wrap_to_pi(final[2] - goal[2])))
    return math.hypot(dx, dy) <= 0.005 and angle <= 5.0, (
        f"{1e3 * math.hypot(dx, dy):.2f} mm, {angle:.2f} deg")


# name: (goal (r [m], phi [rad], psi [rad]), success test of (final state, goal))
TASKS = {
    "card": ((0.010, 0.0, 0.0), _card),
    "ruler": ((0.005, 0.0, 0.0), _ruler),
    "phone": ((0.002, math.pi / 2, math.pi / 2), _phone),
}


def _task_trial(job) -> dict:
    """One trial of a task: (scenario, task name, trial k, seed) -> its row."""
    task_scenario, name, k, trial_seed = job
    goal, succeeded = TASKS[name]
    radius = workspace_radius_m(task_scenario, get_object(name))
    rng = np.random.default_rng(trial_seed)
    start = InitialState(r_m=radius * math.sqrt(rng.uniform()),
                         phi_rad=rng.uniform(-math.pi, math.pi),
                         psi_rad=rng.uniform(-math.pi, math.pi))
    trial = dc.replace(task_scenario, initial_state=start,
                       camera=dc.replace(task_scenario.camera, seed=trial_seed))
    result = run_trial(scenario=trial, goal=goal)
    ok, error = succeeded(result.final_state, goal)
    return {"task": name, "trial": k, "seed": trial_seed, "success": ok and not result.dropped,
            "task_error": error, "position_error_mm": 1e3 * result.position_error_m,
            "orientation_error_deg": math.degrees(result.orientation_error_rad),
            "reason": result.reason, "sim_seconds": result.sim_seconds}


def run_tasks(*, scenario: Scenario, trials: int = 10, seed: int = 0,
              engine: Engine = Engine(), progress=None) -> tuple[dict, list]:
    """Runs every task ``trials`` times (trial k's start and camera from the seed
    seed * 1000 + k) on ``engine``; returns ({task: {"success_rate", "trials",
    "max_r_c_mm"}}, rows)."""
    jobs = [(dc.replace(scenario, object=ObjectParams(name=name)), name, k, seed * 1000 + k)
            for name in TASKS for k in range(trials)]
    rows = run_ordered(engine, _task_trial, jobs, progress=progress)
    summary = {name: {"success_rate": sum(row["success"] for row in rows
                                          if row["task"] == name) / trials,
                      "trials": trials, "max_r_c_mm": 1e3 * get_object(name).inradius_m}
               for name in TASKS}
    return summary, rows
