"""PoseFilter against known tracks seen through a 60 Hz estimator with one frame of latency
and the pose-noise model's errors (0.56 mm per axis, 0.47 deg): it must cut the error at
least in half without lagging, predict through a marker loss as its covariance says, and
reject an outlier frame while keeping the good ones."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from vfm_drake.estimation.pose_filter import PoseFilter, PoseFilterParams
from vfm_drake.estimation.sampled_pose_estimator import SampledPoseEstimator, frame_rng

RATE_HZ = 60.0
PARAMS = PoseFilterParams()
SIGMAS = np.array([PARAMS.position_sigma_m, PARAMS.position_sigma_m,
                   PARAMS.orientation_sigma_rad])
SPIN = math.radians(40.0)  # the cyclic motion's rate [rad/s]
SETTLE_S = 1.0  # errors are counted from here on: the filter's start-up is over


def line_track(t):
    """A constant-velocity track: (x, y, psi) [m, rad] at time t [s]."""
    return np.array([-0.02 + 0.004 * t, 0.01 - 0.002 * t, 0.3 + SPIN * t])


def circle_track(t):
    """The cyclic motion: the COM on r = 8 mm about O at 40 deg/s, turning with it."""
    return np.array([0.008 * math.cos(SPIN * t), 0.008 * math.sin(SPIN * t), 1.0 + SPIN * t])


class ScriptedEstimator(SampledPoseEstimator):
    """The estimator's frame clock and latency over a known track: each frame is the
    track at its capture time plus Gaussian errors of SIGMAS, ``outliers`` {frame: offset
    (x, y, psi)} added, and no frame while ``hidden(t)``."""

    def __init__(self, track, *, seed, hidden=None, outliers=None):
        SampledPoseEstimator.__init__(self, frame_rate_hz=RATE_HZ, latency_frames=1)
        self._track, self._seed = track, seed
        self._hidden = hidden or (lambda t: False)
        self._outliers = outliers or {}

    def _measure(self, context, frame):
        t = frame / RATE_HZ
        if self._hidden(t):
            return None
        x, y, psi = (self._track(t) + SIGMAS * frame_rng(self._seed, frame, 2).standard_normal(3)
                     + self._outliers.get(frame, 0.0))
        return math.hypot(x, y), math.atan2(y, x), wrap(psi)


def wrap(angle):
    return math.atan2(math.sin(angle), math.cos(angle))


def run(track, seconds, *, seed=0, hidden=None, outliers=None, motor_command=None):
    """Runs estimator -> PoseFilter (given ``motor_command``, a constant one, if not None);
    at the middle of every frame period returns rows of the time, the truth then, the
    filter's pose, its valid flag, its covariance, its rejection count, the raw frame
    (x, y, psi) and that frame's capture time."""
    builder = DiagramBuilder()
    estimator = builder.AddSystem(ScriptedEstimator(track, seed=seed, hidden=hidden,
                                                    outliers=outliers))
    pose_filter = builder.AddSystem(PoseFilter(PARAMS, RATE_HZ))
    for name in ("estimated_state", "measurement_valid", "measurement_time"):
        builder.Connect(estimator.GetOutputPort(name), pose_filter.GetInputPort(name))
    if motor_command is not None:
        source = builder.AddSystem(ConstantVectorSource(list(motor_command)))
        builder.Connect(source.get_output_port(), pose_filter.GetInputPort("motor_command"))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    filter_context = pose_filter.GetMyContextFromRoot(context)
    estimator_context = estimator.GetMyContextFromRoot(context)
    rows = []
    for k in range(int(seconds * RATE_HZ)):
        t = (k + 0.5) / RATE_HZ
        simulator.AdvanceTo(t)
        r, phi, psi = estimator.GetOutputPort("estimated_state").Eval(estimator_context)
        rows.append(dict(
            t=t, truth=track(t),
            pose=pose_filter.GetOutputPort("pose").Eval(filter_context).copy(),
            valid=pose_filter.GetOutputPort("valid").Eval(filter_context)[0],
            covariance=pose_filter.GetOutputPort("covariance").Eval(
                filter_context).reshape(6, 6).copy(),
            rejected=pose_filter.GetOutputPort("rejected_frames").Eval(filter_context)[0],
            raw=np.array([r * math.cos(phi), r * math.sin(phi), psi]),
            captured=estimator.GetOutputPort("measurement_time").Eval(estimator_context)[0]))
    return rows


