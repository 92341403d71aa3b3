"""Headless chromium opens the HTML replay and the live Meshcat URL and must show the
object: its orange in the middle of the screenshot, where the visualiser's camera looks.

WebGL without a GPU: chromium's SwiftShader (software Vulkan/GL behind ANGLE) renders
three.js headless with --use-angle=swiftshader --enable-unsafe-swiftshader; --disable-gpu
keeps it off any real GPU, --virtual-time-budget lets the page load and play its animation
(the replay stops at its last frame) before the screenshot is taken. Every chromium and
vfm-drake process a test starts is killed in a finally block, with its whole process group.
"""

import os
import re
import shutil
import signal
import subprocess
import sys
import threading

import cv2
import numpy as np
import pytest
from pydrake.geometry import Meshcat

from vfm_drake.cli import main

WIDTH, HEIGHT = 800, 600
RUN = ["simulate", "--object", "card", "--theta-deg", "0", "--frequency-hz", "240",
       "--r0-mm", "5", "--phi0-deg", "30", "--seconds", "0.3", "--fidelity", "averaged"]


@pytest.fixture(scope="module")
def chromium():
    path = shutil.which("chromium") or shutil.which("chromium-browser")
    if path is None:
        pytest.skip("chromium is not installed; the browser tests need Debian's chromium: "
                    "sudo apt-get install chromium")
    return path


def _kill_group(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    proc.wait()


def screenshot(chromium: str, url: str, tmp_path, name: str) -> np.ndarray:
    """chromium's screenshot of ``url`` after 3 s of virtual time. Headless chromium under
    a virtual time budget now and then never finishes (about 1 run in 8 here without
    --run-all-compositor-stages-before-draw, none in 22 with it); a run that hangs is
    killed after 30 s and tried once more, in a fresh profile."""
    out = tmp_path / f"{name}.png"
    for attempt in range(2):
        profile = tmp_path / f"{name}-profile-{attempt}"
        profile.mkdir()
        proc = subprocess.Popen(
            [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
             "--no-first-run", "--disable-background-networking",
             "--disable-component-update", "--disable-sync", f"--user-data-dir={profile}",
             "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
             "--run-all-compositor-stages-before-draw", f"--screenshot={out}",
             f"--window-size={WIDTH},{HEIGHT}", "--virtual-time-budget=3000", url],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        try:
            proc.wait(timeout=30)
            break
        except subprocess.TimeoutExpired:
            out.unlink(missing_ok=True)
        finally:
            _kill_group(proc)
    image = cv2.imread(str(out))
    assert image is not None, f"chromium wrote no screenshot of {url}"
    assert image.shape[:2] == (HEIGHT, WIDTH)
    return image


def object_orange_fraction(image: np.ndarray) -> float:
    """The share of the image's middle (half its width and height) in the object's orange
    (Rgba 0.95, 0.5, 0.1 under Meshcat's lights)."""
    middle = image[HEIGHT // 4: 3 * HEIGHT // 4, WIDTH // 4: 3 * WIDTH // 4].astype(int)
    b, g, r = middle[..., 0], middle[..., 1], middle[..., 2]
    orange = (r > 180) & (g > 100) & (g < 200) & (b < 110) & (r - g > 45) & (g - b > 60)
    return float(orange.mean())


def test_an_empty_meshcat_page_has_no_object_colour(chromium, tmp_path):
    """The control: Meshcat's own page (grid, axes, background) is not taken for the
    object."""
    meshcat = Meshcat(0)
    empty = tmp_path / "empty.html"
    empty.write_text(meshcat.StaticHtml())
    assert object_orange_fraction(screenshot(chromium, empty.as_uri(), tmp_path,
                                             "empty")) < 0.01


def test_the_html_replay_draws_the_object(chromium, tmp_path):
    html = tmp_path / "run.html"
    assert main([*RUN, "--html", str(html), "--quiet"]) == 0
    image = screenshot(chromium, html.as_uri(), tmp_path, "replay")
    assert object_orange_fraction(image) > 0.15


def test_the_live_meshcat_url_draws_the_object(chromium, tmp_path):
    proc = subprocess.Popen([sys.executable, "-m", "vfm_drake.cli", *RUN, "--meshcat",
                             "--meshcat-port", "0"], stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL, text=True, start_new_session=True)
    try:
        url = []
        ready = threading.Event()

        def read():
            for line in proc.stdout:
                found = re.match(r"Meshcat is serving the run at (http://\S+)", line)
                if found:
                    url.append(found.group(1))
                    ready.set()

        threading.Thread(target=read, daemon=True).start()
        assert ready.wait(timeout=120), "vfm-drake simulate --meshcat printed no URL"
        image = screenshot(chromium, url[0], tmp_path, "live")
        assert object_orange_fraction(image) > 0.15
        assert proc.poll() is None, "the server must keep running until interrupted"
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=20) == 0
    finally:
        _kill_group(proc)


def test_the_replay_shows_the_object_where_it_ended(chromium, tmp_path):
    """Pushed outward along phi = 30 deg, the card's centre ends up right of and above
    the contact; the replay stops at the last frame, so the orange lies off-centre that
    way. The card's face is the convex hull of its orange: the marker on it and the
    passive finger in front of it leave holes in the orange, not in the face."""
    html = tmp_path / "far.html"
    assert main([*RUN[:-4], "--seconds", "0.6", "--fidelity", "averaged", "--html", str(html),
                 "--quiet"]) == 0
    image = screenshot(chromium, html.as_uri(), tmp_path, "far").astype(int)
    b, g, r = image[..., 0], image[..., 1], image[..., 2]
    orange = (r > 180) & (g > 100) & (g < 200) & (b < 110) & (r - g > 45) & (g - b > 60)
    ys, xs = np.nonzero(orange)
    face = cv2.convexHull(np.column_stack([xs, ys]).astype(np.int32))
    assert cv2.contourArea(face) > 0.05 * WIDTH * HEIGHT
    assert xs.mean() > WIDTH / 2 and ys.mean() < HEIGHT * 0.6
