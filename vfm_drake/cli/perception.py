"""``perception-check``: the rendered camera and the ArUco estimator over random poses."""

from __future__ import annotations

from vfm_drake.cli import arguments as a
from vfm_drake.cli import reporting as out
from vfm_drake.errors import InputError


def cmd_perception_check(args) -> int:
    """Renders N random poses (the COM within the survey radius, 75 mm, of the contact,
    the contact on the object, the marker in view) with the scenario's camera and image
    degradation, estimates each with the ArUco estimator, and reports the detections,
    the COM position error [mm], the orientation error [deg] (mean, std, max) and the
    render and estimate milliseconds per frame."""
    from vfm_drake.experiments.perception_check import perception_check

    a.check_count(args.frames, "--frames", high=100000)
    if args.save_frame is not None and not args.save_frame.lower().endswith(".png"):
        raise InputError(f"--save-frame {args.save_frame} is not allowed: must end in .png")
    out.check_outputs(args)
    scenario = a.scenario_from_args(args)
    result = perception_check(scenario=scenario, frames=args.frames, seed=args.seed or 0,
                              save_frame=args.save_frame,
                              progress=out.progress_printer(args))
    pos, ori = result["position_error_mm"], result["orientation_error_deg"]
    ms = result["ms_per_frame"]
    text = (f"{scenario.object.name}: marker detected in {result['detected']} of "
            f"{result['frames']} frames")
    if result["detected"]:
        text += (f"; position error {pos['mean']:.2f} +- {pos['std']:.2f} mm (max "
                 f"{pos['max']:.2f}), orientation error {ori['mean']:.2f} +- "
                 f"{ori['std']:.2f} deg (max {ori['max']:.2f})")
    return out.report(args, text + f"; {ms['render']:.1f} ms render, {ms['estimate']:.1f} "
                                   "ms estimate per frame", scenario=scenario,
                      data={"object": scenario.object.name, **result, "seed": args.seed or 0})


def register(sub) -> None:
    p = a.command(sub, "perception-check", cmd_perception_check,
                  help="accuracy and speed of the rendered camera and ArUco estimator")
    a.add_object(p)
    p.add_argument("--frames", type=int, default=200, metavar="N",
                   help="number of random poses (default 200)")
    a.add_seed(p, "seed of the poses")
    p.add_argument("--save-frame", metavar="FILE.png", default=None,
                   help="write the first rendered frame as a PNG")
    a.add_scenario(p)
    a.add_outputs(p)
