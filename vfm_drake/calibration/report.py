"""What identification writes: the fitted scenario YAML and the figure of the fit."""

from __future__ import annotations

import math

from matplotlib.figure import Figure
from pydrake.common.yaml import yaml_dump_typed

from vfm_drake.io import write_text


def write_fitted_scenario(path: str, result, log_path: str) -> None:
    """The whole fitted scenario as YAML (``--scenario`` of any command), atomically,
    headed by comments giving the log, each estimate with its 95 % interval and the
    flat directions."""
    lines = [f"# Fitted by 'vfm-drake identify' to {log_path}:"]
    for e in result.estimates:
        lines.append(f"#   {e.field} = {e.value:.6g} (95 % {e.low:.4g} .. {e.high:.4g}; "
                     f"started at {e.start:.4g})")
    lines.append(f"#   (the pose estimates' delay: {1e3 * result.delay.value:.1f} ms, not a "
                 "scenario field)")
    for flat in result.flat_directions:
        lines.append("#   flat direction (the log cannot tell apart): " + ", ".join(
            f"{w:+.2f} {f}" for f, w in flat["weights"].items())
            + f" (95 % +- {100 * flat['interval_95']:.0f} %)")
    write_text(path, "\n".join(lines) + "\n" + yaml_dump_typed(result.scenario))


def fit_figure(result, *, title: str) -> Figure:
    """Measured against predicted, segment after segment on one time axis: x and y [mm]
    and psi [deg], the measurements as dots, the starting parameters' prediction dashed
    and the fitted one solid; each segment's fitted RMS in the camera's sigmas above it."""
    fig = Figure(figsize=(13, 8.5), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    labels = ("x [mm]", "y [mm]", "psi [deg]")
    offset = 0.0
    for (segment, start, fitted), row in zip(result.predictions, result.segments):
        t = offset + segment.times
        for k, ax in enumerate(axes):
            scale = 1e3 if k < 2 else 180.0 / math.pi
            ax.plot(t, scale * segment.poses[:, k], ".", ms=1.5, color="#4e79a7",
                    label="measured" if offset == 0.0 else None)
            ax.plot(t, scale * start[:, k], "--", lw=1.0, color="#bab0ac",
                    label="starting parameters" if offset == 0.0 else None)
            ax.plot(t, scale * fitted[:, k], "-", lw=1.2, color="#e15759",
                    label="fitted" if offset == 0.0 else None)
        axes[0].text(offset + 0.5 * segment.duration_s, 1.0, f"{row['rms_fitted']:.2f}",
                     transform=axes[0].get_xaxis_transform(), ha="center", va="bottom",
                     fontsize=7)
        for ax in axes:
            ax.axvline(offset, color="#dddddd", lw=0.8)
        offset += segment.duration_s + 0.2
    for ax, label in zip(axes, labels):
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8, ncols=3)
    axes[-1].set_xlabel("time in the fitted segments, one after the other [s]")
    fig.suptitle(title, fontsize=10)
    return fig


def estimates_text(result) -> str:
    """One line per estimate, then the flat directions."""
    lines = [f"{e.field} = {e.value:.4g} +- {1.96 * e.sigma:.2g} (95 %; started at "
             f"{e.start:.4g})" for e in result.estimates]
    d = result.delay
    lines.append(f"pose delay = {1e3 * d.value:.1f} +- {1.96e3 * d.sigma:.1f} ms (95 %)")
    lines += ["flat direction: " + ", ".join(f"{w:+.2f} {f}" for f, w in
                                             flat["weights"].items())
              + f" (95 % +- {100 * flat['interval_95']:.0f} %)"
              for flat in result.flat_directions]
    return "\n".join(lines)

