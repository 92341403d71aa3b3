"""ROTATE steered from the pose estimate: does the circle at r_c hold?

    python examples/rotate_steering_study.py [--steering filter] [--lag-deg 0 5 10]
        [--seeds 10] [--r-c-mm auto] [--sigma-mm 0.56] [--seconds 30] [--turns 3]
        [--steering-period-s 0.01] [--scenario-text YAML]

Each run is Algorithm 1's rotation from the end of its way out: the COM at rest at r_c on
a random phi, a random psi, the shaft along r-hat and the motor off for 0.5 s (the
estimate settles); then the motor at omega_o (168 Hz), the kick theta = theta_dt
(+37.5 deg) for Delta_t = 0.1 s, then theta = pi - lag (the shaft trails phi by ``lag`` in
the sense of the spin the positive kick gives, counter-clockwise). The shaft is steered
through SteeringFrame (deadband 0, the controller's lead limit), sampled every
``--steering-period-s`` (default: the camera's frame period), from phi of

- ``truth``: the true state;
- ``raw``: the pose-noise estimator's frames (60 Hz, one frame of latency, sigma per axis);
- ``filter``: those frames through PoseFilter (vfm_drake/estimation/pose_filter.py), its
  phi predicted to the steering tick;
- ``filter-psi``: PoseFilter's psi plus the body-fixed bearing of the COM, phi - psi,
  averaged over 1 s (BodyBearing).

A run stops once psi has turned ``--turns`` full turns after the kick, when r leaves
r_c +- 15 %, when the object drops, or after ``--seconds``. Printed per run: the turns of
psi reached inside the band, r at 1, 2, 4 and 6 s after the kick (or at the stop), the
range of r after the kick, the true psidot averaged over the first and the last second
after the kick, and the end time; per lag, how many seeds reached the turns. The default
scenario (the cycle model), with any ``--scenario-text`` layered over it.
"""

import argparse
import math

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import BasicVector, DiagramBuilder, EventStatus, LeafSystem
from pydrake.systems.primitives import Demultiplexer, LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from vfm_drake.config import InitialState, load_scenario
from vfm_drake.config.objects import thin_object_from_params
from vfm_drake.control.steering_frame import SteeringFrame
from vfm_drake.estimation.pose_filter import PoseFilter, pose_filter_params
from vfm_drake.estimation.pose_noise_estimator import PoseNoiseEstimator
from vfm_drake.experiments.open_loop import connect_relative_steering
from vfm_drake.physics import cyclic_radius
from vfm_drake.physics.averaged import load_calibration
from vfm_drake.physics.workspace import object_has_contact
from vfm_drake.station import make_simulation_station

BAND = 0.15
SETTLE_S = 0.5
BEARING_WINDOW_S = 1.0
TURN_SLACK = 0.01
REPORT_TIMES_S = (1.0, 2.0, 4.0, 6.0)


def schedules(controller, lag_rad, seconds):
    """(theta(t) [rad], motor_command(t)): at rest with the motor off and the shaft along
    r-hat for SETTLE_S (the estimate settles), the kick's angle for Delta_t with the motor
    at omega_o, then pi - lag."""
    c = controller
    kick_end = SETTLE_S + c.kick_duration_s
    breaks = [0.0, SETTLE_S, kick_end, seconds + 1.0]
    theta = PiecewisePolynomial.ZeroOrderHold(breaks, np.array(
        [[0.0, c.kick_angle_rad, math.pi - lag_rad, math.pi - lag_rad]]))
    f = c.rotation_frequency_hz
    motor = PiecewisePolynomial.ZeroOrderHold(breaks, np.array(
        [[0.0, f, f, f], [1.0] * 4, [c.pulse_period_s] * 4]))
    return theta, motor


class BodyBearing(LeafSystem):
    """phi from psi in the cyclic motion: the object turns rigidly about the contact
    (friction locks the orbit to the spin, phidot = psidot), so r-hat is fixed in the body,
    phi = psi + c. The filter's psi is much finer than its phi at a radius of about 11 mm
    (0.47 deg per frame against 0.56 mm / 11 mm = 2.9 deg), and the shaft's jitter is what
    breaks the circle, so the shaft follows psi, with c averaged slowly.

    .. pydrake_system::

        name: BodyBearing
        input_ports:
        - estimated_state
        output_ports:
        - estimated_state

    - input ``estimated_state`` (3): PoseFilter's (r [m], phi [rad], psi [rad]).
    - output ``estimated_state`` (3): (r, psi + c_bar, psi), with c_bar [rad] the mean of
      wrap(phi - psi) over about ``window_s`` [s] (an exponential average updated every
      ``period_s`` [s]); the input unchanged until the first sample.
    """

    def __init__(self, period_s, window_s):
        LeafSystem.__init__(self)
        self._gain = period_s / window_s
        self._pose_port = self.DeclareVectorInputPort("estimated_state", 3)
        self._offset_index = self.DeclareDiscreteState(BasicVector([math.nan]))
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)
        self.DeclareVectorOutputPort("estimated_state", 3, self._calc)

    def _update(self, context, discrete_state):
        r, phi, psi = self._pose_port.Eval(context)
        offset = context.get_discrete_state(self._offset_index).GetAtIndex(0)
        if r == 0.0:
            return
        sample = math.remainder(phi - psi, 2 * math.pi)
        if math.isnan(offset):
            offset = sample
        else:
            offset += self._gain * math.remainder(sample - offset, 2 * math.pi)
        discrete_state.set_value(self._offset_index, [offset])

    def _calc(self, context, output):
        r, phi, psi = self._pose_port.Eval(context)
        offset = context.get_discrete_state(self._offset_index).GetAtIndex(0)
        output.SetFromVector([r, phi if math.isnan(offset) else psi + offset, psi])


