"""PoseNoiseEstimator's frame update compiled (estimation/pose_noise_estimator.py): the
dropout draw, the measurement with its noise, the latency queue and the held outputs of
SampledPoseEstimator._update and PoseNoiseEstimator._measure, the same operations in the
same order, in one call of numba-compiled code.

The random numbers are numpy's own (frame_random.seed_frame, standard_normal,
standard_uniform on the estimator's FrameRandom generators), ``hypot`` is CPython's
(physics.jit), and cos, sin and atan2 are the C library's, as Python's math calls them:
the same numbers as the interpreted update. The marker's visibility is tested compiled
only inside its safe disc (perception.marker_pose.marker_visibility's ``safe_disc``);
elsewhere the kernel writes nothing and returns False, and the caller runs the
interpreted update for that frame. Frame O; SI units.
"""

from __future__ import annotations

import math

from vfm_drake.estimation.frame_random import seed_frame, standard_normal, standard_uniform
from vfm_drake.physics.jit import hypot

# ``params``: the noise sigmas, the safe disc, the dropout probability.
POSITION_SIGMA, ORIENTATION_SIGMA, DISC_X, DISC_Y, DISC_RADIUS, DROPOUT = range(6)
PARAMS_SIZE = 6
# Fields of one queued measurement: r, phi, psi, valid, capture time (as
# sampled_pose_estimator's queue).
_ENTRY = 5


def frame_update(truth, t, frame, params, noise_seeding, noise_pcg, noise_buffered,
                 noise_bitgen, dropout_seeding, dropout_pcg, dropout_buffered, dropout_bitgen,
                 queue, estimate, capture_time, valid) -> bool:
    """The estimator's update at time ``t`` [s], frame ``frame`` (in [0, 2**32)), from the
    station's ``truth`` (object_state), into the next state's groups ``queue`` (empty
    without latency), ``estimate``, ``capture_time`` and ``valid`` (which arrive holding
    the current state); the noise and dropout generators given by their FrameRandom's
    ``kernel_state``. Returns False, having written nothing, when the frame's pose must be
    tested for visibility outside the safe disc."""
    measured = params[DROPOUT] == 0.0
    if not measured:
        seed_frame(dropout_seeding, frame, dropout_pcg, dropout_buffered)
        measured = standard_uniform(dropout_bitgen) >= params[DROPOUT]
    entry_r, entry_phi, entry_psi, entry_valid = 0.0, 0.0, 0.0, 0.0
    if measured:
        r, phi, psi = truth[0], truth[1], truth[2]
        x, y = r * math.cos(phi), r * math.sin(phi)
        if not hypot(x - params[DISC_X], y - params[DISC_Y]) < params[DISC_RADIUS]:
            return False
        seed_frame(noise_seeding, frame, noise_pcg, noise_buffered)
        noise_x = standard_normal(noise_bitgen)
        noise_y = standard_normal(noise_bitgen)
        noise_psi = standard_normal(noise_bitgen)
        x += params[POSITION_SIGMA] * noise_x
        y += params[POSITION_SIGMA] * noise_y
        psi_hat = psi + params[ORIENTATION_SIGMA] * noise_psi
        entry_r, entry_phi = hypot(x, y), math.atan2(y, x)
        entry_psi, entry_valid = math.atan2(math.sin(psi_hat), math.cos(psi_hat)), 1.0
    entry_time = t
    if len(queue) > 0:  # release the oldest, queue this one
        released_r, released_phi, released_psi = queue[0], queue[1], queue[2]
        released_valid, released_time = queue[3], queue[4]
        for k in range(len(queue) - _ENTRY):
            queue[k] = queue[k + _ENTRY]
        end = len(queue) - _ENTRY
        queue[end], queue[end + 1], queue[end + 2] = entry_r, entry_phi, entry_psi
        queue[end + 3], queue[end + 4] = entry_valid, entry_time
        entry_r, entry_phi, entry_psi = released_r, released_phi, released_psi
        entry_valid, entry_time = released_valid, released_time
    if entry_valid > 0.5:
        estimate[0], estimate[1], estimate[2] = entry_r, entry_phi, entry_psi
        capture_time[0] = entry_time
        valid[0] = 1.0
    else:
        valid[0] = 0.0
    return True
