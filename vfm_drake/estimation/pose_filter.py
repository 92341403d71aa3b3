"""PoseFilter: a Kalman filter over the object's planar pose and its rates, on the
controller side of either station, behind the pose estimator."""

from __future__ import annotations

import functools
import math

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from vfm_drake.config.schema import KERNELS
from vfm_drake.estimation import drive_gain
from vfm_drake.estimation import pose_filter_kernels as kernel
from vfm_drake.estimation.pose_filter_params import PoseFilterParams, pose_filter_params
from vfm_drake.physics.jit import compile_kernel

__all__ = ["PoseFilter", "PoseFilterParams", "pose_filter_params", "process_noise",
           "transition"]

# Filter state: (x, y, psi, vx, vy, psidot), pose first, in frame O [m, m, rad, m/s, m/s,
# rad/s]; the measurement is the pose. The kernels keep the state (pose_filter_kernels.py).
_N = 6
# The motor command the kernels are given without one, and the drift prior without a
# drive started (neither read).
_NO_COMMAND = np.zeros(3)
_NO_PRIOR = (0.0, 0.0, 0.0)


def transition(dt: float) -> np.ndarray:
    """The constant-velocity model's 6 x 6 state transition over dt [s]."""
    f = np.eye(_N)
    f[0:3, 3:6] = dt * np.eye(3)
    return f


def process_noise(dt: float, densities: np.ndarray) -> np.ndarray:
    """The 6 x 6 covariance a white acceleration of spectral densities ``densities``
    (3: x, y, psi) adds over dt [s] (the continuous white-noise acceleration model)."""
    d = np.diag(densities)
    return np.block([[dt ** 3 / 3.0 * d, dt ** 2 / 2.0 * d], [dt ** 2 / 2.0 * d, dt * d]])


