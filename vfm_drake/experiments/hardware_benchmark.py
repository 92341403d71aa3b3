"""The hardware path's performance on this host (a benchmark, not a test):

- command-to-status round trip over udpm: this process publishes lcmt_vfm_command
  (utime = its send time) at 100 Hz to a ``vfm-drake driver --can-interface virtual``
  process and times each until a status carrying that utime in ``last_command_utime``
  comes back (median and 99th percentile);
- the status rate the driver sustains (its own count over its run);
- the rate the camera publisher sustains on a 640x480 video file, and a frame's size.

The SIL's rates are ``vfm-drake bench``'s (experiments/sil_benchmark.py).

``run_hardware_benchmark`` is the library function behind ``vfm-drake bench --hardware``.
"""

from __future__ import annotations

import json
import os
import subprocess
import time

import cv2
import numpy as np
from pydrake.lcm import DrakeLcm

from vfm_drake.experiments.benchmark import machine_description
from vfm_drake.experiments.subprocesses import (
    cli_command,
    reap,
    run_to_summary,
    wait_running,
)
from vfm_drake.lcmtypes import lcmt_vfm_command, lcmt_vfm_status
from vfm_drake.lcmtypes.channels import CAMERA_CHANNEL, COMMAND_CHANNEL, STATUS_CHANNEL


def round_trip(*, url: str, seconds: float, workdir: str) -> dict:
    """Round trips [ms] and the driver's status rate [Hz]."""
    summary = os.path.join(workdir, "driver.json")
    driver = subprocess.Popen(cli_command("driver", "--can-interface", "virtual",
                                          "--can-channel", "bench", "--lcm-url", url,
                                          "--json", summary),
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        wait_running(driver)
        lcm = DrakeLcm(url)
        received = {}
        lcm.Subscribe(STATUS_CHANNEL, lambda data: received.setdefault(
            lcmt_vfm_status.decode(data).last_command_utime, time.perf_counter()))
        sent = {}
        end = time.perf_counter() + seconds
        next_send = time.perf_counter()
        while time.perf_counter() < end:
            if time.perf_counter() >= next_send:
                c = lcmt_vfm_command()
                c.utime = int(1e6 * time.perf_counter())
                c.steering_angle_rad = 0.3
                c.motor_frequency_hz, c.duty_cycle, c.pulse_period_s = 200.0, 1.0, 0.1
                sent[c.utime] = time.perf_counter()
                lcm.Publish(COMMAND_CHANNEL, c.encode())
                next_send += 0.01
            lcm.HandleSubscriptions(1)
        driver.terminate()
        driver.wait(timeout=30)
    finally:
        reap(driver)
    trips = np.array([1e3 * (received[u] - t) for u, t in sent.items() if u in received])
    with open(summary, encoding="utf-8") as f:
        rate = json.load(f)["status_rate_hz"]
    return {"commands": len(sent), "answered": len(trips),
            "round_trip_median_ms": float(np.median(trips)),
            "round_trip_p99_ms": float(np.percentile(trips, 99)),
            "driver_status_rate_hz": rate}


def camera_rate(*, url: str, seconds: float, workdir: str) -> dict:
    """The camera publisher's sustained rate [Hz] on a 640x480 noisy video at 60 Hz."""
    video = os.path.join(workdir, "bench.avi")
    writer = cv2.VideoWriter(video, cv2.VideoWriter_fourcc(*"MJPG"), 60.0, (640, 480))
    rng = np.random.default_rng(0)
    for _ in range(int(60 * seconds) + 30):
        frame = np.full((480, 640, 3), 180, np.uint8)
        frame += rng.integers(0, 16, frame.shape, dtype=np.uint8)
        writer.write(frame)
    writer.release()
    lcm = DrakeLcm(url)
    sizes = []
    lcm.Subscribe(CAMERA_CHANNEL, lambda data: sizes.append(len(data)))
    summary = os.path.join(workdir, "camera.json")
    published = run_to_summary(("camera", "--device", video, "--lcm-url", url, "--seconds",
                                str(seconds)), summary=summary, lcm=lcm)
    return {"camera_rate_hz": published["rate_hz"], "camera_frames_received": len(sizes),
            "camera_frame_kib": float(np.median(sizes)) / 1024 if sizes else None}


def run_hardware_benchmark(*, url: str, seconds: float, workdir: str) -> dict:
    """The round trip and status rate over ``url`` (an LCM url, e.g.
    udpm://239.255.76.67:7667?ttl=0), then the camera publisher's rate, each for
    ``seconds`` [s], with their scratch files (a video, two summaries) in ``workdir``;
    and the machine."""
    out = round_trip(url=url, seconds=seconds, workdir=workdir)
    out.update(camera_rate(url=url, seconds=seconds, workdir=workdir))
    out["machine"] = machine_description()
    return out
