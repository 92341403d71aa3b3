"""The compiled kernels (simulation.kernels: compiled) against the interpreted reference
(python), and what happens when numba is missing or cannot write its cache."""

import math
import os
import subprocess
import sys

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from vfm_drake.config.objects import thin_object_from_params
from vfm_drake.physics import jit
from vfm_drake.physics.averaged_calibration import mean_velocity_in_similarity_units
from vfm_drake.physics.contact import CycleContactLaw
from vfm_drake.physics.workspace import object_has_contact
from vfm_drake.station import make_simulation_station

REPOSITORY = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FREQUENCY_HZ, DUTY, PULSE_PERIOD_S = 220.0, 0.5, 0.1


def run_station(scenario, kernels, seconds):
    """The station under a pulsed motor and a quarter-turn shaft command; returns the
    kernels it ran, the times, object_state rows and the encoder readings (every block)."""
    scenario.simulation.kernels = kernels
    builder = DiagramBuilder()
    station = builder.AddSystem(make_simulation_station(scenario))
    motor = builder.AddSystem(ConstantVectorSource([FREQUENCY_HZ, DUTY, PULSE_PERIOD_S]))
    shaft = builder.AddSystem(ConstantVectorSource([math.pi / 2]))
    builder.Connect(motor.get_output_port(), station.GetInputPort("motor_command"))
    builder.Connect(shaft.get_output_port(), station.GetInputPort("steering_angle_command"))
    period = scenario.simulation.fused_block_period_s
    states = LogVectorOutput(station.GetOutputPort("object_state"), builder, period)
    shafts = LogVectorOutput(station.GetOutputPort("steering_angle_measured"), builder, period)
    simulator = Simulator(builder.Build())
    simulator.AdvanceTo(seconds)
    context = simulator.get_context()
    ran = station.GetSubsystemByName("vfm_dynamics").kernels
    return (ran, states.FindLog(context).sample_times(), states.FindLog(context).data().T,
            shafts.FindLog(context).data()[0])


@pytest.mark.parametrize("fidelity, seconds", [("cycle", 3.0), ("averaged", 4.0)])
def test_compiled_and_python_kernels_give_the_same_trajectory(scenario, fidelity, seconds):
    """The card, spinning at first, under a 50 % duty pulse train while the shaft slews a
    quarter turn, until it has slid off the contact: stick (at rest between pulses), slip,
    flight phases (the cycle model's normal force exceeds the load), the steering loop and
    a drop, the same to 1e-9 relative in both kernels."""
    pytest.importorskip("numba")
    scenario.object.name = "card"
    scenario.simulation.fidelity = fidelity
    scenario.initial_state.r_m = 0.002
    scenario.initial_state.psidot_rad_s = 0.5
    compiled = run_station(scenario, "compiled", seconds)
    python = run_station(scenario, "python", seconds)
    assert (compiled[0], python[0]) == ("compiled", "python")
    times, states, shaft = compiled[1:]
    assert times == pytest.approx(python[1])
    assert states == pytest.approx(python[2], rel=1e-9, abs=1e-15)
    assert shaft == pytest.approx(python[3], rel=1e-9, abs=1e-15)
    # What the run went through.
    card = thin_object_from_params(scenario.object)
    contact = [object_has_contact(card, s) for s in states]
    assert contact[0] and not contact[-1]  # dropped
    on = states[: contact.index(False)]
    assert np.max(on[:, 0]) > 0.005  # slipped
    # Stuck between pulses: at rest but for the shaft's last creep, which the patch's
    # torsional stick passes on to psidot.
    assert np.any(np.all(np.abs(on[:, 3:]) < 1e-6, axis=1))
    assert shaft[0] == 0.0 and abs(shaft[-1] - math.pi / 2) < math.radians(2)  # slewed
    erm = scenario.erm
    rotor = 2 * math.pi * FREQUENCY_HZ * (1 - math.exp(-DUTY * PULSE_PERIOD_S
                                                        / erm.spin_up_time_constant_s))
    law = CycleContactLaw(card, scenario.contact, scenario.simulation.cycle_time_step_s)
    assert law.normal_load(0.0, -erm.normal_force_ratio * erm.eccentric_moment_kg_m
                           * rotor ** 2) == 0.0  # flight


@pytest.mark.parametrize("amplitude_ratio, lateral_force", [(0.9, 0.0), (3.0, 0.01)])
def test_the_calibration_probe_runs_alike_compiled_and_interpreted(scenario, amplitude_ratio,
                                                                   lateral_force):
    """The averaged model's calibration run (vfm_drake.physics.averaged_calibration), with
    flight phases at a = 3."""
    pytest.importorskip("numba")
    runs = [mean_velocity_in_similarity_units(
        amplitude_ratio, scenario.contact, scenario.erm, lateral_force=lateral_force,
        cycles=30, steps_per_cycle=100.5, kernels=kernels) for kernels in ("compiled", "python")]
    assert runs[0][0] > 0.0
    assert runs[0] == pytest.approx(runs[1], rel=1e-9, abs=1e-15)


