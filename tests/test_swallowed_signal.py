"""A signal whose exception Python swallows still ends the run: raised inside a
``__del__`` (as inside an import lock's weakref callback, where a Ctrl+C once left
`vfm-drake simulate` running to its end and exiting 0) it is only printed, so
errors.signals_raise records it and raise_if_signalled raises it again."""

import signal
import subprocess
import sys

import pytest
from interruptible import sigint_default

SCRIPT = """
import os, signal, sys
from vfm_drake.errors import Terminated, raise_if_signalled, signals_raise

class SignalsInDel:
    def __del__(self):
        os.kill(os.getpid(), {sig})

with signals_raise():
    item = SignalsInDel()
    del item                 # the handler's exception is raised in __del__: swallowed
    print("went on", flush=True)
    try:
        raise_if_signalled()
    except (KeyboardInterrupt, Terminated) as error:
        print("raised", type(error).__name__, flush=True)
        sys.exit(0)
print("not raised", flush=True)
"""


@pytest.mark.parametrize("sig, name", [(signal.SIGINT, "KeyboardInterrupt"),
                                       (signal.SIGTERM, "Terminated")])
def test_a_signal_swallowed_in_a_finaliser_is_raised_again(sig, name):
    run = subprocess.run([sys.executable, "-c", SCRIPT.format(sig=int(sig))],
                         capture_output=True, text=True, timeout=60,
                         preexec_fn=sigint_default)
    assert run.returncode == 0, run.stderr
    assert run.stdout.split("\n")[:2] == ["went on", f"raised {name}"]
    assert "Exception ignored" in run.stderr  # Python did swallow it there


def test_without_a_signal_nothing_is_raised():
    run = subprocess.run([sys.executable, "-c", "from vfm_drake.errors import "
                          "raise_if_signalled, signals_raise\nwith signals_raise():\n"
                          "    raise_if_signalled()\nprint('ok')"],
                         capture_output=True, text=True, timeout=60)
    assert (run.returncode, run.stdout.strip()) == (0, "ok")
