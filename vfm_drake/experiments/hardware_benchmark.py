"""The hardware path's performance on this host (a benchmark, not a test):

- command-to-status round trip over udpm: this process publishes lcmt_vfm_command
  (utime = its send time) at 100 Hz to a ``vfm-drake driver --can-interface virtual``
  process and times each until a status carrying that utime in ``last_command_utime``
  comes back (median and 99th percentile);
- the status rate the driver sustains (its own count over its run);
- the rate the camera publisher sustains on a 640x480 video file, and a frame's size;
- the SIL (``vfm-drake sil``) with its default rendered camera, once with each renderer
  (``sil_rates``, which ``vfm-drake bench`` runs beside the simulation's figures): the
  real-time factor it keeps, the status and camera rates received here, and its CPU
  seconds per simulated second (under 1: it keeps real time on one free core).

``run_hardware_benchmark`` is the library function behind ``vfm-drake bench --hardware``.
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import time

import cv2
import numpy as np
from pydrake.lcm import DrakeLcm

from vfm_drake.lcmtypes import lcmt_vfm_command, lcmt_vfm_status
from vfm_drake.lcmtypes.channels import CAMERA_CHANNEL, COMMAND_CHANNEL, STATUS_CHANNEL


def _cli(*args):
    return [sys.executable, "-m", "vfm_drake.cli", *args]


def _wait_running(process):
    while "running" not in (line := process.stdout.readline()):
        if not line and process.poll() is not None:
            raise RuntimeError(process.stderr.read())


def _reap(process) -> None:
    """Kills ``process`` if it still runs, waits for it and closes its pipes."""
    if process.poll() is None:
        process.kill()
        process.wait()
    process.stdout.close()
    process.stderr.close()


def round_trip(*, url: str, seconds: float, workdir: str) -> dict:
    """Round trips [ms] and the driver's status rate [Hz]."""
    summary = os.path.join(workdir, "driver.json")
    driver = subprocess.Popen(_cli("driver", "--can-interface", "virtual", "--can-channel",
                                   "bench", "--lcm-url", url, "--json", summary),
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _wait_running(driver)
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
        _reap(driver)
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
    camera = subprocess.Popen(_cli("camera", "--device", video, "--lcm-url", url,
                                   "--seconds", str(seconds), "--json", summary),
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        while camera.poll() is None:
            lcm.HandleSubscriptions(5)
        camera.wait(timeout=60)
    finally:
        _reap(camera)
    with open(summary, encoding="utf-8") as f:
        published = json.load(f)
    return {"camera_rate_hz": published["rate_hz"], "camera_frames_received": len(sizes),
            "camera_frame_kib": float(np.median(sizes)) / 1024 if sizes else None}


def _children_cpu_seconds() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _run_sil(*, url: str, seconds: float, renderer: str, summary: str, counts=None):
    """One ``vfm-drake sil`` process for ``seconds`` simulated: (its summary, its CPU
    seconds); ``counts`` (channel -> 0), if given, counts the messages received here."""
    lcm = DrakeLcm(url)
    for channel in counts or ():
        lcm.Subscribe(channel, lambda data, c=channel: counts.__setitem__(c, counts[c] + 1))
    cpu = _children_cpu_seconds()
    sil = subprocess.Popen(_cli("sil", "--seconds", str(seconds), "--lcm-url", url,
                                "--scenario-text", f"camera: {{renderer: {renderer}}}",
                                "--json", summary),
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _wait_running(sil)
        while sil.poll() is None:
            lcm.HandleSubscriptions(5)
        sil.wait(timeout=60)
    finally:
        _reap(sil)
    with open(summary, encoding="utf-8") as f:
        return json.load(f), _children_cpu_seconds() - cpu


def sil_rates(*, url: str, seconds: float, workdir: str,
              renderers=("sprite", "vtk")) -> dict:
    """Per camera renderer: the SIL run for ``seconds`` simulated, its real-time factor,
    the VFM_STATUS and VFM_CAMERA rates [Hz] received here over its run, and its CPU
    seconds per simulated second (less a run of 10 ms: imports and building)."""
    out = {}
    for renderer in renderers:
        summary = os.path.join(workdir, f"sil_{renderer}.json")
        _, start_cpu = _run_sil(url=url, seconds=0.01, renderer=renderer, summary=summary)
        counts = {STATUS_CHANNEL: 0, CAMERA_CHANNEL: 0}
        run, cpu = _run_sil(url=url, seconds=seconds, renderer=renderer, summary=summary,
                            counts=counts)
        out[renderer] = {
            "real_time_factor": run["real_time_factor"],
            "status_rate_hz": counts[STATUS_CHANNEL] / run["wall_seconds"],
            "camera_rate_hz": counts[CAMERA_CHANNEL] / run["wall_seconds"],
            "cpu_seconds_per_sim_second": (cpu - start_cpu) / run["sim_seconds"],
            "start_cpu_seconds": start_cpu}
    return out


def run_hardware_benchmark(*, url: str, seconds: float, workdir: str) -> dict:
    """The round trip and status rate over ``url`` (an LCM url, e.g.
    udpm://239.255.76.67:7667?ttl=0), then the camera publisher's rate, each for
    ``seconds`` [s], with their scratch files (a video, two summaries) in ``workdir``;
    and the machine."""
    from vfm_drake.experiments.benchmark import machine_description  # which imports this

    out = round_trip(url=url, seconds=seconds, workdir=workdir)
    out.update(camera_rate(url=url, seconds=seconds, workdir=workdir))
    out["machine"] = machine_description()
    return out
