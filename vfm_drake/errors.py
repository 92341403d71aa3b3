"""How a run ends early: InputError for bad user input (the command line prints its
one-line message and exits with status 2), and Terminated for SIGTERM (raised in the main
thread by ``sigterm_raises``, so that every ``finally`` runs: worker processes stop,
temporary files are removed)."""

import contextlib
import signal
import threading


class InputError(ValueError):
    """A user-supplied value is out of range; the message names the field and what is
    allowed."""


class Terminated(BaseException):
    """The process received SIGTERM (inside ``sigterm_raises``)."""


@contextlib.contextmanager
def sigterm_raises():
    """Within the block SIGTERM raises Terminated (in the main thread only, where Python
    takes signals; elsewhere nothing changes); the previous handler afterwards."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def terminate(signum, frame):
        raise Terminated

    previous = signal.signal(signal.SIGTERM, terminate)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
