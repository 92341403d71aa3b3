"""How a run ends early: InputError for bad user input (the command line prints its
one-line message and exits with status 2), and Terminated for SIGTERM (raised in the main
thread by ``signals_raise``, so that every ``finally`` runs: worker processes stop,
temporary files are removed).

Python raises a signal's exception wherever the main thread is; raised inside a
``__del__`` or a weakref callback (an import lock's, a garbage collection's) it is only
printed, "Exception ignored in ...", and the run goes on. ``signals_raise`` records every
signal it takes, and ``raise_if_signalled``, called between the chunks of a simulation,
raises it again there."""

import contextlib
import signal
import threading


class InputError(ValueError):
    """A user-supplied value is out of range; the message names the field and what is
    allowed."""


class Terminated(BaseException):
    """The process received SIGTERM (inside ``signals_raise``)."""


# The signals taken inside signals_raise, in order (cleared as it starts).
_TAKEN: list = []


@contextlib.contextmanager
def signals_raise():
    """Within the block SIGTERM raises Terminated and SIGINT KeyboardInterrupt (where
    Python's own handler was in place: an ignored SIGINT stays ignored), each recorded for
    ``raise_if_signalled``; the previous handlers afterwards. In the main thread only,
    where Python takes signals; elsewhere nothing changes."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def terminate(signum, frame):
        _TAKEN.append(signum)
        raise Terminated

    def interrupt(signum, frame):
        _TAKEN.append(signum)
        raise KeyboardInterrupt

    _TAKEN.clear()
    previous_term = signal.signal(signal.SIGTERM, terminate)
    previous_int = signal.getsignal(signal.SIGINT)
    if previous_int is signal.default_int_handler:
        signal.signal(signal.SIGINT, interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous_term)
        if previous_int is signal.default_int_handler:
            signal.signal(signal.SIGINT, previous_int)


def raise_if_signalled() -> None:
    """Raises the exception of the first signal ``signals_raise`` took, if any: a no-op
    unless that exception was swallowed where it was raised (module docstring)."""
    if _TAKEN:
        raise Terminated if _TAKEN[0] == signal.SIGTERM else KeyboardInterrupt
