"""The compiled supervisor (control/supervisor_kernel.py) against its reference, the Python
Algorithm1Supervisor: the same closed-loop trajectories bit for bit through every phase
and failure, and the same next state from thousands of random states and readings."""

import dataclasses as dc
import math
import os
import subprocess
import sys

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from vfm_drake.config import ControllerParams, InitialState
from vfm_drake.config.cyclic_radius import resolve_cyclic_radius
from vfm_drake.control import supervisor_slots as slot
from vfm_drake.control.controller import make_controller
from vfm_drake.control.phases import Failure, Phase
from vfm_drake.control.supervisor import Algorithm1Supervisor
from vfm_drake.estimation import add_pose_estimator
from vfm_drake.station import make_simulation_station

REPOSITORY = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
QUICK_START = ((0.01, math.radians(-30.0), 0.0), (0.015, math.radians(60.0), math.radians(45.0)))
_LOGGED = (("station", "object_state"), ("supervisor", "motor_command"),
           ("supervisor", "steering_deadband"), ("supervisor", "steering_alpha"),
           ("supervisor", "phase"), ("supervisor", "failure"))
# (fidelity, object, start, goal, simulated seconds, changes to the scenario's controller
# and camera): together every phase and both failures.
TRIALS = {
    "quick start": ("averaged", "disk", *QUICK_START, 45.0, {}, {}),
    "no fine alignment": ("averaged", "disk", (0.012, 2.0, 0.0),
                          (0.01, -2.0, math.radians(150.0)), 60.0,
                          {"fine_alignment": False, "kick_short_way": False}, {}),
    "constant drive, card": ("averaged", "card", (0.015, 1.0, 0.5), (0.0, 0.0, -1.0), 60.0,
                             {"translation": "constant"}, {}),
    "timeout": ("averaged", "disk", *QUICK_START, 6.0, {"timeout_s": 5.0}, {}),
    "marker lost": ("averaged", "disk", *QUICK_START, 6.0, {"max_estimate_loss_s": 0.1},
                    {"dropout_probability": 0.9}),
    "cycle model": ("cycle", "disk", *QUICK_START, 8.0, {}, {}),
}


def closed_loop(scenario, goal, seconds: float, kernels: str):
    """The station (compiled kernels) and the controller with ``kernels`` for the filter
    and the supervisor, simulated for ``seconds``: the logs of _LOGGED at 2 ms, the
    supervisor's final state groups, and which kernels it ran."""
    builder = DiagramBuilder()
    station = builder.AddSystem(make_simulation_station(scenario))
    estimator = add_pose_estimator(builder, station, scenario)
    controller = make_controller(builder, station=station, estimator=estimator,
                                 params=scenario.controller, goal=goal, camera=scenario.camera,
                                 erm=scenario.erm, kernels=kernels)
    systems = {"station": station, "supervisor": controller.supervisor}
    logs = [LogVectorOutput(systems[system].GetOutputPort(port), builder, 0.002)
            for system, port in _LOGGED]
    simulator = Simulator(builder.Build())
    simulator.AdvanceTo(seconds)
    root = simulator.get_context()
    state = controller.supervisor.GetMyContextFromRoot(root).get_discrete_state()
    groups = [state.get_vector(i).value().copy() for i in range(state.num_groups())]
    return [log.FindLog(root).data() for log in logs], groups, controller.supervisor.kernels


@pytest.fixture(scope="module")
def trials():
    pytest.importorskip("numba")
    runs = {}
    for name, (fidelity, obj, start, goal, seconds, controller, camera) in TRIALS.items():
        scenario = _scenario(fidelity, obj)
        scenario.controller = dc.replace(scenario.controller, **controller)
        scenario = resolve_cyclic_radius(scenario)
        scenario.camera = dc.replace(scenario.camera, **camera)
        scenario.initial_state = InitialState(r_m=start[0], phi_rad=start[1],
                                              psi_rad=start[2])
        runs[name] = {k: closed_loop(scenario, goal, seconds, k) for k in ("compiled", "python")}
    return runs


def _scenario(fidelity="averaged", obj="disk"):
    from vfm_drake.config import load_scenario

    scenario = load_scenario()
    scenario.simulation = dc.replace(scenario.simulation, fidelity=fidelity)
    scenario.object = dc.replace(scenario.object, name=obj)
    return scenario


