"""Issue 16: the SIL's camera frames carry the time of the state they show, as a camera
stamps its exposure (a frame is published a frame period after its exposure, so the
publish time is a frame period late), in-process on memq://; and they show the object
where it is (the sprite renderer's, the SIL's default)."""

import math

import numpy as np
import pytest
from drake import lcmt_image_array
from hardware_rig import command_message
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator

from vfm_drake.config import load_scenario
from vfm_drake.config.objects import thin_object_from_params
from vfm_drake.estimation.factory import make_marker_solver
from vfm_drake.hardware.sil import make_sil_diagram
from vfm_drake.lcmtypes.channels import CAMERA_CHANNEL, COMMAND_CHANNEL
from vfm_drake.station import make_overhead_camera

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


def test_the_sprite_frames_show_the_com_where_it_is_whatever_the_turn():
    """The SIL's 320x240 camera's clean frames (SpriteRenderer.compose), the disk at 24
    poses: the estimated COM's mean error in the object's frame (what turns with it) is
    under 0.05 mm. (The sprite's 4x box filter, an even box, shifted its pixels by half
    a sprite pixel: a 0.25 mm offset turning with the object, which biased the fields
    identified through the SIL.)"""
    scenario = load_scenario(overrides=[
        "{camera: {mode: rendered, frame_rate_hz: 30.0, width_px: 320, height_px: 240}}"])
    sprite = make_overhead_camera(scenario, thin_object_from_params(scenario.object))
    renderer = sprite.GetSubsystemByName("sprite_renderer")
    solver = make_marker_solver(scenario)
    rng = np.random.default_rng(4)
    offsets = []
    for _ in range(24):
        x, y = rng.uniform(-4e-3, 4e-3, 2)
        psi = rng.uniform(-math.pi, math.pi)
        m = solver.measure(renderer.compose(x, y, psi))
        error = np.array([m.r_m * math.cos(m.phi_rad) - x, m.r_m * math.sin(m.phi_rad) - y])
        c, s = math.cos(psi), math.sin(psi)
        offsets.append(np.array([[c, s], [-s, c]]) @ error)  # in the object's frame
    assert np.linalg.norm(np.mean(offsets, axis=0)) < 5e-5
