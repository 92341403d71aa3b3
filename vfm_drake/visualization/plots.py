"""matplotlib figures of runs and campaigns, drawn from plain arrays.

Every function takes arrays (not systems or results), so a closed-loop run passes its
supervisor's phases the same way an open-loop run passes none. Figures are made with
matplotlib's object API on the Agg canvas: no display and no pyplot global state.

- ``plot_state_trajectory``: r, phi and psi against time, the goal dashed and the
  supervisor's phases shaded (the paper's state-trajectory figure), and the COM path in
  the plane of frame O.
- ``plot_error_histograms``: a campaign's final errors, one histogram per quantity.
- ``save_figure``: a PNG written atomically (vfm_drake.io).
"""

from __future__ import annotations

import io
import math
from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from vfm_drake.io import write_bytes

PHASE_COLOURS = ("#4e79a7", "#f28e2b", "#59a14f", "#e15759", "#76b7b2", "#edc948",
                 "#b07aa1", "#ff9da7", "#9c755f", "#bab0ac")


def _check_phases(phases):
    for start, end, name in phases:
        if not (math.isfinite(start) and math.isfinite(end) and end >= start):
            raise ValueError(f"phase {name!r}: needs finite t_start <= t_end, got "
                             f"({start}, {end})")


def plot_state_trajectory(times: np.ndarray, states: np.ndarray, *,
                          goal: Sequence[float] | None = None,
                          phases: Sequence[tuple[float, float, str]] = (),
                          outline_B: np.ndarray | None = None,
                          title: str | None = None) -> Figure:
    """The run's state against time and its COM path.

    Args:
        times: (N,) sample times [s].
        states: (N, >= 3) rows starting (r [m], phi [rad], psi [rad]) (object_state or
            estimated_state).
        goal: the goal (r [m], phi [rad], psi [rad]), drawn dashed (its angles on the 360 deg
            branch nearest the run's final angles), or None.
        phases: (t_start [s], t_end [s], name) segments, shaded on the time axes with one
            colour per distinct name (the supervisor's phases), or empty.
        outline_B: (M, 2) outline [m] in body frame B; drawn at the first (dotted) and last
            pose on the path axes when given, clipped to the view, which fits the path.
        title: the figure's title.

    Returns the Figure: axes ``r``, ``phi``, ``psi`` (shared time axis) on the left, the
    path (x, y in O, mm, equal aspect) on the right. phi is unwrapped so a circling COM
    reads as a line.
    """
    times = np.asarray(times, dtype=float)
    states = np.asarray(states, dtype=float)
    if states.ndim != 2 or states.shape[1] < 3 or len(states) != len(times):
        raise ValueError("states must have one row (r, phi, psi, ...) per time")
    _check_phases(phases)
    fig = Figure(figsize=(11, 6.5), layout="constrained")
    FigureCanvasAgg(fig)
    grid = fig.add_gridspec(3, 2, width_ratios=(1.6, 1))
    ax_r = fig.add_subplot(grid[0, 0])
    ax_phi = fig.add_subplot(grid[1, 0], sharex=ax_r)
    ax_psi = fig.add_subplot(grid[2, 0], sharex=ax_r)
    ax_path = fig.add_subplot(grid[:, 1])
    r_mm = 1e3 * states[:, 0]
    phi_deg = np.degrees(np.unwrap(states[:, 1]))
    psi_deg = np.degrees(states[:, 2])
    # Each axis spans at least 1 mm or 2 deg, so round-off never reads as a trend.
    series = ((ax_r, r_mm, "r [mm]", 1.0), (ax_phi, phi_deg, "phi [deg]", 2.0),
              (ax_psi, psi_deg, "psi [deg]", 2.0))
    goal_values = None
    if goal is not None:
        # Angles are continuous (phi unwrapped, psi as integrated): draw each goal angle on
        # the 360 deg branch nearest the final value, where the run ends up comparing them.
        goal_values = [1e3 * goal[0]]
        for final, target in ((phi_deg[-1], math.degrees(goal[1])),
                              (psi_deg[-1], math.degrees(goal[2]))):
            goal_values.append(target + 360.0 * round((final - target) / 360.0))
    colours = {}
    for name in dict.fromkeys(name for _, _, name in phases):
        colours[name] = PHASE_COLOURS[len(colours) % len(PHASE_COLOURS)]
    for k, (ax, values, label, min_span) in enumerate(series):
        labelled = set()
        for start, end, name in phases:
            ax.axvspan(start, end, color=colours[name], alpha=0.18, linewidth=0,
                       label=name if k == 0 and name not in labelled else None)
            labelled.add(name)
        ax.plot(times, values, color="black", linewidth=1.2, label="state")
        if goal_values is not None:
            ax.axhline(goal_values[k], color="tab:green", linestyle="--", linewidth=1.2,
                       label="goal")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        ax.ticklabel_format(axis="y", useOffset=False)
        shown = values if goal_values is None else np.append(values, goal_values[k])
        low, high = float(np.min(shown)), float(np.max(shown))
        if high - low < min_span:
            middle = 0.5 * (low + high)
            ax.set_ylim(middle - 0.5 * min_span, middle + 0.5 * min_span)
    ax_psi.set_xlabel("time [s]")
    for ax in (ax_r, ax_phi):
        ax.tick_params(labelbottom=False)
    if phases or goal is not None:
        ax_r.legend(loc="best", fontsize="small", ncol=2)

    x_mm = r_mm * np.cos(states[:, 1])
    y_mm = r_mm * np.sin(states[:, 1])
    ax_path.plot(x_mm, y_mm, color="tab:blue", linewidth=1.5, label="COM path")
    ax_path.plot(x_mm[:1], y_mm[:1], "o", color="tab:blue", label="start")
    ax_path.plot(x_mm[-1:], y_mm[-1:], "s", color="tab:blue", label="end")
    ax_path.plot([0], [0], "+", color="tab:red", markersize=12, label="contact O")
    if outline_B is not None:
        for row, style in ((states[0], ":"), (states[-1], "-")):
            ax_path.plot(*_outline_mm(outline_B, row), color="tab:orange", linestyle=style,
                         linewidth=1.0)
    if goal is not None:
        gx, gy = 1e3 * goal[0] * math.cos(goal[1]), 1e3 * goal[0] * math.sin(goal[1])
        ax_path.plot([gx], [gy], "*", color="tab:green", markersize=12, label="goal")
        if outline_B is not None:
            ax_path.plot(*_outline_mm(outline_B, goal), color="tab:green", linestyle="--",
                         linewidth=1.0)
    ax_path.set_xlabel("x [mm]")
    ax_path.set_ylabel("y [mm]")
    # The view fits the path, O and the goal; a large outline is clipped to its edges there.
    xs, ys = np.append(x_mm, 0.0), np.append(y_mm, 0.0)
    if goal is not None:
        xs, ys = np.append(xs, gx), np.append(ys, gy)
    half = 0.5 * max(np.ptp(xs), np.ptp(ys)) + max(5.0, 0.15 * max(np.ptp(xs), np.ptp(ys)))
    centre_x, centre_y = 0.5 * (xs.min() + xs.max()), 0.5 * (ys.min() + ys.max())
    ax_path.set_xlim(centre_x - half, centre_x + half)
    ax_path.set_ylim(centre_y - half, centre_y + half)
    ax_path.set_aspect("equal", adjustable="box")
    ax_path.grid(True, alpha=0.3)
    ax_path.legend(loc="best", fontsize="small")
    ax_path.set_title("COM path in frame O")
    if title:
        fig.suptitle(title)
    return fig


