"""`vfm-drake camera`'s library function: a video file's frames on the camera channel, and
LCM logs that lcm-logplayer replays."""

import os
import subprocess
import sys
import threading
import time

import cv2
import lcm
import numpy as np
import pytest
from drake import lcmt_image_array
from pydrake.lcm import DrakeLcm

from vfm_drake.cli import main
from vfm_drake.errors import InputError
from vfm_drake.hardware.camera_publisher import run_camera_publisher
from vfm_drake.hardware.lcm_log import LcmLogRecorder
from vfm_drake.lcmtypes import lcmt_vfm_status
from vfm_drake.lcmtypes.channels import CAMERA_CHANNEL


def _url(offset):
    return f"udpm://239.255.76.67:{22000 + (os.getpid() * 3 + offset) % 20000}?ttl=0"


def test_video_frames_are_published_compressed(tmp_path):
    video = str(tmp_path / "clip.avi")
    writer = cv2.VideoWriter(video, cv2.VideoWriter_fourcc(*"MJPG"), 30.0, (64, 48))
    for i in range(9):
        writer.write(np.full((48, 64, 3), 20 * i, np.uint8))
    writer.release()
    url = _url(0)
    listener = DrakeLcm(url)
    messages = []
    listener.Subscribe(CAMERA_CHANNEL, lambda data: messages.append(
        lcmt_image_array.decode(data)))
    summary = {}
    # The publisher runs in a thread while this one receives (udpm queues little).
    publisher = threading.Thread(target=lambda: summary.update(run_camera_publisher(
        device=video, lcm_url=url, frame_rate_hz=30.0, width_px=64, height_px=48)))
    publisher.start()
    try:
        while publisher.is_alive():
            listener.HandleSubscriptions(10)
    finally:
        publisher.join(timeout=60)
    listener.HandleSubscriptions(100)
    assert summary["frames_published"] >= 9
    assert len(messages) >= 5   # UDP on a loaded host may drop a few
    image = messages[-1].images[0]
    assert (image.width, image.height) == (64, 48)
    assert image.compression_method == image.COMPRESSION_METHOD_ZLIB


def test_camera_rejects_a_missing_file(capsys, tmp_path):
    assert main(["camera", "--device", str(tmp_path / "none.avi")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "camera source" in err[0]


def test_recorded_log_replays_with_lcm_logplayer(tmp_path):
    path = str(tmp_path / "run.lcmlog")
    record_url, replay_url = _url(1), _url(2)
    recorder = LcmLogRecorder(record_url, path)
    publisher = DrakeLcm(record_url)
    try:
        for i in range(5):
            status = lcmt_vfm_status()
            status.utime = i
            publisher.Publish("VFM_STATUS", status.encode())
    finally:
        recorder.close()
    assert recorder.count == 5
    listener = lcm.LCM(replay_url)
    replayed = []
    listener.subscribe("VFM_STATUS", lambda channel, data: replayed.append(
        lcmt_vfm_status.decode(data).utime))
    player = os.path.join(os.path.dirname(sys.executable), "lcm-logplayer")
    process = subprocess.Popen([player, f"--lcm-url={replay_url}", path],
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 30
        while len(replayed) < 5 and time.monotonic() < deadline:
            listener.handle_timeout(50)
    finally:
        if process.poll() is None:
            process.kill()
        process.wait()
    assert replayed == [0, 1, 2, 3, 4]


def test_recording_needs_udpm(tmp_path):
    with pytest.raises(InputError, match="udpm"):
        LcmLogRecorder("memq://", str(tmp_path / "x.lcmlog"))
