"""Plots of a run and of a campaign: the axes a reader expects, goal dashed, phases shaded."""

import math

import cv2
import numpy as np
import pytest
from matplotlib.colors import to_rgba

from vfm_drake.cli import main
from vfm_drake.config.objects import get_object
from vfm_drake.visualization.plots import (
    phase_segments,
    plot_error_histograms,
    plot_state_trajectory,
    save_figure,
)

PHASES = [(0.0, 0.4, "move to com"), (0.4, 1.0, "rotate"), (1.0, 1.3, "move to com"),
          (1.3, 2.0, "move to goal")]


def _run(n=201):
    t = np.linspace(0.0, 2.0, n)
    states = np.column_stack([0.010 + 0.005 * t, 0.3 * t, 0.5 * t, np.zeros((n, 3))])
    return t, states


def _time_axes(fig):
    by_label = {ax.get_ylabel(): ax for ax in fig.axes}
    return by_label["r [mm]"], by_label["phi [deg]"], by_label["psi [deg]"], by_label["y [mm]"]


def test_state_plot_has_r_phi_psi_against_time_and_the_path():
    t, states = _run()
    fig = plot_state_trajectory(t, states, outline_B=get_object("card").outline_B)
    ax_r, ax_phi, ax_psi, ax_path = _time_axes(fig)
    assert ax_psi.get_xlabel() == "time [s]"
    assert ax_path.get_xlabel() == "x [mm]"
    # The curves are the state in display units: r in mm, angles in degrees.
    np.testing.assert_allclose(ax_r.lines[0].get_ydata(), 1e3 * states[:, 0])
    np.testing.assert_allclose(ax_psi.lines[0].get_ydata(), np.degrees(states[:, 2]))
    x, y = ax_path.lines[0].get_data()
    np.testing.assert_allclose(x[-1], 1e3 * states[-1, 0] * math.cos(states[-1, 1]))
    np.testing.assert_allclose(y[-1], 1e3 * states[-1, 0] * math.sin(states[-1, 1]))
    for ax in (ax_r, ax_phi, ax_psi):
        assert not ax.patches  # no phases given, none shaded


def test_goal_is_dashed_on_each_state_axis():
    t, states = _run()
    goal = (0.020, math.radians(45.0), math.radians(90.0))
    fig = plot_state_trajectory(t, states, goal=goal)
    for ax, value in zip(_time_axes(fig)[:3], (20.0, 45.0, 90.0)):
        dashed = [line for line in ax.lines if line.get_linestyle() == "--"]
        assert len(dashed) == 1
        np.testing.assert_allclose(dashed[0].get_ydata(), value)


def test_phases_are_shaded_one_colour_per_phase_and_named_in_the_legend():
    t, states = _run()
    fig = plot_state_trajectory(t, states, phases=PHASES)
    ax_r = _time_axes(fig)[0]
    for ax in _time_axes(fig)[:3]:
        spans = ax.patches
        assert len(spans) == len(PHASES)
        extents = sorted((p.get_x(), p.get_x() + p.get_width()) for p in spans)
        np.testing.assert_allclose(extents, [(a, b) for a, b, _ in PHASES])
        colours = {}
        for patch, (_, _, name) in zip(sorted(spans, key=lambda p: p.get_x()), PHASES):
            colours.setdefault(name, set()).add(to_rgba(patch.get_facecolor())[:3])
        assert all(len(c) == 1 for c in colours.values())
        assert len({next(iter(c)) for c in colours.values()}) == 3
    legend = [text.get_text() for text in ax_r.get_legend().get_texts()]
    assert {"move to com", "rotate", "move to goal"} <= set(legend)
    assert legend.count("move to com") == 1


def test_phase_segments_from_a_logged_phase_signal():
    import enum

    class Phase(enum.IntEnum):
        MOVE_TO_COM = 0
        ROTATE = 3

    t = np.arange(6) * 0.1
    segments = phase_segments(t, [0, 0, 3, 3, 3, 0], Phase)
    assert segments == [(0.0, pytest.approx(0.2), "move to com"),
                        (pytest.approx(0.2), pytest.approx(0.5), "rotate"),
                        (pytest.approx(0.5), pytest.approx(0.5), "move to com")]
    assert phase_segments(t[:2], [1, 1], {1: "kick"}) == [(0.0, 0.1, "kick")]


def test_error_histograms_have_labelled_axes_and_the_tolerance():
    rng = np.random.default_rng(0)
    fig = plot_error_histograms(
        {"position error [mm]": rng.random(40), "orientation error [deg]": rng.random(40)},
        tolerances={"position error [mm]": 1.0})
    position, orientation = fig.axes
    assert position.get_xlabel() == "position error [mm]"
    assert orientation.get_xlabel() == "orientation error [deg]"
    assert position.get_ylabel() == "trials"
    assert sum(p.get_height() for p in position.patches) == 40
    assert [line.get_xdata()[0] for line in position.lines] == [1.0]
    assert "n = 40" in position.get_title()


def test_save_figure_writes_a_png_atomically(tmp_path):
    t, states = _run()
    out = tmp_path / "run.png"
    save_figure(plot_state_trajectory(t, states, phases=PHASES), str(out))
    image = cv2.imread(str(out))
    assert image is not None and image.shape[0] > 400 and image.shape[1] > 800
    assert [p.name for p in tmp_path.iterdir()] == ["run.png"]
    plain = tmp_path / "plain"
    plain.write_bytes(b"")
    assert out.stat().st_mode & 0o777 == plain.stat().st_mode & 0o777  # like open() would


def test_simulate_plot_flag_writes_the_figure(tmp_path):
    out = tmp_path / "simulate.png"
    assert main(["simulate", "--object", "card", "--theta-deg", "0", "--frequency-hz", "240",
                 "--r0-mm", "5", "--seconds", "0.2", "--fidelity", "averaged",
                 "--plot", str(out), "--quiet"]) == 0
    assert cv2.imread(str(out)) is not None


def test_a_plot_into_a_missing_directory_is_one_line_exit_2(tmp_path, capsys):
    assert main(["simulate", "--theta-deg", "0", "--frequency-hz", "240", "--seconds", "0.1",
                 "--plot", str(tmp_path / "no" / "such.png")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--plot" in err[0]


def test_goal_angles_are_drawn_on_the_branch_the_run_ends_on():
    t, states = _run()
    states[:, 2] += 4 * math.pi  # two full turns: psi ends near 720 + 57 deg
    fig = plot_state_trajectory(t, states, goal=(0.02, 0.0, math.radians(60.0)))
    ax_psi = _time_axes(fig)[2]
    dashed = [line for line in ax_psi.lines if line.get_linestyle() == "--"]
    np.testing.assert_allclose(dashed[0].get_ydata(), 780.0)


def test_campaign_plot_flag_writes_the_error_histograms(tmp_path):
    out = tmp_path / "errors.png"
    assert main(["campaign", "--trials", "1", "--plot", str(out), "--quiet"]) == 0
    assert cv2.imread(str(out)) is not None