def errors(rows, track):
    """(filter error now, raw frame's error at its capture time) as (n, 3) arrays, psi
    wrapped, after SETTLE_S."""
    kept = [row for row in rows if row["t"] >= SETTLE_S]
    filtered = np.array([row["pose"] - row["truth"] for row in kept])
    raw = np.array([row["raw"] - track(row["captured"]) for row in kept])
    for e in (filtered, raw):
        e[:, 2] = (e[:, 2] + math.pi) % (2 * math.pi) - math.pi
    return filtered, raw, kept


def rms_position(e):
    return math.sqrt(np.mean(np.sum(e[:, :2] ** 2, axis=1)))


def rms_orientation(e):
    return math.sqrt(np.mean(e[:, 2] ** 2))


def batch_standard_error(samples, batches=20):
    """Standard error of the mean of correlated samples, from the spread of batch means
    (each batch much longer than the filter's correlation time of a few tenths of s)."""
    means = [np.mean(b) for b in np.array_split(np.asarray(samples), batches)]
    return float(np.std(means, ddof=1) / math.sqrt(batches))


def bandwidth_rad_s(density, sigma):
    """Natural frequency sqrt(k2) of the steady constant-velocity filter, (q / R)^(1/4)
    with R = sigma^2 T the measurement noise's spectral density."""
    return (density / (sigma ** 2 / RATE_HZ)) ** 0.25


TRACKS = {"line": line_track, "circle": circle_track}


@pytest.fixture(scope="module", params=sorted(TRACKS))
def tracked(request):
    """50 s (3000 frames) of each track, two seeds."""
    track = TRACKS[request.param]
    runs = [errors(run(track, 50.0, seed=seed), track) for seed in (1, 2)]
    return request.param, track, runs


def test_error_at_least_halved(tracked):
    """On both tracks, the filtered pose now is at least twice as close to the truth as a
    raw frame is to the truth at its own capture time (RMS over 49 s, position and
    orientation separately)."""
    name, _, runs = tracked
    for filtered, raw, _ in runs:
        assert rms_position(filtered) <= 0.5 * rms_position(raw), name
        assert rms_orientation(filtered) <= 0.5 * rms_orientation(raw), name
        assert rms_position(raw) == pytest.approx(math.sqrt(2) * SIGMAS[0], rel=0.05)


def test_no_added_lag(tracked):
    """The filter's mean error along the direction of motion (negative = behind) is no
    further behind than the raw frames' at their capture time (unbiased), allowing three
    standard errors of the two means and, on the circle, the constant-velocity model's
    steady along-track lag: for x = r e^(i w t) its error transfer s^2 / (s^2 + sqrt(2)
    w_n s + w_n^2) has the tangential part sqrt(2) (w / w_n)^3 r to first order. The spin's
    psi is checked the same way (it turns at a constant rate on both tracks)."""
    name, track, runs = tracked
    w_n = bandwidth_rad_s(PARAMS.acceleration_density_m2_s3, SIGMAS[0])
    model_lag = math.sqrt(2) * (SPIN / w_n) ** 3 * 0.008 if name == "circle" else 0.0
    for filtered, raw, kept in runs:
        velocity = np.array([(track(row["t"] + 1e-4) - track(row["t"] - 1e-4)) / 2e-4
                             for row in kept])
        along = velocity[:, :2] / np.linalg.norm(velocity[:, :2], axis=1, keepdims=True)
        lead_filtered = np.sum(filtered[:, :2] * along, axis=1)
        lead_raw = np.sum(raw[:, :2] * along, axis=1)
        allowance = 3 * math.hypot(batch_standard_error(lead_filtered),
                                   batch_standard_error(lead_raw))
        assert np.mean(lead_filtered) >= np.mean(lead_raw) - model_lag - allowance, name
        allowance = 3 * math.hypot(batch_standard_error(filtered[:, 2]),
                                   batch_standard_error(raw[:, 2]))
        assert np.mean(filtered[:, 2]) >= np.mean(raw[:, 2]) - allowance, name


