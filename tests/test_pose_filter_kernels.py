"""PoseFilter's compiled kernels (simulation.kernels: compiled) against the interpreted
reference (python): the same estimates over a closed-loop trial's frames and commands,
through marker loss, gating, a restart and the motor on and off; and the filter still
running, interpreted, where numba is missing."""

import dataclasses as dc
import math
import os
import subprocess
import sys

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import LogVectorOutput

from vfm_drake.config import load_scenario
from vfm_drake.config.cyclic_radius import resolve_cyclic_radius, shaft_drift_speed
from vfm_drake.control.controller import make_controller
from vfm_drake.estimation import add_pose_estimator
from vfm_drake.estimation.pose_filter import PoseFilter
from vfm_drake.estimation.pose_filter_params import pose_filter_params
from vfm_drake.station import make_simulation_station

REPOSITORY = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SECONDS = 12.0
LOSS_S = (3.0, 5.5)  # no frame captured in here: long enough for the output to go invalid
OUTLIERS = ((2.0, (0.004, 0.0, 0.0)), (2.5, (0.0, 0.0, 0.2)))  # (capture [s], offset)
JUMP_S = 8.0  # from here on the frames are 5 mm further along x: rejected, then a restart
_INPUTS = ("estimated_state", "measurement_valid", "measurement_time")
_OUTPUTS = ("estimate", "covariance", "estimated_state", "rejected_frames")


class FrameTamper(LeafSystem):
    """The estimator's frames (r, phi, psi; valid; capture time) passed through with the
    marker lost over LOSS_S, the OUTLIERS' frames offset and the JUMP_S jump."""

    def __init__(self):
        LeafSystem.__init__(self)
        self._inputs = [self.DeclareVectorInputPort(name, size)
                        for name, size in zip(_INPUTS, (3, 1, 1))]
        self.DeclareVectorOutputPort("estimated_state", 3, self._calc_state)
        self.DeclareVectorOutputPort("measurement_valid", 1, self._calc_valid)
        self.DeclareVectorOutputPort("measurement_time", 1, self._calc_time)

    def _capture(self, context):
        return self._inputs[2].Eval(context)[0]

    def _calc_state(self, context, output):
        r, phi, psi = self._inputs[0].Eval(context)
        t = self._capture(context)
        offset = np.array([0.005 if t >= JUMP_S else 0.0, 0.0, 0.0])
        for when, extra in OUTLIERS:
            if abs(t - when) < 0.5 / 60.0:
                offset += extra
        x, y = r * math.cos(phi) + offset[0], r * math.sin(phi) + offset[1]
        output.SetFromVector([math.hypot(x, y), math.atan2(y, x), psi + offset[2]])

    def _calc_valid(self, context, output):
        lost = LOSS_S[0] <= self._capture(context) < LOSS_S[1]
        output.SetFromVector([0.0 if lost else self._inputs[1].Eval(context)[0]])

    def _calc_time(self, context, output):
        output.SetFromVector([self._capture(context)])


@pytest.fixture(scope="module")
def listened():
    """A closed-loop trial (averaged model) with two more PoseFilters listening, compiled
    and interpreted, to its estimator's frames through FrameTamper and to its supervisor's
    motor command and shaft: their outputs, the motor command and the trial's own
    filter's estimate (of the untampered frames) every 5 ms."""
    pytest.importorskip("numba")
    scenario = resolve_cyclic_radius(load_scenario())
    scenario.simulation = dc.replace(scenario.simulation, fidelity="averaged")
    builder = DiagramBuilder()
    station = builder.AddSystem(make_simulation_station(scenario))
    estimator = add_pose_estimator(builder, station, scenario)
    controller = make_controller(builder, station=station, estimator=estimator,
                                 params=scenario.controller, goal=(0.012, 1.0, 0.5),
                                 camera=scenario.camera, erm=scenario.erm,
                                 drift_speed=shaft_drift_speed(scenario))
    tamper = builder.AddSystem(FrameTamper())
    for name in _INPUTS:
        builder.Connect(estimator.GetOutputPort(name), tamper.GetInputPort(name))
    params = pose_filter_params(scenario.camera, scenario.erm, spin_sigma_bound_rad_s=(
        0.5 * scenario.controller.settle_rate_rad_s))
    period = 0.005
    logs = {"motor": LogVectorOutput(controller.supervisor.GetOutputPort("motor_command"),
                                     builder, period),
            "own": LogVectorOutput(controller.pose_filter.GetOutputPort("estimate"), builder,
                                   period)}
    filters = {}
    for kernels in ("compiled", "python"):
        listener = builder.AddSystem(PoseFilter(params, scenario.camera.frame_rate_hz,
                                                shaft_drift_speed(scenario), kernels=kernels))
        filters[kernels] = listener.kernels
        for name in _INPUTS:
            builder.Connect(tamper.GetOutputPort(name), listener.GetInputPort(name))
        for name, source in (("motor_command", controller.supervisor),
                             ("steering_angle_measured", station)):
            builder.Connect(source.GetOutputPort(name), listener.GetInputPort(name))
        for name in _OUTPUTS:
            logs[kernels, name] = LogVectorOutput(listener.GetOutputPort(name), builder,
                                                  period)
    simulator = Simulator(builder.Build())
    simulator.AdvanceTo(SECONDS)
    context = simulator.get_context()
    return filters, {key: log.FindLog(context).data().T for key, log in logs.items()}


