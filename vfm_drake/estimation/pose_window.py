"""PoseWindow: the controller's filter of the pose estimate, a sliding window of samples."""

from __future__ import annotations

import math
import typing

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem, ValueProducer

from vfm_drake.physics.angles import wrap_to_pi


class PoseWindow(LeafSystem):
    """The pose estimate filtered over the last few camera frames: the COM position now and
    smoothed, the orientation unwrapped, smoothed and its rate (docs/design.md,
    "Controller additions").

    .. pydrake_system::

        name: PoseWindow
        input_ports:
        - estimated_state
        output_ports:
        - com_position
        - com_position_smoothed
        - psi_unwrapped
        - psi_smoothed
        - psidot

    - ``estimated_state`` (3): (r [m], phi [rad], psi [rad]) of the object in O, sampled
      every ``period_s`` [s] (the camera period) at t = 0, period_s, ...
    - ``com_position`` (2): the COM (x, y) [m] in O now: the least-squares line through the
      position window evaluated at the current sample. Unlike the mean it does not lag a
      COM moving at constant velocity, and it is quieter than one estimate, so a
      tolerance is not met early by one frame's noise.
    - ``com_position_smoothed`` (2): the COM (x, y) [m] in O, the position window's mean:
      the pose noise cut by sqrt(n), lagging a moving COM by half the window.
    - ``psi_unwrapped`` (1): psi_hat [rad] made continuous across +-pi (each sample within
      pi of the previous one).
    - ``psi_smoothed`` (1): the mean of the orientation window [rad] (unwrapped): the
      orientation of an object at rest.
    - ``psidot`` (1): psidot_hat [rad/s], the least-squares slope of the orientation
      window; nan until the window is full.

    The position window holds n = max(1, round(position_window_s / period_s)) samples, the
    orientation window max(2, round(rate_window_s / period_s) + 1), each including the
    current estimate (direct feedthrough) and the last ones sampled before it; until a
    window is full it holds the samples so far. The discrete state holds the past samples,
    stored every ``period_s``: a system updating at the same tick (the supervisor) reads
    the outputs of the samples stored before it plus the current estimate.
    """

    def __init__(self, *, period_s: float, position_window_s: float, rate_window_s: float):
        LeafSystem.__init__(self)
        if not period_s > 0.0:
            raise ValueError(f"period_s = {period_s}: must be > 0")
        self._period = period_s
        self.position_samples = max(1, round(position_window_s / period_s))
        self.psi_samples = max(2, round(rate_window_s / period_s) + 1)
        # For each window length n: the sample index about the window's centre, k, and k.k.
        self._centred = {n: (k, k @ k) for n in range(
            2, max(self.position_samples, self.psi_samples) + 1)
            for k in [np.arange(n) - 0.5 * (n - 1)]}
        self._state_port = self.DeclareVectorInputPort("estimated_state", 3)
        # (count, then the last count <= n - 1 positions x, y [m], oldest first)
        self._positions_index = self.DeclareDiscreteState(2 * (self.position_samples - 1) + 1)
        # (count, then the last count <= n - 1 unwrapped psi [rad], oldest first)
        self._psi_index = self.DeclareDiscreteState(self.psi_samples)
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._record)
        self._filtered = self.DeclareCacheEntry(
            "the filtered pose", ValueProducer(allocate=AbstractValue.Make(None).Clone,
                                               calc=self._calc_filtered),
            {self._state_port.ticket(), self.discrete_state_ticket(self._positions_index),
             self.discrete_state_ticket(self._psi_index)})
        for name, size in (("com_position", 2), ("com_position_smoothed", 2),
                           ("psi_unwrapped", 1), ("psi_smoothed", 1), ("psidot", 1)):
            self.DeclareVectorOutputPort(name, size, self._copy_output(name),
                                         prerequisites_of_calc={self._filtered.ticket()})

    def _copy_output(self, name):
        def calc(context, output):
            output.SetFromVector(getattr(self._filtered.Eval(context), name))
        return calc

    def _current_xy(self, context):
        r, phi, _ = self._state_port.Eval(context).tolist()
        return r * math.cos(phi), r * math.sin(phi)

    def _record(self, context, discrete_state):
        if self.position_samples > 1:
            history = context.get_discrete_state(self._positions_index).value().copy()
            history[1:-2] = history[3:]
            history[-2:] = self._current_xy(context)
            history[0] = min(self.position_samples - 1, history[0] + 1)
            discrete_state.set_value(self._positions_index, history)
        history = context.get_discrete_state(self._psi_index).value().copy()
        history[1:-1] = history[2:]
        history[-1] = self._filtered.Eval(context).psi_unwrapped[0]
        history[0] = min(self.psi_samples - 1, history[0] + 1)
        discrete_state.set_value(self._psi_index, history)

    def _calc_filtered(self, context, value):
        # The windows, oldest first, the current estimate last.
        history = context.get_discrete_state(self._positions_index).value()
        count = int(history[0])
        positions = np.concatenate((history[len(history) - 2 * count:],
                                    self._current_xy(context))).reshape(count + 1, 2)
        history = context.get_discrete_state(self._psi_index).value()
        count = int(history[0])
        psi = float(self._state_port.Eval(context)[2])
        if count > 0:
            psi = history[-1] + wrap_to_pi(psi - history[-1])
        psis = np.concatenate((history[len(history) - count:], (psi,)))
        # The least-squares lines through them; means as numpy.mean computes them.
        mean = np.add.reduce(positions, axis=0) / len(positions)
        fit = positions[-1]
        if len(positions) >= 2:
            k, kk = self._centred[len(positions)]
            fit = mean + (k @ positions / kk) * k[-1]
        psidot = math.nan
        if len(psis) == self.psi_samples:
            k, kk = self._centred[len(psis)]
            psidot = float(k @ psis) / (float(kk) * self._period)
        value.set_value(_Filtered(fit, mean, (psi,), (float(np.add.reduce(psis) / len(psis)),),
                                  (psidot,)))


class _Filtered(typing.NamedTuple):
    """The outputs at one sample, as the ports name them."""

    com_position: np.ndarray
    com_position_smoothed: np.ndarray
    psi_unwrapped: tuple
    psi_smoothed: tuple
    psidot: tuple
