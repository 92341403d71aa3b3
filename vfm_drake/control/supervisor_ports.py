"""Algorithm1Supervisor's ports and state: how the values it decides by reach it (its input
ports and one update's readings of them), how its state record is unpacked (once per
process its layout, from tick to tick the record itself) and how the slots of its state
leave it (the state output ports): the plumbing, apart from the decisions in
supervisor.py."""

from __future__ import annotations

import functools
import math
import operator

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from vfm_drake.control.named_state import StateLayout
from vfm_drake.control.readings import Readings

# The outputs that copy slots of the supervisor's state: (port, first slot's field, size).
COPIED_OUTPUTS = (("steering_deadband", "steering_deadband_rad", 1),
                  ("motor_command", "motor.frequency_hz", 3),
                  ("phase", "phase", 1), ("failure", "failure", 1))


class SupervisorInputs:
    """Declares the supervisor's input ports on ``system`` (in frame O):

    - ``estimate`` (7): the pose filter's (x [m], y [m], psi [rad], vx [m/s], vy [m/s],
      psidot [rad/s], valid), predicted to the evaluation's time (PoseFilter's
      ``estimate``): psi unwrapped, psidot nan until known, valid 1 while the estimate's
      covariance is within bound. One port, so that an update evaluates the filter once.
    - ``goal`` (3): (r_g [m], phi_g [rad], psi_g [rad]), read once, at initialisation,
      into the state (``read_goal_at_initialization``): a trial's goal is constant, and
      the readings and the aim then take it from the state they read anyway.
    - ``steering_angle_measured`` (1, optional): the shaft's encoder angle [rad].
    - ``filter_state`` (declared with ``pose_filter``, and then read instead of
      ``estimate``): that PoseFilter's output of the name, of which the estimate read is
      ``pose_filter.predict_estimate`` under the motor command the reader gives (the
      system's state slots that its ``motor_command`` output copies, to which the
      filter's ``motor_command`` is connected): the same numbers as the filter's
      ``estimate`` (the same kernel on the same values), without a Python callback of
      the filter at each reading (make_controller's wiring).
    """

    def __init__(self, system: LeafSystem, pose_filter=None):
        self.estimate = system.DeclareVectorInputPort("estimate", 7)
        self.goal = system.DeclareVectorInputPort("goal", 3)
        self.shaft = system.DeclareVectorInputPort("steering_angle_measured", 1)
        self._filter_state = self._predict = None
        self._filter_params = np.zeros(0)
        if pose_filter is not None:
            self._filter_state = system.DeclareVectorInputPort("filter_state",
                                                               pose_filter.state_size)
            self._predict = pose_filter.predict_estimate
            self._filter_params = pose_filter.kernel_params
        self._command = np.zeros(3)  # the motor command predict_estimate is given

    def read_goal_at_initialization(self, system: LeafSystem, state_index, layout) -> None:
        """Declares on ``system`` an initialisation event writing the goal, as its
        GoalState, into the slots ``goal.*`` of its state group ``state_index`` (laid out
        by ``layout``)."""
        x, y, psi = (layout.index(f"goal.{name}") for name in ("x_m", "y_m", "psi_rad"))

        def initialize(context, discrete_state):
            r_g, phi_g, psi_g = self.goal.Eval(context).tolist()
            state = discrete_state.get_mutable_value(state_index)
            state[x], state[y], state[psi] = r_g * math.cos(phi_g), r_g * math.sin(phi_g), psi_g

        system.DeclareInitializationDiscreteUpdateEvent(initialize)

    def estimate_source(self) -> tuple:
        """(the port the estimate is read from, whether that is ``filter_state``, the
        filter's kernel parameters or an empty array): for the compiled decisions, which
        predict the estimate from the filter's state with pose_filter_kernels.estimate."""
        if self._filter_state is not None:
            return self._filter_state, True, self._filter_params
        return self.estimate, False, self._filter_params

    def tickets(self) -> set:
        """The dependency tickets of the pose (what the aim is computed by, with the
        system's state: the motor command's and the goal's)."""
        tickets = {self.estimate.ticket()}
        if self._filter_state is not None:
            tickets.add(self._filter_state.ticket())
        return tickets

    def _estimate(self, context, t: float, command) -> list:
        """``estimate``'s 7 values at ``t`` [s], the context's time (predicted from
        ``filter_state`` if declared, under ``command``: the 3 motor command slots)."""
        if self._predict is not None:
            drive = self._command
            drive[0], drive[1], drive[2] = command
            return self._predict(self._filter_state.Eval(context), t, drive)
        return self.estimate.Eval(context).tolist()

    def pose(self, context, command) -> list:
        """(x [m], y [m], psi [rad]) of the COM now; ``command``: the system's motor
        command slots (3 floats)."""
        return self._estimate(context, context.get_time(), command)[:3]

    def read(self, context, translation_aim, command, goal) -> Readings:
        """The readings now; ``translation_aim(x, y)`` gives eq. 14's aim [rad] from the
        COM at (x, y) [m]; ``command``: the system's motor command slots (3 floats);
        ``goal``: its GoalState."""
        t = context.get_time()
        x, y, psi, vx, vy, psi_rate, valid = self._estimate(context, t, command)
        shaft = math.nan
        if self.shaft.HasValue(context):
            shaft = float(self.shaft.Eval(context)[0])
        return Readings(
            t, valid > 0.5, math.hypot(x, y), math.atan2(y, x), psi,
            psi_rate, goal.x_m, goal.y_m, goal.psi_rad, x, y, vx, vy, translation_aim(x, y),
            shaft)