def test_the_kernels_hypot_is_cpythons_interpreted_and_compiled():
    """math.hypot is correctly rounded, C's hypot (numba's) is not: the kernels' port of
    CPython's gives the same bits over 18 decades and at the special values."""
    numba = pytest.importorskip("numba")
    rng = np.random.default_rng(0)
    x = rng.normal(size=20000) * 10.0 ** rng.uniform(-300, 300, 20000)
    y = x * rng.normal(size=20000) * 10.0 ** rng.uniform(-9, 9, 20000)
    special = [0.0, -0.0, 3e-3, math.inf, -math.inf, math.nan]
    pairs = [*zip(x.tolist(), y.tolist()), *((a, b) for a in special for b in special)]
    jit.load_numba()  # registers the port
    compiled = numba.njit(lambda a, b: jit.hypot(a, b))
    for a, b in pairs:
        expected = repr(math.hypot(a, b))
        assert (repr(jit.cpython_hypot(a, b)), repr(compiled(a, b))) == (expected, expected)


PROGRAM = """
import sys
{prelude}
from vfm_drake.config import load_scenario
from vfm_drake.experiments.open_loop import simulate_open_loop
from vfm_drake.station import make_simulation_station

for kernels in ("compiled", "python"):
    scenario = load_scenario()
    scenario.simulation.fidelity = "averaged"
    scenario.simulation.kernels = kernels
    ran = make_simulation_station(scenario).GetSubsystemByName("vfm_dynamics").kernels
    result = simulate_open_loop(scenario=scenario, frequency_hz=240.0, seconds=0.5,
                                alpha_rad=0.0)
    print(kernels, ran, repr(float(result.states[-1, 0])))
"""


def run_program(prelude="", **environment):
    """PROGRAM in a fresh interpreter: its stdout lines and its stderr lines."""
    env = {**os.environ, "PYTHONPATH": REPOSITORY, **environment}
    done = subprocess.run([sys.executable, "-c", PROGRAM.format(prelude=prelude)], env=env,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return done.stdout.split("\n")[:-1], done.stderr.split("\n")[:-1]


def assert_both_ran(lines, compiled_runs):
    """Both runs moved the disk alike; the 'compiled' one ran compiled_runs kernels."""
    (asked_c, ran_c, r_c), (asked_p, ran_p, r_p) = (line.split() for line in lines)
    assert (asked_c, ran_c, asked_p, ran_p) == ("compiled", compiled_runs, "python", "python")
    assert float(r_c) == float(r_p) > 1e-3


def unwritable_directory(tmp_path):
    """A directory nobody can create, root included: its parent is a regular file."""
    (tmp_path / "file").write_text("")
    return str(tmp_path / "file" / "numba-cache")


def test_without_numba_the_python_kernels_run_after_one_line(tmp_path):
    lines, errors = run_program("sys.modules['numba'] = None  # import numba fails")
    assert_both_ran(lines, "python")
    assert len(errors) == 1 and errors[0].startswith("vfm_drake: numba is not importable")


def test_an_unwritable_numba_cache_dir_is_named_in_one_line(tmp_path):
    """numba then caches in the package's __pycache__ or the user's cache directory, if
    it can write one of them, and the line says where."""
    pytest.importorskip("numba")
    lines, errors = run_program(NUMBA_CACHE_DIR=unwritable_directory(tmp_path))
    assert_both_ran(lines, "compiled")
    assert len(errors) == 1 and errors[0].startswith("vfm_drake: ")
    assert "NUMBA_CACHE_DIR" in errors[0] and "not writable" in errors[0]


def test_with_no_writable_cache_the_kernels_compile_in_memory(tmp_path):
    """numba told to use only NUMBA_CACHE_DIR, which cannot be written: a machine where
    numba's cache cannot be written anywhere."""
    pytest.importorskip("numba")
    lines, errors = run_program(NUMBA_CACHE_DIR=unwritable_directory(tmp_path),
                                NUMBA_CACHE_LOCATOR_CLASSES="UserProvidedCacheLocator")
    assert_both_ran(lines, "compiled")
    assert len(errors) == 1 and errors[0].startswith("vfm_drake: numba cannot write a cache")


def test_a_kernel_marked_after_numba_was_loaded_is_registered_too():
    """A module imported after the first compiled kernel (say the calibration's, after a
    run's) adds jitable kernels: loading numba again registers them (the fuzz run found
    this raising UnboundLocalError inside load_numba)."""
    from vfm_drake.physics import jit

    if jit.load_numba() is None:
        pytest.skip("numba is not importable here")

    @jit.jitable
    def late_kernel(x):
        return 2.0 * x

    assert jit.load_numba() is not None
    assert late_kernel._vfm_registered
