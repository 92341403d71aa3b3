"""The supervisor's phases and failure reasons, shared by the controller, the trial runner
and the plots."""

from __future__ import annotations

import enum


class Phase(enum.IntEnum):
    """The supervisor's phases, in the order of Algorithm 1 (line numbers of the paper)."""

    MOVE_TO_COM = 0       # lines 2-5: theta = pi by eq. 14, pulsed drive
    INITIATE_CIRCLE = 1   # line 7: theta = 0 at omega_o until r = r_c
    KICK = 2              # line 8: theta = +-theta_dt for Delta_t
    ROTATE = 3            # lines 9-11: theta = pi at omega_o until |psi - psi_g| < eps_psi
    RETURN_TO_COM = 4     # lines 13-16: theta = pi by eq. 14, pulsed drive
    ALIGN = 5             # ours: psi to within eps_psi at O by the shaft, motor off
    MOVE_TO_GOAL = 6      # lines 18-24: eq. 14 towards (r_g, phi_g), pulsed drive
    DONE = 7              # line 25: stopped at the goal
    FAILED = 8            # timeout or marker lost: stopped


class Failure(enum.IntEnum):
    NONE = 0
    TIMEOUT = 1
    ESTIMATE_LOST = 2
