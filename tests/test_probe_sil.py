"""Issue 16: the probe through the SIL over LCM in two processes (udpm ttl=0), the log in
the simulated station's format on the SIL's clock, and the hidden gripper's fields
identified from it as from the simulated station's (tests/test_probe_identify.py): each
within 10 %, the patch radius within 20 %. docs/calibration.md tabulates the recovery
over several SIL runs, with the machine quiet and loaded."""

import os
import signal
import subprocess
import sys
import time

import lcm
import numpy as np
import pytest
from hardware_rig import end_process, read_line

from vfm_drake.calibration.hidden_gripper import HIDDEN_FIELDS, SIL_SCENARIO_YAML, TOLERANCE
from vfm_drake.calibration.identify import identify
from vfm_drake.calibration.probe_log import read_probe_log
from vfm_drake.calibration.protocol import probe_protocol
from vfm_drake.config import load_scenario
from vfm_drake.lcmtypes import lcmt_vfm_pose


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


@pytest.fixture(scope="module")
def sil_log(tmp_path_factory):
    """The short protocol through the SIL on the hidden gripper: (log path, its reading)."""
    directory = tmp_path_factory.mktemp("sil")
    scenario = directory / "sil.yaml"
    scenario.write_text(SIL_SCENARIO_YAML)
    log = directory / "probe.lcmlog"
    _probe_through_the_sil(scenario, log,
                           f"udpm://239.255.76.67:{22000 + os.getpid() % 20000}?ttl=0")
    return log, read_probe_log(str(log))


def test_probe_through_the_sil_records_the_simulated_stations_log(sil_log):
    log, probe_log = sil_log
    channels = {event.channel for event in lcm.EventLog(str(log), "r")}
    assert {"VFM_COMMAND", "VFM_STATUS", "VFM_POSE", "VFM_PROBE_SEGMENT"} == channels
    names = [m.name for m in probe_log.markers]
    assert names == [segment.name for segment in probe_protocol("short")]
    assert len(probe_log.segments) == sum(s.fit for s in probe_protocol("short"))
    # On the SIL's clock, whatever its pace against the probe's: each drift's ERM comes
    # on as its action starts, after a whole rest (within a few 10 ms ticks: the status
    # period, the probe's tick, the SIL's block, the link; not the seconds a SIL lagging
    # the probe's clock once took off a rest). Each frame the SIL rendered is logged at
    # most once, in order, stamped with the time of the state it shows: a block's end;
    # most of them (the probe measures every frame it receives, however it is paced
    # against the SIL; but a process stalled on a loaded machine overflows even a 4 MiB
    # socket buffer, 28 frames at 640x480: 5-15 % of them at load 5-10, in bursts).
    stamps = np.array(sorted(lcmt_vfm_pose.decode(event.data).capture_utime
                             for event in lcm.EventLog(str(log), "r")
                             if event.channel == "VFM_POSE"))
    assert np.all(np.diff(stamps) > 0.6e6 / 30) and np.all(stamps % 10_000 == 0)
    assert len(stamps) >= 0.75 * (1 + 30e-6 * (stamps[-1] - stamps[0]))
    for segment in probe_log.segments:
        if segment.kind == "drift":
            on = probe_log.command_times[(probe_log.commands[:, 1] > 0.0)
                                         & (probe_log.command_times
                                            >= segment.start_time_s - 0.05)][0]
            assert on == pytest.approx(segment.start_time_s, abs=0.1), segment.name
        assert len(segment.times) >= 0.5 * 30.0 * segment.duration_s, segment.name


def test_hidden_parameters_are_recovered_through_the_sil(sil_log):
    _, probe_log = sil_log
    result = identify(log=probe_log, scenario=load_scenario(), fields=list(HIDDEN_FIELDS),
                      workers=2, max_evaluations=60)
    errors = {e.field: e.value / HIDDEN_FIELDS[e.field] - 1.0 for e in result.estimates}
    print("recovery errors through the SIL:",
          {f: f"{100 * v:+.1f} %" for f, v in errors.items()})
    assert all(abs(errors[f]) <= TOLERANCE[f] for f in HIDDEN_FIELDS), errors
    # The frames are stamped with their exposure and the commands replayed as applied:
    # nothing late left for the pose delay to take up but a few milliseconds.
    assert abs(result.delay.value) < 0.01, result.delay


def test_a_hardware_probe_stopped_midway_turns_the_vibration_off(tmp_path):
    from vfm_drake.calibration.probe import run_probe
    from vfm_drake.lcmtypes import lcmt_vfm_command, lcmt_vfm_status
    from vfm_drake.station import HardwareConfig

    url = f"udpm://239.255.76.67:{23000 + os.getpid() % 20000}?ttl=0"
    listener = lcm.LCM(url)
    commands = []
    listener.subscribe("VFM_COMMAND", lambda _, data: commands.append(
        lcmt_vfm_command.decode(data)))

    first_drift_hz = probe_protocol("short")[0].motor[0][1]

    start = time.monotonic()

    def interrupt(fraction):  # in the first drift (from 1.5 s), the ERM on
        status = lcmt_vfm_status()  # a driver's clock, so that the protocol runs
        status.utime = int(1e6 * (time.monotonic() - start)) + 1
        listener.publish("VFM_STATUS", status.encode())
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
