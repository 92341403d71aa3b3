"""make_controller: the controller side of the diagram (DESIGN.md section 2), wired against
the station's ports and a pose estimator's, so the same controller drives the simulated and
the hardware station."""

from __future__ import annotations

import dataclasses as dc

from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from vfm_drake.config import ControllerParams
from vfm_drake.control.position_controller import PositionController
from vfm_drake.control.steering_frame import SteeringFrame
from vfm_drake.control.supervisor import Algorithm1Supervisor


@dc.dataclass
class Controller:
    """The controller's systems, for logging their ports."""

    supervisor: Algorithm1Supervisor
    position_controller: PositionController
    steering_frame: SteeringFrame
    goal: ConstantVectorSource


def make_controller(builder: DiagramBuilder, *, station, estimator, params: ControllerParams,
                    goal) -> Controller:
    """Adds Algorithm1Supervisor, PositionController (eq. 14) and SteeringFrame to
    ``builder`` and connects them:

    - from ``estimator``: ``estimated_state`` (r, phi, psi) and ``measurement_valid``;
    - from ``station``: ``steering_angle_measured`` (to SteeringFrame and the
      supervisor); to ``station``: ``steering_angle_command`` and ``motor_command``.

    ``goal`` is (r_g [m], phi_g [rad], psi_g [rad]).
    """
    supervisor = builder.AddNamedSystem("algorithm1_supervisor", Algorithm1Supervisor(params))
    position = builder.AddNamedSystem("position_controller", PositionController(
        params.period_s, max(1, round(params.position_filter_window_s / params.period_s))))
    frame = builder.AddNamedSystem("steering_frame", SteeringFrame(
        params.period_s, params.steering_max_lead_rad))
    goal_source = builder.AddNamedSystem("goal", ConstantVectorSource(list(goal)))
    estimate = estimator.GetOutputPort("estimated_state")
    for sink in (supervisor.GetInputPort("estimated_state"),
                 position.GetInputPort("estimated_state"),
                 frame.GetInputPort("estimated_state")):
        builder.Connect(estimate, sink)
    builder.Connect(estimator.GetOutputPort("measurement_valid"),
                    supervisor.GetInputPort("measurement_valid"))
    builder.Connect(goal_source.get_output_port(), supervisor.GetInputPort("goal"))
    builder.Connect(supervisor.GetOutputPort("position_target"),
                    position.GetInputPort("position_target"))
    builder.Connect(position.GetOutputPort("theta"), supervisor.GetInputPort("position_theta"))
    builder.Connect(position.GetOutputPort("position_estimate"),
                    supervisor.GetInputPort("position_estimate"))
    builder.Connect(supervisor.GetOutputPort("theta"), frame.GetInputPort("theta"))
    builder.Connect(supervisor.GetOutputPort("steering_deadband"),
                    frame.GetInputPort("deadband"))
    for sink in (frame.GetInputPort("steering_angle_measured"),
                 supervisor.GetInputPort("steering_angle_measured")):
        builder.Connect(station.GetOutputPort("steering_angle_measured"), sink)
    builder.Connect(frame.GetOutputPort("steering_angle_command"),
                    station.GetInputPort("steering_angle_command"))
    builder.Connect(supervisor.GetOutputPort("motor_command"),
                    station.GetInputPort("motor_command"))
    return Controller(supervisor, position, frame, goal_source)
