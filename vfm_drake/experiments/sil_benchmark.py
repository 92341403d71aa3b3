"""The SIL's speed for ``vfm-drake bench``: ``vfm-drake sil`` with its default rendered
camera, once with each renderer (camera.renderer: sprite, vtk), paced to the wall clock as
it runs for a user: the real-time factor it keeps, the VFM_STATUS and VFM_CAMERA rates
received in this process, and its CPU seconds per simulated second (under 1: it keeps
real time on one free core). A process of its own, as experiments may not import
hardware."""

from __future__ import annotations

import os

from pydrake.lcm import DrakeLcm

from vfm_drake.experiments.subprocesses import children_cpu_seconds, run_to_summary
from vfm_drake.lcmtypes.channels import CAMERA_CHANNEL, STATUS_CHANNEL, with_receive_buffer


def _run_sil(*, url: str, seconds: float, renderer: str, summary: str, counts=None):
    """One ``vfm-drake sil`` process for ``seconds`` simulated: (its summary, its CPU
    seconds); ``counts`` (channel -> 0), if given, counts the messages received here."""
    lcm = DrakeLcm(with_receive_buffer(url))  # the camera's frames, as a station receives
    for channel in counts or ():
        lcm.Subscribe(channel, lambda data, c=channel: counts.__setitem__(c, counts[c] + 1))
    cpu = children_cpu_seconds()
    run = run_to_summary(("sil", "--seconds", str(seconds), "--lcm-url", url,
                          "--scenario-text", f"camera: {{renderer: {renderer}}}"),
                         summary=summary, lcm=lcm, ready=True)
    return run, children_cpu_seconds() - cpu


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