def gaps(start_s, every_s, length_s):
    """hidden(t): the marker is out of view for length_s in every every_s from start_s."""
    return lambda t: t >= start_s and (t - start_s) % every_s < length_s


@pytest.mark.parametrize("name", sorted(TRACKS))
def test_marker_loss_error_grows_as_the_covariance_predicts(name):
    """20 losses of 0.5 s: at the end of each the filter, having only predicted, is still
    valid, its position covariance P has grown (its largest sigma at least doubled) and
    the error e is what P says: the mean of e^T P^-1 e over the 20 is within three
    standard errors of its chi-square mean of 2 (conservative is allowed). On the circle
    the constant-velocity prediction also misses by a known radial d outward: the chord
    A t^2 / 2 of the loss's t and the steady filter's (w / w_n)^2 r (the radial part of
    its error transfer, see test_no_added_lag), which adds d^T P^-1 d to that mean."""
    track = TRACKS[name]
    rows = run(track, 51.0, seed=3, hidden=gaps(2.0, 2.5, 0.5))
    ends = [i for i, (row, after) in enumerate(zip(rows, rows[1:]))
            if math.isfinite(row["captured"]) and after["captured"] > row["captured"] + 0.4]
    assert len(ends) == 20
    w_n = bandwidth_rad_s(PARAMS.acceleration_density_m2_s3, SIGMAS[0])
    nees, expected = [], []
    for i in ends:
        row = rows[i]
        e = (row["pose"] - row["truth"])[:2]
        p = row["covariance"][:2, :2]
        before = rows[i - int(0.5 * RATE_HZ)]["covariance"][:2, :2]
        assert row["valid"] == 1.0
        assert np.linalg.eigvalsh(p)[-1] >= 4 * np.linalg.eigvalsh(before)[-1]
        nees.append(e @ np.linalg.solve(p, e))
        d = np.zeros(2)
        if name == "circle":
            t = row["t"] - row["captured"]
            radial = row["truth"][:2] / np.linalg.norm(row["truth"][:2])
            d = (0.5 * 0.008 * SPIN ** 2 * t ** 2 + (SPIN / w_n) ** 2 * 0.008) * radial
        expected.append(2 + d @ np.linalg.solve(p, d))
    assert np.mean(nees) <= np.mean(expected) + 3 * math.sqrt(4 / len(nees))


def test_long_loss_makes_the_output_invalid():
    """Before the first frame and after 2 s without one the output is invalid: the
    predicted position's sigma has passed the 1 mm bound."""
    rows = run(line_track, 5.0, seed=4, hidden=lambda t: t < 0.2 or t >= 2.0)
    assert rows[0]["valid"] == 0.0
    assert rows[int(1.9 * RATE_HZ)]["valid"] == 1.0
    assert rows[-1]["valid"] == 0.0
    sigma = math.sqrt(np.linalg.eigvalsh(rows[-1]["covariance"][:2, :2])[-1])
    assert sigma > PARAMS.position_sigma_bound_m


def test_outlier_frame_rejected_and_the_next_accepted():
    """A frame 10 mm off (frame 150, at 2.5 s) is rejected, once; the filter stays within
    1 mm of the truth and the good frames after it are taken (no further rejections, and
    the error after it is as before)."""
    outlier = 150
    rows = run(line_track, 4.0, seed=5, outliers={outlier: np.array([0.01, 0.0, 0.0])})
    rejected = np.array([row["rejected"] for row in rows])
    seen = np.array([max(row["captured"], -1.0) * RATE_HZ for row in rows]).round()
    assert rejected[seen < outlier].max() == 0
    assert rejected[-1] == 1
    after = [row for row, frame in zip(rows, seen) if frame >= outlier]
    assert max(np.linalg.norm((row["pose"] - row["truth"])[:2]) for row in after) < 1e-3


