"""stop_on_signals: SIGINT and SIGTERM end a hardware process's loop cleanly; and
run_until_stopped, the real-time simulation loop of the camera publisher and the SIL."""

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


def run_until_stopped(simulator, end_s: float, *, ready=None, chunk_s: float) -> None:
    """Initializes ``simulator`` (whose real-time rate the caller has set), calls
    ``ready`` and advances in chunks of ``chunk_s`` [s] until simulated time ``end_s``
    [s] or SIGINT/SIGTERM."""
    context = simulator.get_context()
    with stop_on_signals() as stop:
        simulator.Initialize()
        if ready:
            ready()
        while not stop.is_set() and context.get_time() < end_s:
            simulator.AdvanceTo(min(end_s, context.get_time() + chunk_s))
