"""SteeringFrame: the shaft command from an absolute aim, continuous, with a deadband and a
lead limit."""

from __future__ import annotations

import math
import typing

from pydrake.systems.framework import (
    BasicVector,
    Diagram,
    DiagramBuilder,
    InputPort,
    LeafSystem,
    OutputPort,
)
from pydrake.systems.primitives import Adder, Gain, Saturation

from vfm_drake.physics.jit import jitable

_TWO_PI = 2.0 * math.pi


class SteeringFrame(Diagram):
    """The station's steering_angle_command from the aim alpha, kept continuous across the
    aim's 2 pi wraps.

    .. pydrake_system::

        name: SteeringFrame
        input_ports:
        - steering_aim
        - steering_angle_measured
        - deadband (optional)
        output_ports:
        - steering_angle_command

    - ``steering_aim`` (1): the shaft's wanted absolute direction alpha [rad] in O, on any
      2 pi branch.
    - ``steering_angle_measured`` (1): the shaft's encoder angle [rad]: where the command
      starts at initialisation (the estimate may not be valid yet), and what the command
      leads by at most ``max_lead_rad``.
    - ``deadband`` (1, optional) [rad]: the command moves only when the aim has left the
      deadband about it; infinite holds the shaft, 0 (or unconnected) follows every sample.
    - ``steering_angle_command`` (1): the absolute shaft direction [rad]: the 2 pi multiple
      of the aim nearest the previous command, so that the shaft never takes a full turn
      when the aim wraps; but never more than ``max_lead_rad`` from the measured angle
      (direct feedthrough from it).

    The lead limit is for the firmware's position loop (docs/design.md, "Steering
    actuator", "Controller additions"): its PI law saturates at 72 counts (9 degrees) of
    error, so a command further ahead does not turn the shaft faster, but winds up the
    integral term, which then leaves the shaft off its command for seconds.

    Sampled every ``period_s`` [s] (and at initialisation) by an AimBranch, whose state is
    the command before the lead limit; the command is held in between. The lead limit is
    a LeadLimit (Drake's primitives). The closed loop (control/controller.py) samples in
    the supervisor itself (supervisor_steering.py, the same branch_alpha) and uses the
    lead limit alone (add_lead_limit): one Python callback a steering period, not three.
    """

    def __init__(self, period_s: float, max_lead_rad: float = math.inf):
        Diagram.__init__(self)
        builder = DiagramBuilder()
        branch = builder.AddNamedSystem("aim_branch", AimBranch(period_s))
        lead = builder.AddNamedSystem("lead_limit", LeadLimit(max_lead_rad))
        builder.Connect(branch.GetOutputPort("alpha"), lead.GetInputPort("alpha"))
        builder.ExportInput(branch.GetInputPort("steering_aim"), "steering_aim")
        measured = "steering_angle_measured"
        builder.ExportInput(branch.GetInputPort(measured), measured)
        builder.ConnectInput(measured, lead.GetInputPort(measured))
        builder.ExportInput(branch.GetInputPort("deadband"), "deadband")
        builder.ExportOutput(lead.GetOutputPort("steering_angle_command"),
                             "steering_angle_command")
        builder.BuildInto(self)


class LeadLimit(Diagram):
    """SteeringFrame's lead limit: the command alpha, but never more than ``max_lead_rad``
    [rad] from the measured shaft angle, by Drake's primitives.

    .. pydrake_system::

        name: LeadLimit
        input_ports:
        - alpha
        - steering_angle_measured
        output_ports:
        - steering_angle_command

    ``alpha`` (1) [rad]: the sampled command (AimBranch's, or the supervisor's
    ``steering_alpha`` in the closed loop); ``steering_angle_measured`` (1) [rad]: the
    shaft's encoder angle; ``steering_angle_command`` (1) [rad]: measured + clamp(alpha -
    measured, -max_lead, max_lead), direct feedthrough from both (negation, sum,
    saturation, sum: no Python callback when the dynamics read it at every block).
    """

    def __init__(self, max_lead_rad: float = math.inf):
        Diagram.__init__(self)
        builder = DiagramBuilder()
        ports = add_lead_limit(builder, max_lead_rad)
        builder.ExportInput(ports.alpha, "alpha")
        measured = "steering_angle_measured"
        builder.ExportInput(ports.measured[0], measured)
        builder.ConnectInput(measured, ports.measured[1])
        builder.ExportOutput(ports.command, "steering_angle_command")
        builder.BuildInto(self)