def estimate_source(builder, station, scenario, steering, sigma_m, seed):
    """The output port the shaft is steered from: the true (r, phi, psi), the raw frames'
    estimated_state or PoseFilter's (see the module's docstring)."""
    if steering == "truth":
        pose = builder.AddNamedSystem("true_pose", Demultiplexer([3, 3]))
        builder.Connect(station.GetOutputPort("object_state"), pose.get_input_port())
        return pose.get_output_port(0)
    cam = scenario.camera
    estimator = builder.AddNamedSystem("estimator", PoseNoiseEstimator(
        position_sigma_m=sigma_m,
        orientation_sigma_rad=math.radians(cam.pose_noise.orientation_sigma_deg),
        frame_rate_hz=cam.frame_rate_hz, latency_frames=cam.latency_frames, seed=seed))
    builder.Connect(station.GetOutputPort("object_state"), estimator.GetInputPort("object_state"))
    if steering == "raw":
        return estimator.GetOutputPort("estimated_state")
    params = pose_filter_params(cam, position_sigma_m=max(sigma_m, 1e-5))
    pose_filter = builder.AddNamedSystem("pose_filter", PoseFilter(params, cam.frame_rate_hz))
    for name in ("estimated_state", "measurement_valid", "measurement_time"):
        builder.Connect(estimator.GetOutputPort(name), pose_filter.GetInputPort(name))
    if steering == "filter":
        return pose_filter.GetOutputPort("estimated_state")
    bearing = builder.AddNamedSystem("body_bearing", BodyBearing(1.0 / cam.frame_rate_hz,
                                                                 BEARING_WINDOW_S))
    builder.Connect(pose_filter.GetOutputPort("estimated_state"),
                    bearing.GetInputPort("estimated_state"))
    return bearing.GetOutputPort("estimated_state")


def add_steering(builder, station, scenario, theta_port, estimate_port, period_s):
    """SteeringFrame (the controller's lead limit, deadband 0) sampled every period_s [s]
    from estimate_port's phi."""
    frame = builder.AddNamedSystem("steering_frame", SteeringFrame(
        period_s, scenario.controller.steering_max_lead_rad))
    connect_relative_steering(builder, station, frame, theta_port=theta_port,
                              pose_port=estimate_port)


def run_rotation(scenario, *, r_c, steering, lag_rad, seed, seconds, turns, sigma_m,
                 period_s=None):
    """One rotation; returns (times [s], true object_state rows, kick end time [s])."""
    rng = np.random.default_rng(seed)
    phi0, psi0 = rng.uniform(-math.pi, math.pi, 2)
    scenario.initial_state = InitialState(r_m=r_c, phi_rad=phi0, psi_rad=psi0,
                                          shaft_angle_rad=phi0)
    c = scenario.controller
    builder = DiagramBuilder()
    station = builder.AddNamedSystem("station", make_simulation_station(scenario))
    theta_schedule, motor_schedule = schedules(c, lag_rad, seconds)
    motor = builder.AddNamedSystem("motor", TrajectorySource(motor_schedule))
    builder.Connect(motor.get_output_port(), station.GetInputPort("motor_command"))
    theta = builder.AddNamedSystem("theta", TrajectorySource(theta_schedule))
    estimate = estimate_source(builder, station, scenario, steering, sigma_m, seed)
    add_steering(builder, station, scenario, theta.get_output_port(), estimate,
                 period_s or 1.0 / scenario.camera.frame_rate_hz)
    state_port = station.GetOutputPort("object_state")
    logger = LogVectorOutput(state_port, builder, 0.01)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    thin_object = thin_object_from_params(scenario.object)
    kick_end = SETTLE_S + c.kick_duration_s

    def monitor(root_context):
        t = root_context.get_time()
        state = state_port.Eval(station.GetMyContextFromRoot(root_context))
        if not object_has_contact(thin_object, state):
            return EventStatus.ReachedTermination(station, "dropped")
        if t > kick_end and (abs(state[0] / r_c - 1) > BAND
                                      or abs(state[2] - psi0) >= 2 * math.pi * turns):
            return EventStatus.ReachedTermination(station, "left the band or turned")
        return EventStatus.Succeeded()

    simulator.set_monitor(monitor)
    simulator.Initialize()
    simulator.AdvanceTo(seconds)
    log = logger.FindLog(simulator.get_context())
    return log.sample_times(), log.data().T, kick_end


