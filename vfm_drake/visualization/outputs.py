"""The visual outputs of a run: a Meshcat server, the run drawn and recorded on it, its
self-contained HTML replay, and serving the live scene until the user interrupts."""

from __future__ import annotations

import logging
import signal
import time

from pydrake.geometry import Meshcat

from vfm_drake.config.objects import thin_object_from_params
from vfm_drake.errors import InputError
from vfm_drake.io import write_text
from vfm_drake.visualization.meshcat_visualizer import add_vfm_visualizer

RECORDING_FRAMES_PER_SECOND = 30.0


def open_meshcat(port: int | None, *, flag: str = "--meshcat-port") -> Meshcat:
    """A Meshcat server on ``port`` (None: the first free port from 7000; 0: any free port),
    with Drake's "listening at" log line silenced: the caller prints web_url() when, and
    only when, the user asked for a live server. Raises InputError naming ``flag`` when
    the port is refused."""
    if port is not None and port != 0 and not 1024 <= port <= 65535:
        raise InputError(f"{flag} {port} is not allowed: must be 0 (any free port) or in "
                         "1024..65535")
    logger = logging.getLogger("drake")
    level = logger.level
    logger.setLevel(logging.WARNING)
    try:
        return Meshcat(port)
    except RuntimeError as e:
        raise InputError(f"{flag} {port}: Meshcat could not listen: "
                         f"{str(e).splitlines()[0]}") from None
    finally:
        logger.setLevel(level)


def start_recording(builder, meshcat: Meshcat, *, scenario, station, pose_port=None,
                    goal=None) -> None:
    """Draws the run on ``meshcat`` (VfmMeshcatVisualizer: the scenario's object at
    ``pose_port``, default the station's ``object_state``, the shaft at the station's
    ``steering_angle_measured``, the goal if given) and starts recording it."""
    if pose_port is None:
        pose_port = station.GetOutputPort("object_state")
    add_vfm_visualizer(builder, meshcat, thin_object_from_params(scenario.object),
                       pose_output_port=pose_port,
                       steering_output_port=station.GetOutputPort("steering_angle_measured"),
                       contact=scenario.contact, marker=scenario.camera.marker, goal=goal)
    meshcat.StartRecording(frames_per_second=RECORDING_FRAMES_PER_SECOND)


def publish_recording(meshcat: Meshcat) -> None:
    """Stops the recording and publishes it: the replay on the Animation controls, and
    what write_html_atomic then saves."""
    meshcat.StopRecording()
    meshcat.PublishRecording()


def write_html_atomic(meshcat: Meshcat, path: str) -> None:
    """Writes Meshcat.StaticHtml() (the scene and its published recording, with meshcat's
    JavaScript inlined: it opens offline) to ``path`` atomically (vfm_drake.io)."""
    write_text(path, meshcat.StaticHtml())


def serve_until_interrupted() -> None:
    """Keeps the process, and so its Meshcat servers, alive until Ctrl+C (SIGINT) or
    SIGTERM; returns normally then. Call from the main thread."""

    def stop(signum, frame):
        raise KeyboardInterrupt

    # SIGINT too: a shell starts background jobs with SIGINT ignored, and Python keeps that.
    previous = {sig: signal.signal(sig, stop) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        while True:
            time.sleep(0.5)
    except KeyboardInterrupt:
        pass
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