@pytest.mark.parametrize("name", TRIALS)
def test_compiled_and_python_supervisors_give_the_same_trajectory_bit_for_bit(trials, name):
    (logs_c, groups_c, ran_c), (logs_p, groups_p, ran_p) = (trials[name][k]
                                                          for k in ("compiled", "python"))
    assert (ran_c, ran_p) == ("compiled", "python")
    for (system, port), compiled, python in zip(_LOGGED, logs_c, logs_p):
        assert compiled.tobytes() == python.tobytes(), f"{system}.{port} differs"
    for compiled, python in zip(groups_c, groups_p):
        assert compiled.tobytes() == python.tobytes()


def test_the_trials_went_through_every_phase_and_both_failures(trials):
    phases, failures = set(), set()
    for name in TRIALS:
        logs = trials[name]["compiled"][0]
        phases |= {Phase(int(p)) for p in logs[4][0]}
        failures |= {Failure(int(f)) for f in logs[5][0]}
    assert phases == set(Phase)
    assert failures == set(Failure)


def random_state(rng, t: float) -> np.ndarray:
    """A state vector of SupervisorState's slots at time ``t`` [s], each drawn over what a
    trial gives it (and nan where a trial can have nan)."""
    s = np.zeros(slot.SIZE)

    def angle(scale=10.0):
        return rng.uniform(-scale, scale)

    def maybe_nan(value, p=0.2):
        return math.nan if rng.random() < p else value

    for index in (slot.COASTING, slot.PAUSED, slot.AIMED, slot.RELEASED, slot.DRAG + 2,
                  slot.TURNS + 2):
        s[index] = float(rng.random() < 0.5)
    s[slot.COAST_DECELERATION] = rng.uniform(0.5, 5.0)
    s[slot.EXIT_PSI], s[slot.EXIT_RATE] = angle(), maybe_nan(rng.normal(0.0, 2.0))
    s[slot.ROTATIONS] = rng.integers(0, 5)
    s[slot.PHASE] = rng.integers(0, len(Phase))
    s[slot.FAILURE] = rng.integers(1, 3) if s[slot.PHASE] == Phase.FAILED else 0
    for index, span in ((slot.PHASE_START, 3.0), (slot.LAST_VALID, 0.3),
                        (slot.RATE_KNOWN, 1.0), (slot.STAGE_START, 1.0),
                        (slot.STILL_SINCE, 1.0)):
        s[index] = t - rng.uniform(0.0, span)
    s[slot.FREQUENCY] = rng.choice([0.0, 168.0, 240.0])
    s[slot.DUTY], s[slot.PULSE_PERIOD] = rng.choice([0.5, 1.0]), 0.1
    s[slot.DEADBAND] = rng.choice([0.0, math.inf, rng.uniform(0.0, 1.6)])
    s[slot.KICK_SIGN], s[slot.BEARING] = rng.choice([-1.0, 1.0]), angle(math.pi)
    s[slot.AIM_DEADBAND], s[slot.AIMS] = rng.uniform(0.0, 0.5), rng.integers(1, 6)
    s[slot.HOLD] = maybe_nan(angle())
    s[slot.STAGE], s[slot.STROKE] = rng.integers(0, 4), rng.uniform(-0.35, 0.35)
    s[slot.OFFSET] = rng.choice([0.0, s[slot.STROKE], rng.uniform(-0.35, 0.35)])
    s[slot.STROKES], s[slot.ALIGN_AIMS] = rng.integers(0, 25), rng.integers(0, 5)
    s[slot.ALIGN_AIM] = angle(math.pi)
    for base in (slot.DRAG, slot.TURNS):  # a DragState: squares, turns, pending, psi, shaft
        s[base], s[base + 1] = rng.uniform(0.0, 0.05), rng.uniform(-0.01, 0.05)
        s[base + 3], s[base + 4] = maybe_nan(angle(), 0.1), maybe_nan(angle(), 0.1)
    s[slot.GOAL_X], s[slot.GOAL_Y] = rng.uniform(-0.02, 0.02, 2)
    s[slot.GOAL_PSI] = angle(math.pi)
    return s


def random_estimate(rng, s: np.ndarray) -> list:
    """The estimate port's 7 values: the COM at O, at the goal, near the cyclic radius
    or anywhere, valid mostly, the spin unknown at times."""
    where = rng.integers(0, 4)
    goal = s[slot.GOAL_X], s[slot.GOAL_Y]
    if where == 0:
        x, y = rng.normal(0.0, 0.001, 2)
    elif where == 1:
        x, y = goal + rng.normal(0.0, 0.001, 2)
    elif where == 2:
        phi = rng.uniform(-math.pi, math.pi)
        x, y = 0.0115 * math.cos(phi), 0.0115 * math.sin(phi)
    else:
        x, y = rng.uniform(-0.03, 0.03, 2)
    psi = s[slot.GOAL_PSI] + rng.choice([rng.normal(0.0, 0.02), rng.uniform(-4.0, 4.0)])
    rate = math.nan if rng.random() < 0.2 else rng.choice([rng.normal(0.0, 0.05),
                                                           rng.normal(0.0, 2.0)])
    return [x, y, psi, *rng.normal(0.0, 0.005, 2), rate, float(rng.random() < 0.9)]