def summarise(times, states, kick_end_s, r_c):
    """The run in numbers: turns of psi inside the band, r [mm] at REPORT_TIMES_S after the
    kick, the range of r [mm] after the kick, psidot [deg/s] over the first and the last
    second after the kick, and the end time [s]."""
    after = times >= kick_end_s
    r, psi, psidot = states[:, 0], states[:, 2], states[:, 5]
    leave = np.flatnonzero(after & (np.abs(r / r_c - 1) > BAND))
    last = leave[0] if len(leave) else len(times) - 1
    span = after & (np.arange(len(times)) <= last)
    return dict(
        turns=abs(psi[last] - psi[0]) / (2 * math.pi),
        r_at=[1e3 * r[min(np.searchsorted(times, kick_end_s + t), last)]
              for t in REPORT_TIMES_S],
        r_range=(1e3 * r[span].min(), 1e3 * r[span].max()),
        psidot_first=math.degrees(psidot[after & (times < kick_end_s + 1.0)].mean()),
        psidot_last=math.degrees(psidot[span & (times >= times[last] - 1.0)].mean()),
        end=times[last])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--object", default="disk")
    parser.add_argument("--steering", choices=("truth", "raw", "filter", "filter-psi"),
                        default="filter")
    parser.add_argument("--lag-deg", type=float, nargs="+", default=[0.0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--r-c-mm", default="auto",
                        help="cyclic radius [mm], or auto (vfm_drake.physics.cyclic_radius)")
    parser.add_argument("--sigma-mm", type=float, default=None,
                        help="pose noise per axis [mm] (default: the scenario's 0.56)")
    parser.add_argument("--seconds", type=float, default=30.0)
    parser.add_argument("--turns", type=float, default=3.0)
    parser.add_argument("--steering-period-s", type=float, default=None,
                        help="SteeringFrame's period [s] (default: the camera's frame period)")
    parser.add_argument("--scenario-text", action="append", default=[],
                        help="YAML layered over the default scenario, e.g. "
                             "'{camera: {latency_frames: 0}}'")
    args = parser.parse_args()
    scenario = load_scenario(overrides=args.scenario_text)
    scenario.object.name = args.object
    c = scenario.controller
    if args.r_c_mm == "auto":
        r_c = cyclic_radius.cyclic_radius_m(
            thin_object=thin_object_from_params(scenario.object), contact=scenario.contact,
            erm=scenario.erm, frequency_hz=c.rotation_frequency_hz,
            calibration=load_calibration(), kick_duration_s=c.kick_duration_s)
    else:
        r_c = float(args.r_c_mm) * 1e-3
    sigma_m = (scenario.camera.pose_noise.position_sigma_m if args.sigma_mm is None
               else args.sigma_mm * 1e-3)
    print(f"{args.object}, {scenario.simulation.fidelity} model, r_c {1e3 * r_c:.2f} mm, "
          f"steering from {args.steering}, sigma {1e3 * sigma_m:.2f} mm, "
          f"{c.rotation_frequency_hz:g} Hz, band +-{100 * BAND:.0f} %, target {args.turns:g} "
          "turns")
    print(" lag[deg] seed  turns  r[mm] at 1/2/4/6 s      r range [mm]  "
          "psidot[deg/s] first/last s  end[s]")
    for lag_deg in args.lag_deg:
        reached = []
        for seed in range(args.first_seed, args.first_seed + args.seeds):
            times, states, kick_end = run_rotation(
                scenario, r_c=r_c, steering=args.steering, lag_rad=math.radians(lag_deg),
                seed=seed, seconds=args.seconds, turns=args.turns, sigma_m=sigma_m,
                period_s=args.steering_period_s)
            run = summarise(times, states, kick_end, r_c)
            reached.append(run["turns"])
            print(f" {lag_deg:7.1f} {seed:4d} {run['turns']:6.2f}  "
                  + " ".join(f"{r:5.2f}" for r in run["r_at"])
                  + "  {:5.2f}..{:5.2f}".format(*run["r_range"])
                  + f"   {run['psidot_first']:7.1f} {run['psidot_last']:7.1f}"
                  + f"   {run['end']:6.2f}", flush=True)
        # The log's 10 ms samples may stop short of the monitor's exact turn count.
        ok = sum(t >= args.turns - TURN_SLACK for t in reached)
        full = sum(t >= 1.0 - TURN_SLACK for t in reached)
        print(f" lag {lag_deg:g} deg: {ok} of {len(reached)} reached {args.turns:g} turns, "
              f"{full} at least one; turns {np.round(reached, 2).tolist()}")

if __name__ == "__main__":
    main()
