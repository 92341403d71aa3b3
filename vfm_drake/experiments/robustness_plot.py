"""The robustness study's figure: for each uncertain parameter, the success rate of its
bins (with the binomial standard error) above their mean position and orientation errors."""

from __future__ import annotations

import math

import numpy as np

# Parameters per row of the figure; each takes two panels, success above errors.
COLUMNS = 4


def plot_robustness(summary: dict, *, title: str):
    """A matplotlib Figure of ``summary`` (experiments.robustness.summarize_robustness):
    success [%] and errors [mm, deg] against each parameter, the parameters the success
    or the errors depend on most marked with their rank in their panel's title."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    parameters = summary["parameters"]
    rows = math.ceil(len(parameters) / COLUMNS)
    fig = Figure(figsize=(4.2 * COLUMNS, 5.2 * rows), constrained_layout=True)
    FigureCanvasAgg(fig)
    axes = fig.subplots(2 * rows, COLUMNS, squeeze=False)
    ranks = (("success", summary["success_depends_most_on"]),
             ("errors", summary["errors_depend_most_on"]))
    for i, (column, data) in enumerate(parameters.items()):
        success, errors = axes[2 * (i // COLUMNS), i % COLUMNS], axes[
            2 * (i // COLUMNS) + 1, i % COLUMNS]
        bins = [b for b in data["bins"] if b["trials"]]
        x = np.array([(b["low"] + b["high"]) / 2 for b in bins])
        rate = np.array([b["success_rate"] for b in bins])
        spread = np.sqrt(rate * (1 - rate) / np.array([b["trials"] for b in bins]))
        success.errorbar(x, 100 * rate, yerr=100 * spread, fmt="o-", capsize=3)
        success.set_ylim(0, 105)
        success.set_ylabel("success [%]")
        marks = [f"{what} #{ranked.index(column) + 1}" for what, ranked in ranks
                 if column in ranked]
        success.set_title(data["label"] + (f" ({', '.join(marks)})" if marks else ""),
                          fontsize=9)
        errors.plot(x, [b["position_error_mm"] for b in bins], "s-", color="tab:blue",
                    label="position [mm]")
        errors.plot(x, [b["orientation_error_deg"] for b in bins], "^--", color="tab:red",
                    label="orientation [deg]")
        errors.set_xlabel(data["label"], fontsize=9)
        errors.set_ylabel("mean error")
        errors.set_ylim(bottom=0)
        if i == 0:
            errors.legend(fontsize=8)
        for axis in (success, errors):
            axis.grid(alpha=0.3)
            if bins:
                axis.set_xlim(bins[0]["low"], bins[-1]["high"])
    fig.suptitle(f"{title}: success {100 * summary['success_rate']:.0f} % of "
                 f"{summary['trials']} trials; (success #n, errors #n): what depends on the "
                 "parameter beyond chance, n-th most")
    return fig