def run_window(system, state, alpha: float, goal, shaft, estimate, t0: float):
    """``system`` from ``state`` (its main group) and ``alpha`` (the steering's) at ``t0``
    [s], its inputs fixed (``shaft`` None: unconnected), simulated for 0.05 s (three
    updates, five steering periods): its state groups and its aim then."""
    context = system.CreateDefaultContext()
    context.SetTime(t0)
    system.GetInputPort("goal").FixValue(context, goal)
    system.GetInputPort("estimate").FixValue(context, estimate)
    if shaft is not None:
        system.GetInputPort("steering_angle_measured").FixValue(context, [shaft])
    simulator = Simulator(system, context)
    simulator.Initialize()  # the initialisation events: then the state drawn is set
    context = simulator.get_mutable_context()
    discrete = context.get_mutable_discrete_state()
    discrete.get_mutable_vector(0).SetFromVector(state)
    discrete.get_mutable_vector(discrete.num_groups() - 1).SetFromVector([alpha])
    simulator.AdvanceTo(t0 + 0.05)
    groups = [discrete.get_vector(i).value().tobytes() for i in range(discrete.num_groups())]
    return groups, system.GetOutputPort("steering_aim").Eval(context)[0], context


@pytest.mark.parametrize("changes", [{}, {"fine_alignment": False, "kick_short_way": False,
                                          "translation": "constant"}])
def test_from_random_states_the_compiled_and_python_supervisors_agree(changes):
    """1500 random states and readings (the shaft angle unknown in one of five), each run
    for three updates and five steering periods by both: every state group (the state,
    its output copies, the steering's alpha) and the aim alike bit for bit, and between
    them the windows entered every phase but the first (and ALIGN, without the fine
    alignment)."""
    pytest.importorskip("numba")
    params = ControllerParams(cyclic_radius_m=0.0114, **changes)
    systems = [Algorithm1Supervisor(params, kernels=k) for k in ("compiled", "python")]
    assert [system.kernels for system in systems] == ["compiled", "python"]
    rng = np.random.default_rng(7)
    entered = set()
    for case in range(1500):
        t0 = rng.uniform(0.0, 1.05 * params.timeout_s)
        state = random_state(rng, t0)
        r_g = math.hypot(state[slot.GOAL_X], state[slot.GOAL_Y])
        goal = [r_g, math.atan2(state[slot.GOAL_Y], state[slot.GOAL_X]), state[slot.GOAL_PSI]]
        shaft = None if rng.random() < 0.2 else rng.uniform(-10.0, 10.0)
        inputs = (state, rng.uniform(-10.0, 10.0), goal, shaft, random_estimate(rng, state), t0)
        (groups_c, aim_c, context), (groups_p, aim_p, _) = (run_window(system, *inputs)
                                                            for system in systems)
        assert groups_c == groups_p, f"case {case}: the state groups differ"
        assert np.float64(aim_c).tobytes() == np.float64(aim_p).tobytes(), f"case {case}"
        phase = context.get_discrete_state(0).value()[slot.PHASE]
        if phase != state[slot.PHASE]:
            entered.add(Phase(int(phase)))
    never = {Phase.MOVE_TO_COM} | (set() if params.fine_alignment else {Phase.ALIGN})
    assert entered == set(Phase) - never


def test_a_bad_kernels_name_is_refused():
    with pytest.raises(ValueError, match="kernels = 'fast' is not allowed"):
        Algorithm1Supervisor(ControllerParams(cyclic_radius_m=0.0114), kernels="fast")


def test_without_numba_the_supervisor_decides_in_python_after_one_line():
    program = ("import sys; sys.modules['numba'] = None\n"
               "from vfm_drake.config import ControllerParams\n"
               "from vfm_drake.control.supervisor import Algorithm1Supervisor\n"
               "print(Algorithm1Supervisor(ControllerParams(cyclic_radius_m=0.0114)).kernels)\n")
    done = subprocess.run([sys.executable, "-c", program], capture_output=True, text=True,
                          env={**os.environ, "PYTHONPATH": REPOSITORY}, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["python"]
    errors = done.stderr.split("\n")[:-1]
    assert len(errors) == 1 and errors[0].startswith("vfm_drake: numba is not importable")
