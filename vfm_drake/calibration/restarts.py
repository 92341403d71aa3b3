"""minimise: scipy.optimize.least_squares restarted from its optimum while it gains, for
identify's fit."""

from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares

# least_squares' ftol and xtol: the cost's noise floor is its own chi-square spread (of
# the order of the square root of the frames), far above 1e-4 of it.
TOLERANCE = 1e-4
# least_squares is restarted from its optimum's fields while a restart
# lowers the cost by more than this fraction of it, at most RESTARTS times (minimise).
RESTART_GAIN = 0.002
RESTARTS = 4


def minimise(fun, x0, jac, bounds, max_evaluations: int, fields: int):
    """least_squares (trust region reflective) from ``x0``, restarted from its optimum's
    fields and delay (its first ``fields`` variables) with the start errors at 0 again,
    while a restart lowers the cost by more than RESTART_GAIN of it (at most RESTARTS
    times) and the runs together have made fewer than ``max_evaluations`` evaluations
    (each run at most what is left).

    In the valley of the friction coefficients, the grip and the patch radius the start
    errors take up part of a field's error, and the fit stops where a step's gain is
    below ftol, short of the optimum: through the SIL one run from the defaults stopped
    at twice the cost of the optimum near the truth (mu_s +9.6 %); restarted so it
    reached that cost (30.9 against 30.3 from the truth; mu_s +5.9 %, the others within
    1.2 %). Restarted from the whole optimum (a fresh trust region only), it stayed."""
    fit, used = None, 0
    for _ in range(1 + RESTARTS):
        if used >= max_evaluations:
            break
        start = x0 if fit is None else np.concatenate([fit.x[:fields], x0[fields:]])
        again = least_squares(fun, start, jac=jac, bounds=bounds,
                              x_scale="jac", max_nfev=max_evaluations - used, method="trf",
                              ftol=TOLERANCE, xtol=TOLERANCE)
        used += again.nfev
        gained = fit is None or again.cost < (1.0 - RESTART_GAIN) * fit.cost
        if fit is None or again.cost < fit.cost:
            fit = again
        if not gained:
            break
    return fit
