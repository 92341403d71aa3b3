"""make_controller: the controller side of the diagram (docs/design.md, "Station boundary"),
wired against the station's ports and a pose estimator's, so that the same controller
drives the simulated and the hardware station."""

from __future__ import annotations

import dataclasses as dc

from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from vfm_drake.config import ControllerParams
from vfm_drake.control.steering_frame import SteeringFrame
from vfm_drake.control.supervisor import Algorithm1Supervisor
from vfm_drake.estimation.pose_window import PoseWindow

# The PoseWindow outputs the supervisor reads, by the same names.
_FILTERED = ("com_position", "com_position_smoothed", "psi_unwrapped", "psi_smoothed",
             "psidot")


@dc.dataclass
class Controller:
    """The controller's systems, for logging their ports."""

    supervisor: Algorithm1Supervisor
    pose_window: PoseWindow
    steering_frame: SteeringFrame
    goal: ConstantVectorSource


def make_controller(builder: DiagramBuilder, *, station, estimator, params: ControllerParams,
                    goal) -> Controller:
    """Adds a PoseWindow, the Algorithm1Supervisor and a SteeringFrame to ``builder`` and
    connects them:

    - from ``estimator``: ``estimated_state`` (r, phi, psi) to the PoseWindow and the
      supervisor, and ``measurement_valid``;
    - from ``station``: ``steering_angle_measured`` (to SteeringFrame and the
      supervisor); to ``station``: ``steering_angle_command`` (SteeringFrame's, from the
      supervisor's aim and deadband) and ``motor_command`` (the supervisor's).

    ``goal`` is (r_g [m], phi_g [rad], psi_g [rad]).
    """
    supervisor = builder.AddNamedSystem("algorithm1_supervisor", Algorithm1Supervisor(params))
    window = builder.AddNamedSystem("pose_window", PoseWindow(
        period_s=params.period_s, position_window_s=params.position_filter_window_s,
        rate_window_s=params.rate_window_s))
    frame = builder.AddNamedSystem("steering_frame", SteeringFrame(
        params.period_s, params.steering_max_lead_rad))
    goal_source = builder.AddNamedSystem("goal", ConstantVectorSource(list(goal)))
    estimate = estimator.GetOutputPort("estimated_state")
    builder.Connect(estimate, supervisor.GetInputPort("estimated_state"))
    builder.Connect(estimate, window.GetInputPort("estimated_state"))
    builder.Connect(estimator.GetOutputPort("measurement_valid"),
                    supervisor.GetInputPort("measurement_valid"))
    builder.Connect(goal_source.get_output_port(), supervisor.GetInputPort("goal"))
    for name in _FILTERED:
        builder.Connect(window.GetOutputPort(name), supervisor.GetInputPort(name))
    builder.Connect(supervisor.GetOutputPort("steering_aim"),
                    frame.GetInputPort("steering_aim"))
    builder.Connect(supervisor.GetOutputPort("steering_deadband"),
                    frame.GetInputPort("deadband"))
    for sink in (frame.GetInputPort("steering_angle_measured"),
                 supervisor.GetInputPort("steering_angle_measured")):
        builder.Connect(station.GetOutputPort("steering_angle_measured"), sink)
    builder.Connect(frame.GetOutputPort("steering_angle_command"),
                    station.GetInputPort("steering_angle_command"))
    builder.Connect(supervisor.GetOutputPort("motor_command"),
                    station.GetInputPort("motor_command"))
    return Controller(supervisor, window, frame, goal_source)