def test_a_real_jump_is_followed_after_the_rejections():
    """If the object really moves 10 mm at once (and stays), the gate rejects the first
    max_rejected_frames frames and the filter then restarts from the frame: 0.3 s later it
    is back within 1 mm of the truth."""
    jump_s = 2.0

    def jumped(t):
        return line_track(t) + (np.array([0.01, 0.0, 0.0]) if t >= jump_s else 0.0)

    rows = run(jumped, 3.0, seed=6)
    assert rows[-1]["rejected"] == PARAMS.max_rejected_frames
    later = [row for row in rows if row["t"] >= jump_s + 0.3]
    assert max(np.linalg.norm((row["pose"] - row["truth"])[:2]) for row in later) < 1e-3


# The translation drive: 240 Hz in 50 % pulses of 0.1 s, counted from t = 0 (the station's).
DUTY_DRIVE = (240.0, 0.5, 0.1)
PULSE_SPEED = 0.036  # the drift while the rotor is at speed [m/s]: the ruler's, 1.8 mm a pulse


def pulsed_drift(seconds, h=2e-4):
    """(times [s], distance drifted [m]) of the pulsed translation along a fixed shaft,
    every h: the COM drifts only while the rotor is above the slip threshold, its drive
    rising as the rotor's speed squared (m l w^2): speed PULSE_SPEED * clip((w^2 - w_s^2)
    / (1 - w_s^2), 0, 1) with w the rotor's speed fraction (spin-up 20 ms, spin-down 40
    ms) and w_s = 0.5. Not the filter's model (which takes the drift proportional to w),
    so the test sees its mismatch."""
    times = np.arange(0.0, seconds, h)
    w, x, drifted = 0.0, 0.0, np.empty_like(times)
    for k, t in enumerate(times):
        drifted[k] = x
        on = math.fmod(t, DUTY_DRIVE[2]) < DUTY_DRIVE[1] * DUTY_DRIVE[2]
        w += h * ((1.0 if on else 0.0) - w) / (0.020 if on else 0.040)
        x += h * PULSE_SPEED * min(1.0, max(0.0, (w * w - 0.25) / 0.75))
    return times, drifted


@pytest.fixture(scope="module")
def pulsed():
    """20 s of the pulsed track (x, y along (0.8, 0.6), psi still), the filter with and
    without the motor command."""
    times, drifted = pulsed_drift(21.0)

    def track(t):
        x = float(np.interp(t, times, drifted))
        return np.array([-0.05 + 0.8 * x, 0.01 + 0.6 * x, 0.4])

    return {name: errors(run(track, 20.0, seed=7, motor_command=command), track)
            for name, command in (("drive", DUTY_DRIVE), ("constant velocity", None))}


def test_the_drive_aware_filter_halves_the_error_of_a_pulsed_translation(pulsed):
    """Issue 12's standard on the pulsed translation, the motor command given: the
    filtered position at least twice as close to the truth as a raw frame (RMS), and no
    further behind along the motion than the raw frames (the mean, three standard
    errors). Without the command the constant-velocity filter sees only the mean speed and
    misses the pulses' steps: its error is larger (0.32 against 0.26 mm RMS, the frames
    0.78; its lag in the trials is at each translation's start and stop, where its
    velocity must be learnt and unlearnt)."""
    filtered, raw, _ = pulsed["drive"]
    assert rms_position(filtered) <= 0.5 * rms_position(raw)
    along = np.array([0.8, 0.6])
    lead, lead_raw = filtered[:, :2] @ along, raw[:, :2] @ along
    allowance = 3 * math.hypot(batch_standard_error(lead), batch_standard_error(lead_raw))
    assert np.mean(lead) >= np.mean(lead_raw) - allowance
    constant_velocity, _, _ = pulsed["constant velocity"]
    assert rms_position(constant_velocity) > rms_position(filtered)


def test_with_the_motor_off_the_estimate_stays_where_the_object_stopped():
    """The motor commanded off: a still object's estimate does not drift (the filter's
    velocity multiplies the drive time, 0), where a constant-velocity filter would carry
    on a velocity estimated from noise."""
    still = lambda t: np.array([0.006, -0.002, 0.2])  # noqa: E731
    filtered, raw, _ = errors(run(still, 10.0, seed=8, motor_command=(0.0, 0.5, 0.1)), still)
    assert rms_position(filtered) <= 0.25 * rms_position(raw)
