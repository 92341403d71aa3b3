"""PositionController: the position law of Nahum & Sintov (eq. 14)."""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import LeafSystem


def position_law_theta(r: float, phi: float, r_goal: float, phi_goal: float) -> float:
    """Eq. 14: theta = atan2(k2, k1) - phi [rad], the steering angle relative to r-hat that
    points the vibration from the COM at (r, phi) towards (r_goal, phi_goal) [m, rad];
    wrapped to [-pi, pi). With the goal at O it is pi (towards O) for any r > 0."""
    return _theta_from(r * math.cos(phi), r * math.sin(phi), phi, r_goal, phi_goal)


def _theta_from(x: float, y: float, phi: float, r_goal: float, phi_goal: float) -> float:
    """Eq. 14 from the COM position (x, y) [m] in O, relative to r-hat at phi [rad]."""
    k1 = r_goal * math.cos(phi_goal) - x
    k2 = r_goal * math.sin(phi_goal) - y
    theta = math.atan2(k2, k1) - phi
    return (theta + math.pi) % (2.0 * math.pi) - math.pi


class PositionController(LeafSystem):
    """Eq. 14, the partially stable position law: it drives the COM to a target position
    but leaves the orientation free.

    .. pydrake_system::

        name: PositionController
        input_ports:
        - estimated_state
        - position_target
        output_ports:
        - theta
        - position_estimate

    - ``estimated_state`` (3): (r [m], phi [rad], psi [rad]) of the object in O.
    - ``position_target`` (2): (r_goal [m], phi_goal [rad]).
    - ``theta`` (1): steering angle relative to r-hat [rad], in [-pi, pi).
    - ``position_estimate`` (2): the COM position (x, y) [m] in O now, for deciding
      where the object is: the least-squares line through the window's positions,
      evaluated at the current sample. A mean would lag by half the window (at the duty
      drive's 6 mm/s, 0.6 mm); the line does not at constant velocity, and its noise is
      sqrt(2 (2n + 1) / (n (n + 1))) of a single estimate's (0.57 for n = 12), so that a
      target's eps_r is not met early by one frame's noise. With ``window`` = 1 (or
      fewer than two samples yet), the current estimate.

    With ``window`` = 1, stateless. With ``window`` = n > 1 the direction to the target
    is taken from the mean COM position p_bar (in O, Cartesian) of the current estimate
    and the last n - 1 sampled every ``period_s`` [s], while theta stays relative to the
    current phi_hat: theta = atan2(p_target - p_bar) - phi_hat, so that SteeringFrame's
    alpha = phi_hat + theta points from p_bar to the target. The mean cuts the pose
    noise by sqrt(n); near the target (a few mm) the direction from a single noisy
    estimate jumps by tens of degrees, and a shaft that followed would drag the object
    round through the patch. Direct-feedthrough of the current estimate either way.
    """

    def __init__(self, period_s: float = 0.0, window: int = 1):
        LeafSystem.__init__(self)
        if window < 1 or (window > 1 and not period_s > 0.0):
            raise ValueError(f"window {window} needs window >= 1, and period_s > 0 if > 1")
        self._window = window
        self._state_port = self.DeclareVectorInputPort("estimated_state", 3)
        self._target_port = self.DeclareVectorInputPort("position_target", 2)
        prerequisites = {self._state_port.ticket(), self._target_port.ticket()}
        if window > 1:
            # (count, then the last window - 1 positions x, y [m], oldest first)
            self._history_index = self.DeclareDiscreteState(2 * (window - 1) + 1)
            self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._record)
            prerequisites.add(self.discrete_state_ticket(self._history_index))
        self._theta_port = self.DeclareVectorOutputPort(
            "theta", 1, self._calc_theta, prerequisites_of_calc=prerequisites)
        self._position_port = self.DeclareVectorOutputPort(
            "position_estimate", 2, self._calc_position, prerequisites_of_calc=prerequisites)

    def _current_xy(self, context):
        r, phi, _ = self._state_port.Eval(context).tolist()
        return r * math.cos(phi), r * math.sin(phi), phi

    def _record(self, context, discrete_state):
        history = context.get_discrete_state(self._history_index).value().copy()
        x, y, _ = self._current_xy(context)
        history[1:-2] = history[3:]
        history[-2:] = x, y
        history[0] = min(self._window - 1, history[0] + 1)
        discrete_state.set_value(self._history_index, history)

    def _window_xy(self, context):
        """The window's COM positions [m], oldest first, the current estimate last, as an
        (n, 2) array; and phi_hat [rad]."""
        x, y, phi = self._current_xy(context)
        positions = np.array([[x, y]])
        if self._window > 1:
            history = context.get_discrete_state(self._history_index).value()
            count = int(history[0])
            past = history[len(history) - 2 * count:].reshape(count, 2)
            positions = np.vstack([past, positions])
        return positions, phi

    def _calc_theta(self, context, output):
        positions, phi = self._window_xy(context)
        x, y = positions.mean(axis=0)
        r_goal, phi_goal = self._target_port.Eval(context).tolist()
        output.SetAtIndex(0, _theta_from(float(x), float(y), phi, r_goal, phi_goal))

    def _calc_position(self, context, output):
        positions, _ = self._window_xy(context)
        n = len(positions)
        if n < 2:
            output.SetFromVector(positions[-1])
            return
        k = np.arange(n) - 0.5 * (n - 1)  # sample index about the window's centre
        slope = k @ positions / (k @ k)
        output.SetFromVector(positions.mean(axis=0) + slope * k[-1])
