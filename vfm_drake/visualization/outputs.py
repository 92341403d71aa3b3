"""The visual outputs of a command-line run: a Meshcat server, its self-contained HTML
replay, and serving the live scene until the user interrupts."""

from __future__ import annotations

import logging
import signal
import time

from pydrake.geometry import Meshcat

from vfm_drake.errors import InputError
from vfm_drake.io import write_atomic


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


def write_html_atomic(meshcat: Meshcat, path: str) -> None:
    """Writes Meshcat.StaticHtml() (the scene and its published recording, with meshcat's
    JavaScript inlined: it opens offline) to ``path`` through a temporary file and a
    rename."""
    html = meshcat.StaticHtml()
    write_atomic(path, lambda f: f.write(html), binary=False)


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
