"""PositionController: the position law of Nahum & Sintov (eq. 14)."""

from __future__ import annotations

import math

from pydrake.systems.framework import LeafSystem


def position_law_theta(r: float, phi: float, r_goal: float, phi_goal: float) -> float:
    """Eq. 14: theta = atan2(k2, k1) - phi [rad], the steering angle relative to r-hat that
    points the vibration from the COM at (r, phi) towards (r_goal, phi_goal) [m, rad];
    wrapped to [-pi, pi). With the goal at O it is pi (towards O) for any r > 0."""
    k1 = r_goal * math.cos(phi_goal) - r * math.cos(phi)
    k2 = r_goal * math.sin(phi_goal) - r * math.sin(phi)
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

    - ``estimated_state`` (3): (r [m], phi [rad], psi [rad]) of the object in O.
    - ``position_target`` (2): (r_goal [m], phi_goal [rad]).
    - ``theta`` (1): steering angle relative to r-hat [rad], in [-pi, pi).

    Stateless and direct-feedthrough; the supervisor samples it at its own rate.
    """

    def __init__(self):
        LeafSystem.__init__(self)
        self._state_port = self.DeclareVectorInputPort("estimated_state", 3)
        self._target_port = self.DeclareVectorInputPort("position_target", 2)
        self._theta_port = self.DeclareVectorOutputPort("theta", 1, self._calc_theta)

    def _calc_theta(self, context, output):
        r, phi, _ = self._state_port.Eval(context).tolist()
        r_goal, phi_goal = self._target_port.Eval(context).tolist()
        output.SetAtIndex(0, position_law_theta(r, phi, r_goal, phi_goal))
