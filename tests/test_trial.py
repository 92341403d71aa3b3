"""run_trial for both stations: the Quick start on the simulated station, the hardware
station's result without ground truth and its motor-off fail-safe, and the reasons."""

import numpy as np
import pytest
from pydrake.lcm import DrakeLcm

from vfm_drake.control.phases import Failure, Phase
from vfm_drake.lcmtypes import lcmt_vfm_command
from vfm_drake.station import HardwareConfig
from vfm_drake.trial import ESTIMATE_ONLY, GROUND_TRUTH, run_trial, trial_reason


def test_the_quick_start_reaches_the_goal_as_the_readme_says(scenario):
    """`vfm-drake manipulate` (README, Quick start): the disk from (10 mm, -30 deg, 0) to
    (15 mm, 60 deg, 45 deg) on the cycle model with the pose-noise camera: "reached the
    goal after 34.4 s; error 0.78 mm, 0.07 deg"."""
    from vfm_drake.config import InitialState

    scenario.initial_state = InitialState(r_m=0.010, phi_rad=np.radians(-30.0))
    result = run_trial(scenario=scenario, goal=(0.015, np.radians(60.0), np.radians(45.0)))
    assert result.reason == "reached the goal" and result.success
    assert result.state_source == GROUND_TRUTH
    assert f"{result.sim_seconds:.1f}" == "34.4"
    assert f"{1e3 * result.position_error_m:.2f}" == "0.78"
    assert f"{np.degrees(result.orientation_error_rad):.2f}" == "0.07"


def _hardware(scenario, lcm, **kwargs):
    scenario.controller.timeout_s = 0.3
    return run_trial(scenario=scenario, goal=(0.005, 0.0, 0.0), hardware=True,
                     hardware_config=HardwareConfig(lcm_url="memq://"), lcm=lcm, **kwargs)


def _commands(lcm):
    received = []
    lcm.Subscribe(HardwareConfig().command_channel,
                  lambda data: received.append(lcmt_vfm_command.decode(data)))
    return received


def test_on_hardware_the_result_is_the_estimate_and_says_so(scenario):
    """Nobody answers on the LCM channels: the camera never sees the marker, the trial
    gives up at its timeout with the estimate as its state, and no drop is claimed."""
    result = _hardware(scenario, DrakeLcm("memq://"))
    assert not result.success and result.reason == "timeout" and not result.dropped
    assert result.state_source == ESTIMATE_ONLY
    assert result.summary()["state_source"].startswith("estimate")
    np.testing.assert_array_equal(result.final_state[:3], result.final_estimate)
    assert result.states.shape[1] == 6 and not np.any(result.states[:, 3:])


def test_on_hardware_the_motor_is_turned_off_even_when_the_run_fails(scenario):
    """The fail-safe: whatever ends the run (here an exception from the progress
    callback), one more command is published after the station's last, motor off."""
    lcm = DrakeLcm("memq://")
    received = _commands(lcm)
    before = []

    def abort(fraction):
        lcm.HandleSubscriptions(0)
        before.append(len(received))
        raise RuntimeError("operator abort")

    with pytest.raises(RuntimeError, match="operator abort"):
        _hardware(scenario, lcm, progress=abort)
    lcm.HandleSubscriptions(0)
    assert before and len(received) == before[0] + 1
    assert received[-1].motor_frequency_hz == 0.0


@pytest.mark.parametrize("dropped, phase, failure, reason", [
    (True, Phase.DONE, Failure.NONE, "dropped"),
    (False, Phase.DONE, Failure.NONE, "reached the goal"),
    (False, Phase.FAILED, Failure.ESTIMATE_LOST, "marker lost"),
    (False, Phase.FAILED, Failure.TIMEOUT, "timeout"),
    (False, Phase.ROTATE, Failure.NONE, "timeout"),  # the loop's own time limit
])
def test_one_reason_for_both_stations(dropped, phase, failure, reason):
    assert trial_reason(dropped=dropped, phase=phase, failure=failure) == reason
