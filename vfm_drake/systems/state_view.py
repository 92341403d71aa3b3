"""Read-only numpy views of a context's discrete state: what a state output port gives,
read without evaluating the port.

A port's evaluation from Python costs about a microsecond (the cache lookup and the
binding's crossing); a numpy element read, a tenth of that. A view of a context's
discrete-state group stays current as long as the context lives: Drake's simulator
computes each discrete update into a buffer of its own and copies it into the context's
memory, which it never reallocates (tests/test_state_views.py checks this against the
ports through a simulation). Used where a value is read at every step (trial.RunMonitor).
"""

from __future__ import annotations

import numpy as np


def state_view(context, index) -> np.ndarray:
    """A read-only numpy view of discrete-state group ``index`` of ``context``."""
    view = context.get_discrete_state(index).get_value().view()
    view.flags.writeable = False
    return view
