"""``cyclic-radius``: where the cyclic motion's circle holds for an object, from the drift
field under theta = pi (vfm_drake.physics.cyclic_radius)."""

from __future__ import annotations

from vfm_drake.cli import arguments as a
from vfm_drake.cli import reporting as out

CSV_FIELDS = ("r_mm", "drift_mm_s")


def cmd_cyclic_radius(args) -> int:
    """r*, r_s, the outline's cap and r_c (what ``controller.cyclic_radius_m: auto``
    uses) for the object at omega_o, the drift profile, and the omega_o band that puts
    r* inside the outline."""
    from vfm_drake.config.cyclic_radius import drift_field_summary

    out.check_outputs(args)
    scenario = a.scenario_from_args(args)
    s = drift_field_summary(scenario)
    rows = [{"r_mm": 1e3 * p["r_m"], "drift_mm_s": 1e3 * p["drift_m_s"]}
            for p in s["profile"]]
    low, high = s["circle_band_hz"]
    text = "\n".join([
        f"{s['object']} at {s['frequency_hz']:g} Hz: r* {1e3 * s['r_star_m']:.2f} mm, r_s "
        f"{1e3 * s['slip_radius_m']:.2f} mm, outline cap {1e3 * s['outline_limit_m']:.2f} mm;"
        f" the circle at {1e3 * s['circle_radius_m']:.2f} mm "
        + ("holds" if s["circle_holds"] else "does not hold (the paper's transient instead)"),
        f"r_c (auto) {1e3 * s['cyclic_radius_m']:.2f} mm, drift there under theta = pi "
        f"{1e3 * s['drift_at_r_c_m_s']:+.3f} mm/s",
        f"r* inside the outline for omega_o from {low:.0f} Hz (r* = 0) to {high:.0f} Hz "
        "(r* at the cap)",
        "   r [mm]  drift under theta = pi [mm/s], positive outward",
        *(f"  {row['r_mm']:7.2f}  {row['drift_mm_s']:+9.3f}" for row in rows[::6])])
    return out.report(args, text, data=s, scenario=scenario, rows=rows, fields=CSV_FIELDS,
                      figure=lambda: plot_drift(s))


def plot_drift(summary: dict):
    """The radial drift under theta = pi against r, r*, r_s and r_c marked, as a Figure."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7, 4), constrained_layout=True)
    FigureCanvasAgg(fig)
    axis = fig.subplots()
    r = [1e3 * p["r_m"] for p in summary["profile"]]
    axis.plot(r, [1e3 * p["drift_m_s"] for p in summary["profile"]], "-", label="drift")
    axis.axhline(0.0, color="grey", lw=0.8)
    for key, name, style in (("r_star_m", "r*", "--"), ("slip_radius_m", "r_s", ":"),
                             ("cyclic_radius_m", "r_c", "-.")):
        value = 1e3 * summary[key]
        if 0.0 <= value <= r[-1]:
            axis.axvline(value, ls=style, color="k", label=f"{name} = {value:.2f} mm")
    axis.set_xlabel("COM distance from the contact r [mm]")
    axis.set_ylabel("radial drift under theta = pi [mm/s]")
    axis.set_title(f"{summary['object']} at {summary['frequency_hz']:g} Hz: the drift field "
                   "at rest")
    axis.grid(alpha=0.3)
    axis.legend()
    return fig


def register(sub) -> None:
    p = a.command(sub, "cyclic-radius", cmd_cyclic_radius,
                  help="where the cyclic motion's circle holds: r*, r_s, r_c and the drift")
    a.add_object(p)
    a.add_scenario(p)
    a.add_outputs(p, csv="the drift profile, one row per radius",
                  plot="the radial drift against r, r*, r_s and r_c marked")
