"""``preexec_fn`` for the tests that interrupt a command with SIGINT, as a terminal's Ctrl+C
does: a shell starts background jobs with SIGINT ignored, a child inherits that, and Python
then installs no KeyboardInterrupt handler, so a suite run with ``&`` or ``nohup`` would
test a command that cannot be interrupted. The child gets SIGINT's default action back."""

import signal


def sigint_default() -> None:
    """Restores SIGINT's default action in the child (between fork and exec)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
