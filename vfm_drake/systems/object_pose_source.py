"""ObjectPoseSource: the object's pose at each camera exposure, as SceneGraph wants it."""

from __future__ import annotations

import math

from pydrake.common.value import AbstractValue
from pydrake.geometry import FramePoseVector
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import BasicVector, LeafSystem


class ObjectPoseSource(LeafSystem):
    """Samples the object's state at each exposure of the camera and poses the object's
    SceneGraph frame there.

    .. pydrake_system::

        name: ObjectPoseSource
        input_ports:
        - object_state
        output_ports:
        - geometry_pose
        - exposed_pose

    - ``object_state`` (6): (r [m], phi [rad], psi [rad], rdot, phidot, psidot) in O.
    - ``geometry_pose`` (FramePoseVector): X_OB of the object's frame (B's origin at the
      COM on the object's underside, in O's plane).
    - ``exposed_pose`` (3): the same pose as (x [m], y [m], psi [rad]) in O.

    The sample is an unrestricted update every ``period_s`` (offset 0) and at
    initialisation, so the image is a zero-order hold at the camera's frame rate, and an
    estimator's discrete update at the same instant sees the frame just exposed (Drake
    handles unrestricted updates before discrete ones). Holding three numbers costs nothing;
    rendering happens only when someone evaluates the image. ``frame_id`` may be None where
    only ``exposed_pose`` is read (SpriteRenderer).
    """

    def __init__(self, *, frame_id, period_s: float):
        LeafSystem.__init__(self)
        self._frame_id = frame_id
        self._state_port = self.DeclareVectorInputPort("object_state", 6)
        # The held (x_OCom [m], y_OCom [m], psi [rad]) of the latest exposure.
        self._exposure_index = self.DeclareDiscreteState(BasicVector([0.0, 0.0, 0.0]))
        self.DeclareInitializationUnrestrictedUpdateEvent(self._expose)
        self.DeclarePeriodicUnrestrictedUpdateEvent(period_s, 0.0, self._expose)
        self._pose_port = self.DeclareAbstractOutputPort(
            "geometry_pose", lambda: AbstractValue.Make(FramePoseVector()), self._calc_pose,
            prerequisites_of_calc={self.discrete_state_ticket(self._exposure_index)})
        self._exposed_port = self.DeclareStateOutputPort("exposed_pose", self._exposure_index)

    def _expose(self, context, state):
        r, phi, psi = self._state_port.Eval(context)[:3]
        state.get_mutable_discrete_state(self._exposure_index).set_value(
            [r * math.cos(phi), r * math.sin(phi), psi])

    def _calc_pose(self, context, output):
        x, y, psi = context.get_discrete_state(self._exposure_index).value()
        poses = output.get_mutable_value()
        poses.clear()
        poses.set_value(self._frame_id, RigidTransform(RotationMatrix.MakeZRotation(psi),
                                                       [x, y, 0.0]))
