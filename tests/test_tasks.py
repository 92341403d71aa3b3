"""Table II's tasks: their success criteria (geometry) and the command's outputs."""

import json
import math

from vfm_drake.cli import main
from vfm_drake.config.objects import OBJECT_CATALOGUE
from vfm_drake.experiments.tasks import TASKS


def test_card_enters_the_slot_only_aligned_and_on_axis():
    goal, succeeded = TASKS["card"]
    assert succeeded((0.010, 0.1, math.radians(1.5)), goal)[0]        # 1 mm off axis
    assert not succeeded((0.010, 0.3, 0.0), goal)[0]                  # 3 mm off axis
    assert not succeeded((0.010, 0.0, math.radians(3.0)), goal)[0]    # turned 3 degrees


def test_ruler_tip_reaches_the_target_point():
    goal, succeeded = TASKS["ruler"]
    assert succeeded(goal, goal)[0]  # COM 5 mm out, tip 90 mm further: at 95 mm
    # Turned 3 degrees about its COM, the 90 mm lever puts the tip 4.7 mm off.
    assert not succeeded((goal[0], goal[1], math.radians(3.0)), goal)[0]
    # The same tip position from a COM elsewhere still counts.
    psi = math.radians(10.0)
    com = (0.095 - 0.090 * math.cos(psi), -0.090 * math.sin(psi))
    assert succeeded((math.hypot(*com), math.atan2(com[1], com[0]), psi), goal)[0]


def test_phone_goal_is_inside_its_workspace(scenario):
    from vfm_drake.physics.workspace import workspace_radius_m

    goal, succeeded = TASKS["phone"]
    scenario.object.name = "phone"
    assert goal[0] <= workspace_radius_m(scenario, OBJECT_CATALOGUE["phone"])
    assert succeeded((goal[0] + 0.004, goal[1], goal[2] + math.radians(4)), goal)[0]
    assert not succeeded((goal[0], goal[1], goal[2] + math.radians(6)), goal)[0]


def test_tasks_command_writes_the_fixed_keys(tmp_path):
    out = tmp_path / "tasks.json"
    assert main(["tasks", "--trials", "1", "--json", str(out), "--quiet"]) == 0
    data = json.loads(out.read_text())
    for task in ("card", "ruler", "phone"):
        assert set(data[task]) == {"success_rate", "trials", "max_r_c_mm"}
        assert data[task]["trials"] == 1
    assert data["card"]["max_r_c_mm"] == OBJECT_CATALOGUE["card"].inradius_m * 1e3
