"""make_controller: the controller side of the diagram (docs/design.md, "Station boundary"),
wired against the station's ports and a pose estimator's, so that the same controller
drives the simulated and the hardware station."""

from __future__ import annotations

import dataclasses as dc

from pydrake.systems.framework import DiagramBuilder, OutputPort
from pydrake.systems.primitives import ConstantVectorSource

from vfm_drake.config import ControllerParams
from vfm_drake.control.steering_frame import add_lead_limit
from vfm_drake.control.supervisor import Algorithm1Supervisor
from vfm_drake.estimation.pose_filter import PoseFilter, PoseFilterParams, pose_filter_params

# The estimator's outputs PoseFilter reads.
_MEASURED = ("estimated_state", "measurement_valid", "measurement_time")


@dc.dataclass
class Controller:
    """The controller's systems, for logging their ports; ``steering_angle_command`` is the
    lead limit's output the station takes (its primitives added to the builder itself)."""

    supervisor: Algorithm1Supervisor
    pose_filter: PoseFilter
    steering_angle_command: OutputPort
    goal: ConstantVectorSource


def make_controller(builder: DiagramBuilder, *, station, estimator, params: ControllerParams,
                    goal, camera=None, erm=None, drift_speed=None,
                    kernels: str = "compiled") -> Controller:
    """Adds a PoseFilter, the Algorithm1Supervisor and a lead limit (LeadLimit's primitives,
    steering_frame.add_lead_limit) to ``builder`` and connects them:

    - from ``estimator``: ``estimated_state``, ``measurement_valid`` and
      ``measurement_time`` to the PoseFilter, whose estimate (pose, rates, valid) the
      supervisor decides and steers by, predicting it itself from the filter's
      ``filter_state`` (the same numbers as the filter's ``estimate`` output, without a
      callback of the filter each time);
    - from ``station``: ``steering_angle_measured`` (to the lead limit, the supervisor and
      the PoseFilter); to ``station``: ``steering_angle_command`` (the lead limit's, of the
      supervisor's ``steering_alpha``: its aim sampled as a SteeringFrame would, in the
      supervisor's own callback) and ``motor_command`` (the supervisor's, which the
      PoseFilter also takes: the drive is its known input).

    ``goal`` is (r_g [m], phi_g [rad], psi_g [rad]). ``camera`` (a scenario's
    CameraParams) gives the filter its frame rate and measurement noise (``pose_noise``);
    without it the filter runs at the supervisor's period with PoseFilterParams' noise.
    ``erm`` (a scenario's ErmParams) gives it the rotor's lag (else PoseFilterParams'),
    ``drift_speed`` (config.cyclic_radius.shaft_drift_speed) its prior for a drive's drift.
    The filter reports psidot unknown while its sigma exceeds half the settle rate;
    ``kernels`` (a scenario's ``simulation.kernels``) says whether the filter's arithmetic
    and the supervisor's decisions run compiled or interpreted.
    """
    spin_bound = 0.5 * params.settle_rate_rad_s
    if camera is None:
        filter_params = PoseFilterParams(spin_sigma_bound_rad_s=spin_bound)
        rate_hz = 1.0 / params.period_s
    else:
        filter_params = pose_filter_params(camera, erm, spin_sigma_bound_rad_s=spin_bound)
        rate_hz = camera.frame_rate_hz
    pose_filter = builder.AddNamedSystem("pose_filter",
                                         PoseFilter(filter_params, rate_hz, drift_speed,
                                                    kernels=kernels))
    supervisor = builder.AddNamedSystem("algorithm1_supervisor",
                                        Algorithm1Supervisor(params, pose_filter,
                                                             kernels=kernels))
    lead = add_lead_limit(builder, params.steering_max_lead_rad, "lead_limit_")
    goal_source = builder.AddNamedSystem("goal", ConstantVectorSource(list(goal)))
    for name in _MEASURED:
        builder.Connect(estimator.GetOutputPort(name), pose_filter.GetInputPort(name))
    builder.Connect(pose_filter.GetOutputPort("filter_state"),
                    supervisor.GetInputPort("filter_state"))
    builder.Connect(goal_source.get_output_port(), supervisor.GetInputPort("goal"))
    builder.Connect(supervisor.GetOutputPort("steering_alpha"), lead.alpha)
    for sink in (*lead.measured, supervisor.GetInputPort("steering_angle_measured"),
                 pose_filter.GetInputPort("steering_angle_measured")):
        builder.Connect(station.GetOutputPort("steering_angle_measured"), sink)
    builder.Connect(lead.command, station.GetInputPort("steering_angle_command"))
    for sink in (station.GetInputPort("motor_command"),
                 pose_filter.GetInputPort("motor_command")):
        builder.Connect(supervisor.GetOutputPort("motor_command"), sink)
    return Controller(supervisor, pose_filter, lead.command, goal_source)