def _outline_mm(outline_B: np.ndarray, pose) -> tuple[np.ndarray, np.ndarray]:
    r, phi, psi = pose[:3]
    c, s = math.cos(psi), math.sin(psi)
    closed = np.vstack([outline_B, outline_B[:1]])
    x = r * math.cos(phi) + c * closed[:, 0] - s * closed[:, 1]
    y = r * math.sin(phi) + s * closed[:, 0] + c * closed[:, 1]
    return 1e3 * x, 1e3 * y


def plot_error_histograms(errors: Mapping[str, np.ndarray], *, bins: int = 20,
                          tolerances: Mapping[str, float] | None = None,
                          title: str | None = None) -> Figure:
    """One histogram per error of a campaign.

    Args:
        errors: axis label (with its unit, e.g. ``"position error [mm]"``) -> (K,) values,
            one per trial.
        bins: bins per histogram.
        tolerances: label -> value drawn as a dashed vertical line (e.g. eps_r, eps_psi).
        title: the figure's title.

    Each panel's title gives the trial count, mean and standard deviation.
    """
    if not errors:
        raise ValueError("errors is empty")
    fig = Figure(figsize=(4.5 * len(errors), 3.8), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, len(errors), squeeze=False)[0]
    for ax, (label, values) in zip(axes, errors.items()):
        values = np.asarray(values, dtype=float)
        values = values[np.isfinite(values)]
        ax.hist(values, bins=bins, color="tab:blue", alpha=0.8, edgecolor="white")
        if tolerances and label in tolerances:
            ax.axvline(tolerances[label], color="tab:red", linestyle="--",
                       label="tolerance")
            ax.legend(loc="best", fontsize="small")
        ax.set_xlabel(label)
        ax.set_ylabel("trials")
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))
        if len(values):
            ax.set_title(f"n = {len(values)}, mean {values.mean():.3g}, "
                         f"sd {values.std():.3g}", fontsize="medium")
        ax.grid(True, alpha=0.3)
    if title:
        fig.suptitle(title)
    return fig


def save_figure(fig: Figure, path: str, *, dpi: int = 110) -> None:
    """Writes ``fig`` as a PNG atomically (vfm_drake.io), so a reader never sees half a
    file and an existing file survives a failure."""
    png = io.BytesIO()
    fig.savefig(png, format="png", dpi=dpi)
    write_bytes(path, png.getvalue())


def phase_segments(times: np.ndarray, phase_log: np.ndarray, names) -> list[tuple]:
    """(t_start, t_end, name) segments from a sampled phase signal (e.g. the supervisor's
    ``phase`` output logged with ``times``): runs of equal values merged, each ending where
    the next begins and the last at times[-1]. ``names`` maps a phase value to its name
    (a dict, or a callable such as an IntEnum class)."""
    times = np.asarray(times, dtype=float)
    values = np.asarray(phase_log).reshape(-1)
    if len(values) != len(times):
        raise ValueError("phase_log needs one value per time")
    name_of = names.__getitem__ if isinstance(names, Mapping) else names
    segments = []
    start = 0
    for k in range(1, len(values) + 1):
        if k == len(values) or values[k] != values[start]:
            end_time = times[k] if k < len(values) else times[-1]
            segments.append((float(times[start]), float(end_time),
                             str(_phase_name(name_of(int(values[start]))))))
            start = k
    return segments


def _phase_name(phase) -> str:
    name = getattr(phase, "name", phase)
    return str(name).lower().replace("_", " ")
