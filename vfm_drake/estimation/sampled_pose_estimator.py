"""SampledPoseEstimator: the frame clock, latency, dropouts and hold-last-valid logic that
both pose estimators share (ArucoPoseEstimator, PoseNoiseEstimator)."""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

# frame_rng: the reference definition of a frame's random numbers, re-exported here.
from vfm_drake.estimation.frame_random import FrameRandom, frame_rng  # noqa: F401

# Fields of one queued measurement: r, phi, psi, valid, capture time.
_ENTRY = 5


class SampledPoseEstimator(LeafSystem):
    """Base of the pose estimators: a periodic discrete update at the camera's frame rate
    (offset 0) measures one frame, and the outputs are discrete state.

    Output ports (subclasses add the input ports):

    - ``estimated_state`` (3): (r [m], phi [rad], psi [rad]) of the COM in frame O, from
      the latest valid frame, phi and psi in (-pi, pi] (a camera sees psi modulo a turn);
      held while frames are invalid (zeros before the first).
    - ``measurement_valid`` (1): 1 when the latest released frame gave an estimate, else 0.
    - ``measurement_time`` (1): capture time [s] of the frame ``estimated_state`` comes
      from (-inf before the first valid frame).

    A frame captured at tick k is released ``latency_frames`` ticks later. With
    probability ``dropout_probability`` a frame is lost (drawn from (seed, k) by
    FrameRandom, stream 1; subclasses use their own streams). Subclasses
    implement ``_measure(context, frame) -> (r, phi, psi) or None``.
    """

    def __init__(self, *, frame_rate_hz: float, latency_frames: int = 0,
                 dropout_probability: float = 0.0, seed: int = 0):
        LeafSystem.__init__(self)
        self._rate = frame_rate_hz
        self._latency = latency_frames
        self._dropout = dropout_probability
        self._seed = seed
        self._dropout_random = FrameRandom(seed, 1)
        self._estimate_index = self.DeclareDiscreteState(BasicVector(np.zeros(3)))
        self._valid_index = self.DeclareDiscreteState(BasicVector([0.0]))
        self._time_index = self.DeclareDiscreteState(BasicVector([-math.inf]))
        pending = np.zeros(_ENTRY * latency_frames)
        pending[4::_ENTRY] = -math.inf
        self._queue_index = self.DeclareDiscreteState(BasicVector(pending)) \
            if latency_frames > 0 else None
        self.DeclarePeriodicDiscreteUpdateEvent(1.0 / frame_rate_hz, 0.0, self._update)
        self._estimate_port = self.DeclareStateOutputPort("estimated_state",
                                                          self._estimate_index)
        self._valid_port = self.DeclareStateOutputPort("measurement_valid", self._valid_index)
        self._time_port = self.DeclareStateOutputPort("measurement_time", self._time_index)
        # The indices as ints from here on: the bindings take an int faster than a
        # DiscreteStateIndex (three or four calls at every frame).
        self._estimate_index, self._valid_index, self._time_index = (
            int(self._estimate_index), int(self._valid_index), int(self._time_index))
        if self._queue_index is not None:
            self._queue_index = int(self._queue_index)

    @property
    def frame_rate_hz(self) -> float:
        return self._rate

    def _measure(self, context, frame: int):
        """(r, phi, psi) of frame ``frame`` from the subclass's input, or None."""
        raise NotImplementedError(f"{type(self).__name__} must define _measure")

    def _update(self, context, discrete_state):
        # Python floats and in-place writes: called at every frame (the next state arrives
        # initialised to the current one).
        t = context.get_time()
        frame = int(round(t * self._rate))
        measured = None
        if self._dropout == 0.0 or self._dropout_random.generator(frame).random() >= self._dropout:
            measured = self._measure(context, frame)
        entry = (0.0, 0.0, 0.0, 0.0, t) if measured is None else (*measured, 1.0, t)
        if self._queue_index is not None:
            queue = discrete_state.get_mutable_value(self._queue_index)
            released = tuple(queue[:_ENTRY].tolist())
            if self._latency > 1:
                queue[:-_ENTRY] = queue[_ENTRY:].copy()
            queue[-_ENTRY:] = entry
            entry = released
        if entry[3] > 0.5:
            estimate = discrete_state.get_mutable_value(self._estimate_index)
            estimate[0], estimate[1], estimate[2] = entry[:3]
            discrete_state.get_mutable_value(self._time_index)[0] = entry[4]
            discrete_state.get_mutable_value(self._valid_index)[0] = 1.0
        else:
            discrete_state.get_mutable_value(self._valid_index)[0] = 0.0
