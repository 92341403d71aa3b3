"""stop_on_signals: SIGINT and SIGTERM end a hardware process's loop cleanly."""

from __future__ import annotations

import contextlib
import signal
import threading


@contextlib.contextmanager
def stop_on_signals():
    """Yields a threading.Event that SIGINT or SIGTERM sets, and restores the previous
    handlers on exit. Off the main thread (where Python cannot take signals) the event is
    only set by its owner."""
    stop = threading.Event()
    if threading.current_thread() is not threading.main_thread():
        yield stop
        return
    previous = {sig: signal.signal(sig, lambda *_: stop.set())
                for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield stop
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