class LeadLimitPorts(typing.NamedTuple):
    """The lead limit's ports in the builder add_lead_limit added it to: ``alpha`` and the
    two ``measured`` inputs (both to be given the encoder angle), the ``command`` output."""

    alpha: InputPort
    measured: tuple
    command: OutputPort


def add_lead_limit(builder: DiagramBuilder, max_lead_rad: float,
                   prefix: str = "") -> LeadLimitPorts:
    """Adds LeadLimit's four primitives to ``builder`` itself (names ``prefix`` + theirs),
    not inside a diagram of their own: the closed loop's command then costs no exported
    port's lookup at every block (make_controller)."""
    negated = builder.AddNamedSystem(prefix + "negated_measured", Gain(-1.0, 1))
    ahead = builder.AddNamedSystem(prefix + "lead_wanted", Adder(2, 1))
    lead = builder.AddNamedSystem(prefix + "lead",
                                  Saturation([-max_lead_rad], [max_lead_rad]))
    command = builder.AddNamedSystem(prefix + "command", Adder(2, 1))
    builder.Connect(negated.get_output_port(), ahead.get_input_port(1))
    builder.Connect(ahead.get_output_port(), lead.get_input_port())
    builder.Connect(lead.get_output_port(), command.get_input_port(1))
    return LeadLimitPorts(ahead.get_input_port(0),
                          (negated.get_input_port(), command.get_input_port(0)),
                          command.get_output_port())


@jitable
def nearest_branch(alpha: float, aim: float) -> float:
    """The 2 pi multiple of ``aim`` [rad] (any 2 pi branch) nearest ``alpha`` [rad]."""
    return aim + _TWO_PI * round((alpha - aim) / _TWO_PI)


def branch_alpha(alpha: float, aim: float, deadband: float) -> float | None:
    """The sampler's next alpha [rad] from the current ``alpha``, the ``aim`` [rad] (any 2 pi
    branch) and the ``deadband`` [rad]: the 2 pi multiple of the aim nearest alpha, or None
    (alpha stays) while that is within the deadband."""
    wanted = nearest_branch(alpha, aim)
    return wanted if abs(wanted - alpha) > deadband else None


class AimBranch(LeafSystem):
    """SteeringFrame's sampler: alpha, the 2 pi multiple of the aim nearest the previous
    alpha, moved only when the aim has left the deadband about it.

    .. pydrake_system::

        name: AimBranch
        input_ports:
        - steering_aim
        - steering_angle_measured
        - deadband (optional)
        output_ports:
        - alpha

    Ports as SteeringFrame's [rad]; ``alpha`` (1) is its discrete state, the command before
    the lead limit, initialised to the measured angle (the estimate may not be valid yet)
    and updated every ``period_s`` [s].
    """

    def __init__(self, period_s: float):
        LeafSystem.__init__(self)
        self._aim_port = self.DeclareVectorInputPort("steering_aim", 1)
        self._measured_port = self.DeclareVectorInputPort("steering_angle_measured", 1)
        self._deadband_port = self.DeclareVectorInputPort("deadband", 1)
        self._alpha_index = self.DeclareDiscreteState(BasicVector([0.0]))
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)
        self.DeclareStateOutputPort("alpha", self._alpha_index)

    def _update(self, context, discrete_state):
        # Called at every steering period: the state read and written in place (the next
        # state arrives initialised to the current one), the aim's branch inline; the aim
        # not evaluated at all while the deadband holds the shaft (no aim leaves it).
        deadband = (self._deadband_port.Eval(context)[0]
                    if self._deadband_port.HasValue(context) else 0.0)
        if deadband == math.inf:
            return
        state = discrete_state.get_mutable_value(self._alpha_index)
        wanted = branch_alpha(float(state[0]), self._aim_port.Eval(context)[0], deadband)
        if wanted is not None:
            state[0] = wanted

    def _initialize(self, context, discrete_state):
        # Where the shaft is: the estimate may not be valid yet.
        discrete_state.set_value(self._alpha_index,
                                 [self._measured_port.Eval(context)[0]])
