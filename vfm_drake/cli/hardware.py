"""Hardware commands: ``driver`` (LCM to the firmware's CAN bus), ``sil`` (the simulation
behind the hardware's LCM channels) and ``camera`` (a camera's frames on LCM)."""

from __future__ import annotations

import math

from vfm_drake.cli import arguments as a
from vfm_drake.cli import reporting as out
from vfm_drake.errors import InputError


def _ready(command: str):
    """The line a process waiting for this one reads once it runs."""
    return lambda: print(f"vfm-drake {command}: running", flush=True)


def cmd_driver(args) -> int:
    """Homes and starts the VFM, forwards VFM_COMMAND to its CAN bus and publishes
    VFM_STATUS at 200 Hz until SIGINT or SIGTERM, then stops it. Without a fresh command
    for 100 ms, or a reply for 100 ms, the vibration goes off. --can-interface virtual
    runs a firmware emulator in this process on the virtual channel. The scenario gives
    the emulator's steering parameters."""
    from vfm_drake.hardware.driver import run_driver

    if not args.can_channel:
        raise InputError("--can-channel '' is not allowed: must name the interface "
                         "(e.g. can0) or the virtual channel")
    a.check_positive(args.seconds, "--seconds")
    out.check_outputs(args)
    scenario = a.scenario_from_args(args)
    summary = run_driver(can_interface=args.can_interface, can_channel=args.can_channel,
                         lcm_url=a.lcm_url_from_arg(args.lcm_url), steering=scenario.steering,
                         home=not args.no_home, duration_s=args.seconds,
                         log_file=args.log or "", ready=_ready("driver"))
    return out.report(args, f"driver stopped after {summary['seconds']:.1f} s: "
                            f"{summary['statuses_published']} statuses "
                            f"({summary['status_rate_hz']:.0f} Hz), fault flags "
                            f"{summary['fault_flags']}", data=summary)


def cmd_sil(args) -> int:
    """Software in the loop: simulates the VFM (rendered camera) paced to the wall
    clock, applying VFM_COMMAND and publishing VFM_STATUS (100 Hz) and VFM_CAMERA, until
    SIGINT or SIGTERM; reports the true final state."""
    from vfm_drake.config import InitialState
    from vfm_drake.hardware.sil import run_sil
    from vfm_drake.trial import shaft_towards_contact

    start = a.pose_from_arg(args.start, "--start")
    a.check_positive(args.seconds, "--seconds")
    out.check_outputs(args)
    scenario = a.scenario_from_args(args, initial_state=shaft_towards_contact(InitialState(
        r_m=start[0], phi_rad=start[1], psi_rad=start[2])))
    scenario.camera.mode = "rendered"  # what the SIL publishes (and reports in params)
    summary = run_sil(scenario=scenario, lcm_url=a.lcm_url_from_arg(args.lcm_url),
                      duration_s=args.seconds, log_file=args.log or "", ready=_ready("sil"))
    r, phi, psi = summary["final_state"][:3]
    return out.report(args, f"sil stopped after {summary['sim_seconds']:.1f} s simulated "
                            f"({summary['real_time_factor']:.2f} x real time): r = "
                            f"{1e3 * r:.2f} mm, phi = {math.degrees(phi):.1f} deg, psi = "
                            f"{math.degrees(psi):.1f} deg", data=summary, scenario=scenario)


def cmd_camera(args) -> int:
    """Frames from cv2.VideoCapture (a device index or a video file) as zlib-compressed
    lcmt_image_array on VFM_CAMERA, in real time, until SIGINT/SIGTERM or the file ends."""
    from vfm_drake.hardware.camera_publisher import run_camera_publisher
    from vfm_drake.hardware.camera_source import open_video_capture

    a.check_number(args.frame_rate_hz, "--frame-rate-hz", "in (0, 1000]", low=0, high=1000,
                   low_open=True)
    a.check_positive(args.seconds, "--seconds")
    out.check_outputs(args)
    open_video_capture(args.device).release()
    summary = run_camera_publisher(device=args.device, lcm_url=a.lcm_url_from_arg(args.lcm_url),
                                   frame_rate_hz=args.frame_rate_hz,
                                   duration_s=args.seconds, log_file=args.log or "",
                                   ready=_ready("camera"))
    return out.report(args, f"camera: {summary['frames_published']} frames in "
                            f"{summary['seconds']:.1f} s ({summary['rate_hz']:.1f} Hz)",
                      data=summary)


def register(sub) -> None:
    p = a.command(sub, "driver", cmd_driver,
                  help="bridge LCM to the VFM firmware on CAN")
    p.add_argument("--can-interface", choices=("socketcan", "virtual"), required=True,
                   help="python-can interface: socketcan (the lab) or virtual (emulator)")
    p.add_argument("--can-channel", required=True, metavar="NAME",
                   help="CAN interface name (can0) or virtual channel name")
    p.add_argument("--no-home", action="store_true",
                   help="do not home first (the firmware then refuses to start)")
    a.add_lcm(p, seconds="stop after this long [s] (default: run until a signal)")
    a.add_scenario(p)
    a.add_outputs(p)

    p = a.command(sub, "sil", cmd_sil,
                  help="the simulation station behind the hardware's LCM channels")
    a.add_object(p)
    a.add_fidelity(p)
    a.add_pose(p, "--start", [10.0, -30.0, 0.0],
               "start pose, replacing the scenario's initial_state (the shaft towards O)")
    a.add_lcm(p, seconds="stop after this much simulated time [s] (default: at a signal)")
    a.add_scenario(p)
    a.add_outputs(p)

    p = a.command(sub, "camera", cmd_camera,
                  help="publish a camera's frames on the camera channel")
    p.add_argument("--device", required=True, metavar="INDEX|FILE",
                   help="camera device index or video file")
    p.add_argument("--frame-rate-hz", type=float, default=60.0,
                   help="publishing rate [Hz] (default 60)")
    a.add_lcm(p, seconds="stop after this long [s] (default: at a signal or the end)")
    a.add_outputs(p)
