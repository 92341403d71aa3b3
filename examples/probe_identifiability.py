"""How well a probe log pins the hidden gripper's fields, from the Jacobian of identify's
residuals at the truth (docs/calibration.md, "The flaky SIL recovery").

Without ``--logs``: the protocol (``--protocol``, short by default) probed in simulation on
the hidden gripper (calibration.hidden_gripper, the pose_noise camera with ``--seeds``),
and each field's 1-sigma [% of its value] with unit-variance residuals, the pose delay
and the start errors marginalised (s^2 (J^T J)^-1 with s = 1: the camera's white noise),
and the flattest direction. With ``--logs`` (e.g. SIL logs of examples/sil_recovery.py):
each log's linearised fit error at the truth, delta = -(J^T J)^-1 J^T r, and each
segment's share of it. The Jacobian: central differences, 2 % of each field, +-5 ms of
delay, +-half a camera sigma of every segment's start.

    PYTHONPATH=. python examples/probe_identifiability.py --seeds 3 5 7 11
    PYTHONPATH=. python examples/probe_identifiability.py --logs /tmp/sil/sil-*.lcmlog
"""

from __future__ import annotations

import argparse
import os
import tempfile

import numpy as np

from vfm_drake.calibration.hidden_gripper import HIDDEN_FIELDS
from vfm_drake.calibration.identify import pose_weights, residuals
from vfm_drake.calibration.probe import run_probe
from vfm_drake.calibration.probe_log import read_probe_log
from vfm_drake.calibration.replay import with_fields
from vfm_drake.config import load_scenario

FIELDS = list(HIDDEN_FIELDS)
NAMES = ["ecc", "mu_s", "mu_k", "grip", "patch"]
STEP = 0.02           # relative step of the fields
DELAY_STEP_S = 0.005  # step of the pose delay [s]


def jacobian(scenario, log) -> tuple[np.ndarray, np.ndarray]:
    """The residuals at ``scenario`` and their Jacobian: per unit relative change of each
    field, per ms of delay, per camera sigma of each segment's start x, y and psi."""
    values = np.array([HIDDEN_FIELDS[f] for f in FIELDS])

    def r(scale=None, delay=0.0, errors=None):
        fields = dict(zip(FIELDS, values * (1.0 if scale is None else scale)))
        return np.concatenate(residuals(with_fields(scenario, fields), log, delay_s=delay,
                                        start_errors=errors))

    base = r()
    columns = []
    for i in range(len(FIELDS)):
        step = np.ones(len(FIELDS))
        step[i] += STEP
        back = 2.0 - step
        columns.append((r(step) - r(back)) / (2 * STEP))
    columns.append((r(delay=DELAY_STEP_S) - r(delay=-DELAY_STEP_S)) / (2e3 * DELAY_STEP_S))
    sigmas = 1.0 / pose_weights(scenario)
    count = len(log.segments)
    edges = np.cumsum([0] + [3 * (len(s.hold_poses) + len(s.times)) for s in log.segments])
    for c in range(3):  # a segment's start acts on that segment alone
        errors = np.zeros((count, 3))
        errors[:, c] = 0.5 * sigmas[c]
        change = r(errors=errors) - r(errors=-errors)
        for k in range(count):
            column = np.zeros_like(change)
            column[edges[k]:edges[k + 1]] = change[edges[k]:edges[k + 1]]
            columns.append(column)
    return base, np.column_stack(columns)


def _percent(values) -> str:
    return " ".join(f"{n} {100 * v:+.2f}" for n, v in zip(NAMES, values))


def report_sigmas(protocol: str, seed: int) -> None:
    truth = with_fields(load_scenario(overrides=[f"{{camera: {{seed: {seed}}}}}"]),
                        HIDDEN_FIELDS)
    with tempfile.TemporaryDirectory() as directory:
        path = os.path.join(directory, "probe.lcmlog")
        run_probe(scenario=truth, log_path=path, protocol=protocol)
        log = read_probe_log(path)
    base, J = jacobian(truth, log)
    covariance = np.linalg.pinv(J.T @ J)[:len(FIELDS) + 1, :len(FIELDS) + 1]
    sigma = np.sqrt(np.diag(covariance))
    print(f"{protocol} protocol, seed {seed}: residual RMS at the truth "
          f"{np.sqrt(np.mean(base ** 2)):.2f}; 1-sigma % "
          + " ".join(f"{n} {100 * s:.2f}" for n, s in zip(NAMES, sigma))
          + f" delay {sigma[-1]:.2f} ms")
    variances, vectors = np.linalg.eigh(covariance[:len(FIELDS), :len(FIELDS)])
    print(f"   flattest: 1-sigma {100 * np.sqrt(variances[-1]):.2f} % along "
          + " ".join(f"{n} {v:+.2f}" for n, v in zip(NAMES, vectors[:, -1])))


def report_log(path: str) -> None:
    truth = with_fields(load_scenario(), HIDDEN_FIELDS)
    log = read_probe_log(path)
    base, J = jacobian(truth, log)
    inverse = np.linalg.pinv(J.T @ J)
    delta = -inverse @ J.T @ base
    print(f"{os.path.basename(path)}: linearised error % {_percent(delta)} "
          f"delay {delta[len(FIELDS)]:+.1f} ms")
    edges = np.cumsum([0] + [3 * (len(s.hold_poses) + len(s.times)) for s in log.segments])
    for segment, a, b in zip(log.segments, edges, edges[1:]):
        share = -inverse @ J[a:b].T @ base[a:b]
        print(f"   {segment.name[:44]:44s} {_percent(share)}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--protocol", default="short")
    parser.add_argument("--seeds", type=int, nargs="*", default=[3])
    parser.add_argument("--logs", nargs="*", default=[])
    args = parser.parse_args()
    if args.logs:
        for path in args.logs:
            report_log(path)
        return
    for seed in args.seeds:
        report_sigmas(args.protocol, seed)


if __name__ == "__main__":
    main()
