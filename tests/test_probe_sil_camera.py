"""Issue 16: the SIL's camera frames carry the time of the state they show, as a camera
stamps its exposure (a frame is published a frame period after its exposure, so the
publish time is a frame period late), in-process on memq://."""

import math

import numpy as np
import pytest
from drake import lcmt_image_array
from hardware_rig import command_message
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator

from vfm_drake.config import load_scenario
from vfm_drake.hardware.sil import make_sil_diagram
from vfm_drake.lcmtypes.channels import CAMERA_CHANNEL, COMMAND_CHANNEL

FRAME_RATE_HZ = 30.0
BLOCK_S = 0.01


def test_each_frame_is_stamped_with_the_time_of_the_state_it_shows():
    scenario = load_scenario(overrides=[
        "{camera: {mode: rendered, frame_rate_hz: 30.0, width_px: 320, height_px: 240}}",
        "{initial_state: {r_m: 0.004}}"])
    assert scenario.simulation.fused_block_period_s == BLOCK_S
    lcm = DrakeLcm("memq://")
    stamps = []
    lcm.Subscribe(CAMERA_CHANNEL, lambda data: stamps.append(
        lcmt_image_array.decode(data).images[0].header.utime))
    diagram, station = make_sil_diagram(scenario=scenario, lcm=lcm)
    poser = station.GetSubsystemByName("overhead_camera").GetSubsystemByName(
        "object_pose_source")
    simulator = Simulator(diagram)
    root = simulator.get_mutable_context()
    simulator.Initialize()
    truth, shown = {}, []  # the state at each block's end; each frame's (stamp, pose)
    ends = np.arange(0, 101) * BLOCK_S
    frames = np.arange(1, 31) * (1.0 / FRAME_RATE_HZ)  # as Drake times its events
    for t in np.union1d(ends, frames):  # a drift at 200 Hz towards +x
        lcm.Publish(COMMAND_CHANNEL, command_message(int(1e6 * t) + 1,
                                                     frequency_hz=200.0).encode())
        published = len(stamps)
        simulator.AdvanceTo(t)
        lcm.HandleSubscriptions(0)
        r, phi, psi = station.GetOutputPort("object_state").Eval(
            station.GetMyContextFromRoot(root))[:3]
        now = (r * math.cos(phi), r * math.sin(phi), psi)
        if np.isclose(t / BLOCK_S, round(t / BLOCK_S)):
            truth[round(t / BLOCK_S)] = now
        if len(stamps) > published:  # what the frame published at t shows
            shown.append((stamps[-1], t, now, tuple(poser.GetOutputPort(
                "exposed_pose").Eval(poser.GetMyContextFromRoot(root)))))
    assert len(shown) >= 25
    moved = 0
    for stamp, t, now, pose in shown:
        block = stamp / (1e6 * BLOCK_S)
        assert block == pytest.approx(round(block), abs=1e-6)  # on the state's grid
        assert t - 1.0 / FRAME_RATE_HZ - 1e-9 <= 1e-6 * stamp <= t  # up to a period earlier
        assert pose == pytest.approx(truth[round(block)], abs=1e-12)
        moved += abs(now[0] - pose[0]) > 1e-6  # the publish time's state is another
    assert moved >= len(shown) - 1  # all but the first, published as it is exposed