@functools.cache
def shared_layout(record_type: type) -> StateLayout:
    """StateLayout(record_type), generated once per process and shared (a layout does not
    change once made; generating one is a millisecond of each campaign trial's building)."""
    return StateLayout(record_type)


class RecordCache:
    """An update's state record reused from one tick to the next: ``unpack(vector)`` gives
    the record last ``keep``-ed when ``vector`` (a context's state) holds exactly, bitwise,
    the vector packed from it, as it does from one tick to the next in a simulation
    (unpacking is a third of an update), else unpacks it afresh. Every field round-trips
    exactly (named_state), so either record gives the same update. ``values`` holds the
    kept vector's values while that vector is the one reused, else None (the output
    copies of such a context may differ from its slots: SupervisorOutputs.write)."""

    def __init__(self, layout: StateLayout):
        self._layout, self._record, self._bytes, self.values = layout, None, b"", None

    def unpack(self, vector):
        """The record of state ``vector`` (a numpy array), for an update to change."""
        record, self._record = self._record, None  # not reused if the update fails
        if record is not None and vector.tobytes() == self._bytes:
            return record
        self.values = None
        return self._layout.unpack(vector)

    def keep(self, record, packed, values: list) -> None:
        """Keeps ``record``, as packed to ``packed`` (a numpy array) with ``values``."""
        self._record, self._bytes, self.values = record, packed.tobytes(), values

    def forget(self) -> None:
        """The next ``unpack`` unpacks afresh."""
        self._record, self.values = None, None


class SupervisorOutputs:
    """Declares COPIED_OUTPUTS on ``system`` as state output ports, each over a discrete
    state group of its own holding a copy of its slots of the state vector laid out by
    ``layout`` (starting from ``initial``), which ``write`` refreshes at every update.
    A Python calc of each port would cost a callback whenever the state changed (the
    station, the steering and the run's monitor read them at every step); a state output
    port is evaluated by Drake alone, with the same values at the same times. ``groups``:
    the output groups as (state group index, first slot, size), in COPIED_OUTPUTS' order."""

    def __init__(self, system: LeafSystem, layout, initial):
        self.groups, self.state_index, slots = [], {}, []
        for name, field, size in COPIED_OUTPUTS:
            start = layout.index(field)
            index = system.DeclareDiscreteState(BasicVector(initial[start:start + size]))
            system.DeclareStateOutputPort(name, index)
            self.groups.append((int(index), start, size))  # an int: cheaper to pass
            self.state_index[name] = index
            slots += range(start, start + size)
        self._copied = operator.itemgetter(*slots)  # all the copied slots, to compare at once

    def write(self, discrete_state, packed, previous: list | None) -> list:
        """Copies the slots of ``packed`` (the state vector just computed, a numpy array)
        to the output groups of ``discrete_state``: those whose slots differ from
        ``previous`` (the values of the state vector whose copies the output groups hold
        now: the next state arrives initialised to the current one), or all of them
        without it. Returns ``packed``'s values. At most ticks a phase's drive and
        deadband stay, so this writes none or one of the four."""
        values = packed.tolist()
        if previous is not None and self._copied(values) == self._copied(previous):
            return values
        for index, start, size in self.groups:
            end = start + size
            if previous is None or values[start:end] != previous[start:end]:
                discrete_state.set_value(index, packed[start:end])
        return values