class PoseFilter(LeafSystem):
    """A Kalman filter over (x, y, psi) of the COM in O and their rates, updated at the
    camera's frame rate from a pose estimator's outputs, knowing the commanded drive.

    .. pydrake_system::

        name: PoseFilter
        input_ports:
        - estimated_state
        - measurement_valid
        - measurement_time
        - motor_command (optional)
        output_ports:
        - estimate
        - pose
        - rates
        - estimated_state
        - valid
        - covariance
        - rejected_frames
        - filter_state

    Inputs, from a pose estimator (vfm_drake.estimation.sampled_pose_estimator):

    - ``estimated_state`` (3): (r [m], phi [rad], psi [rad]) of the latest valid frame.
    - ``measurement_valid`` (1): 1 when the latest released frame gave an estimate.
    - ``measurement_time`` (1): that frame's capture time [s].
    - ``motor_command`` (3, optional): the station's (frequency_hz, duty_cycle,
      pulse_period_s), read at each update as the command held since the last one (the
      supervisor's, updated on the same clock).

    The model. psi turns at a constant rate (white angular acceleration). The COM moves
    by the contact's slip, which only the drive makes: over an interval it moves by
    tau v + (dt - tau) omega_hat k x p_hat, tau the drive time (drive_gain.py: the integral
    of the rotor's speed fraction through the duty pulses) and v the drift velocity while
    driven (white acceleration). While the drive is off the contact sticks and the COM only
    orbits O as the object turns about it (the second term, the spin and position
    estimates taken as a known input); a drive started after the motor was commanded off
    has a drift of its own (the shaft re-aimed), so v starts again unknown. Without the
    motor command tau = dt: the constant-velocity model.

    Each update (period 1 / ``frame_rate_hz``, offset 0) records the drive, then takes a
    frame it has not seen yet (valid, and captured after the last one it took): it predicts
    its state from the last frame's capture time to this one's, tests the innovation
    against the gate (psi's wrapped to (-pi, pi], so the filter's psi is unwrapped), and
    either corrects or counts a rejection. Frames are taken by capture time, so the
    camera's latency and the update's own sampling cost no lag. Without new frames (marker
    lost) it only predicts.

    Outputs, all predicted from the last taken frame to the context's time (zeros before
    the first frame):

    - ``estimate`` (7): ``pose``, ``rates`` and ``valid`` in one vector, computed once
      per time (the supervisor reads them all at every update, and its aim the pose at
      every steering period): what ``pose``, ``rates``, ``valid`` and
      ``estimated_state`` slice.
    - ``pose`` (3): (x [m], y [m], psi [rad]) now, psi unwrapped.
    - ``rates`` (3): (vx [m/s], vy [m/s], psidot [rad/s]): the COM's velocity averaged
      over the current command's pulses (the drift v times its duty, the orbit the rest);
      psidot nan while its standard deviation exceeds ``spin_sigma_bound_rad_s`` or the
      last frame was rejected (zeros and nan before the first frame).
    - ``estimated_state`` (3): (r [m], phi [rad] in (-pi, pi], psi [rad] unwrapped), the
      pose in the estimator's layout.
    - ``valid`` (1): 1 once started and while the predicted position's largest standard
      deviation is within ``position_sigma_bound_m``, else 0.
    - ``covariance`` (36): the 6 x 6 covariance of (x, y, psi, vx, vy, psidot) now,
      row-major (infinite diagonal before the first frame).
    - ``rejected_frames`` (1): frames rejected by the gate so far.
    - ``filter_state`` (``state_size``): the filter's state (pose_filter_kernels.py's
      layout), from which ``predict_estimate`` gives ``estimate`` at any time: for a reader
      that would evaluate ``estimate`` several times a frame, since each evaluation of a
      Python output costs a callback; this one Drake evaluates alone.

    ``kernels`` is "compiled" (the arithmetic, estimation/pose_filter_kernels.py, compiled
    by numba; vfm_drake.physics.jit says what happens when numba cannot be used) or
    "python" (the same kernels interpreted, the reference).
    """

    def __init__(self, params: PoseFilterParams, frame_rate_hz: float, drift_speed=None, *,
                 kernels: str = "compiled"):
        LeafSystem.__init__(self)
        if kernels not in KERNELS:
            raise ValueError(f"kernels = {kernels!r} is not allowed: must be one of "
                             f"{', '.join(KERNELS)}")
        self._params = params
        self._drift_speed = drift_speed
        self._kernel_params = kernel.kernel_params(params)
        self._measured_port = self.DeclareVectorInputPort("estimated_state", 3)
        self._valid_in_port = self.DeclareVectorInputPort("measurement_valid", 1)
        self._time_in_port = self.DeclareVectorInputPort("measurement_time", 1)
        self._motor_port = self.DeclareVectorInputPort("motor_command", 3)
        self._shaft_port = self.DeclareVectorInputPort("steering_angle_measured", 1)
        state_index = self.DeclareDiscreteState(BasicVector(kernel.initial_state()))
        self._state_index = int(state_index)  # an int: cheaper to pass at every frame
        self._update_entry = self._estimate_entry = self._covariance_entry = None
        if kernels == "compiled":
            self._compile()
        self._list_params = self._kernel_params.tolist()
        self.DeclarePeriodicDiscreteUpdateEvent(
            1.0 / frame_rate_hz, 0.0,
            self._update_python if self._update_entry is None else self._update_compiled)
        depends = {self.time_ticket(), self.all_state_ticket(), self._motor_port.ticket()}
        self._estimate_port = self.DeclareVectorOutputPort("estimate", 7, functools.partial(
            self._calc_predicted, entry=self._estimate_entry, function=kernel.estimate),
            prerequisites_of_calc=depends)
        for name, start, size in (("pose", 0, 3), ("rates", 3, 3), ("valid", 6, 1)):
            self.DeclareVectorOutputPort(name, size, self._estimate_slice(start, size),
                                         prerequisites_of_calc=depends)
        self.DeclareVectorOutputPort("estimated_state", 3, self._calc_estimated_state,
                                     prerequisites_of_calc=depends)
        self.DeclareVectorOutputPort("covariance", _N * _N, functools.partial(
            self._calc_predicted, entry=self._covariance_entry, function=kernel.covariance),
            prerequisites_of_calc=depends)
        self.DeclareVectorOutputPort("rejected_frames", 1, self._calc_rejected,
                                     prerequisites_of_calc={self.all_state_ticket()})
        self.DeclareStateOutputPort("filter_state", state_index)
        self._estimate_out = np.zeros(7)  # predict_estimate's scratch

    @property
    def params(self) -> PoseFilterParams:
        return self._params

    @property
    def kernel_params(self) -> np.ndarray:
        """The kernels' parameters (pose_filter_kernels.kernel_params; not to be written)."""
        return self._kernel_params

    @property
    def state_size(self) -> int:
        """The size of the ``filter_state`` output."""
        return kernel.SIZE

    @property
    def kernels(self) -> str:
        """The kernels the filter runs: "compiled", or "python" (asked for, or numba
        unavailable)."""
        return "python" if self._update_entry is None else "compiled"

    def _compile(self):
        """Compiles the kernels (or loads them from numba's cache) for arguments of the
        types the callbacks pass: the context's state read-only in the outputs, writable
        in the update. Leaves the entry points None, so that all run interpreted, if any
        cannot be compiled."""
        state, read_only = kernel.initial_state(), kernel.initial_state()
        read_only.flags.writeable = False
        p, command = self._kernel_params, np.zeros(3)
        update = compile_kernel(kernel.update, (state, 0.0, command, True, 0.0, 0.0, 0.0,
                                                0.0, 0.0, np.zeros(3), p),
                                name="pose filter update")
        estimate = compile_kernel(kernel.estimate,
                                  (read_only, 0.0, command, True, p, np.zeros(7)),
                                  name="pose filter estimate")
        covariance = compile_kernel(kernel.covariance,
                                    (read_only, 0.0, command, True, p, np.zeros(_N * _N)),
                                    name="pose filter covariance")
        if None not in (update, estimate, covariance):
            self._update_entry, self._estimate_entry = update, estimate
            self._covariance_entry = covariance

    def _drift_prior(self, context, state, command, driven):
        """(vx, vy [m/s], each one's variance [m^2/s^2]) a drive started by the update now
        begins from: with a drift-speed model and the shaft's angle, the model's speed at
        r_hat along the shaft, each component's sigma drift_prior_fraction of it; else
        unknown (mean 0, the initial variance). Unused, and zeros, unless it starts one
        (checked first: the prior is computed only then)."""
        if not (driven and drive_gain.starts(state, kernel.DRIVE, command)):
            return _NO_PRIOR
        drift, sigma = (0.0, 0.0), self._params.initial_speed_sigma_m_s
        if self._drift_speed is not None and self._shaft_port.HasValue(context):
            shaft = self._shaft_port.Eval(context)[0]
            speed = self._drift_speed(float(command[0]),
                                      math.hypot(float(state[0]), float(state[1])))
            drift = (speed * math.cos(shaft), speed * math.sin(shaft))
            # At least 1 mm/s: the drift of a vibration just above the slip threshold.
            sigma = max(self._params.drift_prior_fraction * abs(speed), 0.001)
        return drift[0], drift[1], sigma ** 2

    def _update_compiled(self, context, discrete_state):
        # The next state arrives initialised to the current one: the kernel updates it.
        state = discrete_state.get_mutable_value(self._state_index)
        driven = self._motor_port.HasValue(context)
        command = self._motor_port.Eval(context) if driven else _NO_COMMAND
        self._update_entry(state, context.get_time(), command, driven,
                           *self._drift_prior(context, state, command, driven),
                           self._valid_in_port.Eval(context)[0],
                           self._time_in_port.Eval(context)[0],
                           self._measured_port.Eval(context), self._kernel_params)

    def _update_python(self, context, discrete_state):
        # Python floats: arithmetic on numpy scalars is several times slower.
        state = context.get_discrete_state_vector().value().tolist()
        driven = self._motor_port.HasValue(context)
        command = (self._motor_port.Eval(context) if driven else _NO_COMMAND).tolist()
        kernel.update(state, context.get_time(), command, driven,
                      *self._drift_prior(context, state, command, driven),
                      self._valid_in_port.Eval(context)[0],
                      self._time_in_port.Eval(context)[0],
                      self._measured_port.Eval(context).tolist(), self._list_params)
        discrete_state.set_value(self._state_index, state)

    def _estimate_slice(self, start: int, size: int):
        def calc(context, output):
            output.SetFromVector(self._estimate_port.Eval(context)[start:start + size])
        return calc

    def _calc_estimated_state(self, context, output):
        x, y, psi = self._estimate_port.Eval(context)[:3].tolist()
        output.SetFromVector([math.hypot(x, y), math.atan2(y, x), psi])

    def _calc_predicted(self, context, output, entry, function):
        """An output predicted to the context's time by ``function``, a kernel
        (pose_filter_kernels.estimate or covariance), run by its compiled ``entry`` or, if
        None, interpreted."""
        driven = self._motor_port.HasValue(context)
        command = self._motor_port.Eval(context) if driven else _NO_COMMAND
        state = context.get_discrete_state_vector().value()
        if entry is not None:
            entry(state, context.get_time(), command, driven, self._kernel_params,
                  output.get_mutable_value())
            return
        values = [0.0] * output.size()
        function(state.tolist(), context.get_time(), command.tolist(), driven,
                 self._list_params, values)
        output.SetFromVector(values)

    def predict_estimate(self, state, time_s: float, command) -> list:
        """The ``estimate`` output (7 floats) at ``time_s`` [s] of a filter in ``state`` (its
        ``filter_state`` output's value, a float64 array) with ``command`` on its
        ``motor_command`` input (a float64 array of 3): the same kernel on the same values,
        so the same numbers as the output evaluated then."""
        if self._estimate_entry is None:
            values = [0.0] * 7
            kernel.estimate(state.tolist(), time_s, command.tolist(), True,
                            self._list_params, values)
            return values
        # A writable state passes for the read-only one the entry was compiled for (which
        # it only reads).
        self._estimate_entry(state, time_s, command, True, self._kernel_params,
                             self._estimate_out)
        return self._estimate_out.tolist()

    def _calc_rejected(self, context, output):
        output.SetAtIndex(0, context.get_discrete_state_vector().GetAtIndex(kernel.CLOCK + 1))
