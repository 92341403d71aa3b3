"""Issue 16: the probe through the SIL over LCM in two processes (udpm ttl=0), the log in
the simulated station's format, and identification from it."""

import os
import signal
import subprocess
import sys

import lcm
import pytest
from hardware_rig import end_process, read_line

from vfm_drake.calibration.identify import identify
from vfm_drake.calibration.probe_log import read_probe_log
from vfm_drake.calibration.protocol import probe_protocol
from vfm_drake.config import load_scenario

# The hidden gripper of test_probe_identify, behind a 320x240 camera at 30 Hz (rendering
# that stays real time on two cores, as tests/test_hardware_sil.py's).
SIL_SCENARIO = """\
erm: {eccentric_moment_kg_m: 1.56e-6}
contact: {static_friction: 0.5, kinetic_friction: 0.42, grip_force_n: 0.7,
          contact_patch_radius_m: 0.0012}
camera:
  mode: rendered
  frame_rate_hz: 30.0
  width_px: 320
  height_px: 240
  degradation: {resolution_scale: 1.0, blur_sigma_px: 0.5}
"""


def _cli(*args):
    return [sys.executable, "-m", "vfm_drake.cli", *args]


def _probe_through_the_sil(scenario, log, url):
    """`vfm-drake sil` (the object at O) and `vfm-drake probe --hardware` as two
    processes on ``url``; the probe's log at ``log``."""
    sil = subprocess.Popen(_cli("sil", "--scenario", str(scenario), "--start", "0", "0",
                                "0", "--lcm-url", url), stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True)
    try:
        assert "running" in read_line(sil), sil.stderr.read() if sil.poll() else ""
        probe = subprocess.run(_cli("probe", "--hardware", "--protocol", "short",
                                    "--scenario", str(scenario), "--lcm-url", url, "--log",
                                    str(log)), capture_output=True, text=True, timeout=180)
        assert probe.returncode == 0, probe.stderr
        sil.send_signal(signal.SIGTERM)
        sil.wait(timeout=60)
    finally:
        end_process(sil)


def test_probe_through_the_sil_records_the_simulated_stations_log(tmp_path):
    """The same protocol and log format through the SIL over LCM, and identify reads and
    fits it (one field: the five-field recovery through the SIL is a study,
    docs/calibration.md, too long for the suite and short of the 10 %)."""
    scenario = tmp_path / "sil.yaml"
    scenario.write_text(SIL_SCENARIO)
    log = tmp_path / "probe.lcmlog"
    _probe_through_the_sil(scenario, log,
                           f"udpm://239.255.76.67:{22000 + os.getpid() % 20000}?ttl=0")
    channels = {event.channel for event in lcm.EventLog(str(log), "r")}
    assert {"VFM_COMMAND", "VFM_STATUS", "VFM_POSE", "VFM_PROBE_SEGMENT"} == channels
    probe_log = read_probe_log(str(log))
    names = [m.name for m in probe_log.markers]
    assert names == [segment.name for segment in probe_protocol("short")]
    assert len(probe_log.segments) == sum(s.fit for s in probe_protocol("short"))
    result = identify(log=probe_log, scenario=load_scenario(),
                      fields=["erm.eccentric_moment_kg_m"], max_evaluations=8)
    assert result.cost_fitted < 0.5 * result.cost_start
    print("SIL eccentric moment:", result.estimates[0].value, "delay",
          result.delay.value)


def test_a_hardware_probe_stopped_midway_turns_the_vibration_off(tmp_path):
    from vfm_drake.calibration.probe import run_probe
    from vfm_drake.lcmtypes import lcmt_vfm_command
    from vfm_drake.station import HardwareConfig

    url = f"udpm://239.255.76.67:{23000 + os.getpid() % 20000}?ttl=0"
    listener = lcm.LCM(url)
    commands = []
    listener.subscribe("VFM_COMMAND", lambda _, data: commands.append(
        lcmt_vfm_command.decode(data)))

    first_drift_hz = probe_protocol("short")[0].motor[0][1]

    def interrupt(fraction):  # in the first drift (from 1.5 s), the ERM on
        while listener.handle_timeout(0) > 0:
            pass
        if any(c.motor_frequency_hz > 0.0 for c in commands):
            raise KeyboardInterrupt

    scenario = load_scenario(overrides=["{camera: {mode: rendered}}"])
    log = tmp_path / "stopped.lcmlog"
    with pytest.raises(KeyboardInterrupt):
        run_probe(scenario=scenario, log_path=str(log), protocol="short", hardware=True,
                  hardware_config=HardwareConfig(lcm_url=url), progress=interrupt)
    while listener.handle_timeout(200) > 0:
        pass
    assert any(c.motor_frequency_hz == first_drift_hz for c in commands)
    assert commands[-1].motor_frequency_hz == 0.0
    assert not log.exists()  # an interrupted probe leaves no log that looks whole