def test_compiled_and_python_filters_give_the_same_estimates(listened):
    """Every output of the two filters alike to 1e-9 relative, at 200 Hz over the trial."""
    filters, logs = listened
    assert filters == {"compiled": "compiled", "python": "python"}
    for name in _OUTPUTS:
        np.testing.assert_allclose(logs["compiled", name], logs["python", name], rtol=1e-9,
                                   atol=1e-15, err_msg=name)


def test_the_listened_trial_went_through_loss_gating_restart_and_the_motor(listened):
    """The comparison covered what the kernels branch on: the motor commanded off and on
    (a drive started), the output valid, then invalid in the marker loss and valid again,
    the outliers rejected and the jump's rejections ending in a restart: the spin unknown
    after it, known before, and the estimate 5 mm along x from the trial's own filter's
    (which the gate alone would never let it reach)."""
    _, logs = listened
    times = np.arange(len(logs["motor"])) * 0.005
    frequency = logs["motor"][:, 0]
    assert np.any(frequency == 0.0) and np.any(frequency > 0.0)
    assert np.any(np.diff((frequency > 0.0).astype(int)) == 1)  # on after off
    estimate = logs["compiled", "estimate"]
    valid = estimate[:, 6]
    assert valid[times < LOSS_S[0]].max() == 1.0
    assert valid[(times > LOSS_S[0]) & (times < LOSS_S[1] + 0.1)].min() == 0.0
    assert valid[(times > LOSS_S[1] + 0.5) & (times < JUMP_S)].min() == 1.0
    rejected = logs["compiled", "rejected_frames"][:, 0]
    assert rejected[times < JUMP_S].max() >= len(OUTLIERS)
    assert rejected[-1] >= len(OUTLIERS) + 6
    spin = estimate[:, 5]
    assert np.all(np.isfinite(spin[(times > JUMP_S - 0.5) & (times < JUMP_S)]))
    assert np.any(np.isnan(spin[(times > JUMP_S) & (times < JUMP_S + 0.5)]))
    offset = (estimate - logs["own"])[times > JUMP_S + 0.5, 0]
    assert np.mean(offset) == pytest.approx(0.005, abs=0.001)


def test_a_bad_kernels_name_is_refused():
    with pytest.raises(ValueError, match="kernels = 'fast' is not allowed"):
        PoseFilter(pose_filter_params(load_scenario().camera), 60.0, kernels="fast")


def filter_kernels_in_a_fresh_process(prelude="", **environment):
    """The kernels a PoseFilter asked for compiled ones runs in a fresh interpreter after
    ``prelude``, and the lines it wrote on stderr."""
    program = (f"import sys; {prelude}\n"
               "from vfm_drake.estimation.pose_filter import PoseFilter, PoseFilterParams\n"
               "print(PoseFilter(PoseFilterParams(), 60.0).kernels)\n")
    done = subprocess.run([sys.executable, "-c", program], capture_output=True, text=True,
                          env={**os.environ, "PYTHONPATH": REPOSITORY, **environment},
                          timeout=300)
    assert done.returncode == 0, done.stderr
    return done.stdout.split(), done.stderr.split("\n")[:-1]


def test_without_numba_the_filter_runs_interpreted_after_one_line():
    ran, errors = filter_kernels_in_a_fresh_process("sys.modules['numba'] = None")
    assert ran == ["python"]
    assert len(errors) == 1 and errors[0].startswith("vfm_drake: numba is not importable")


def test_with_no_writable_cache_the_filter_compiles_in_memory(tmp_path):
    """numba told to cache only in NUMBA_CACHE_DIR, a directory nobody can create (its
    parent is a file): the filter still runs compiled, after one line saying so."""
    pytest.importorskip("numba")
    (tmp_path / "file").write_text("")
    ran, errors = filter_kernels_in_a_fresh_process(
        NUMBA_CACHE_DIR=str(tmp_path / "file" / "numba-cache"),
        NUMBA_CACHE_LOCATOR_CLASSES="UserProvidedCacheLocator")
    assert ran == ["compiled"]
    assert len(errors) == 1 and errors[0].startswith("vfm_drake: numba cannot write a cache")
