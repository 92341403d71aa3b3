"""ALIGN's strokes alone: slow out by the error, held until still, straight back, measured."""

import math

import pytest

from vfm_drake.config import ControllerParams
from vfm_drake.control import fine_alignment
from vfm_drake.control.fine_alignment import AlignmentState, Stroke

P = ControllerParams()
DT = P.period_s
AIM_TOLERANCE = math.asin(P.position_tolerance_m / 0.010)  # eps_r at a goal 10 mm out


class Strokes:
    """Steps an AlignmentState one camera period at a time with the given readings."""

    def __init__(self, aim=0.7):
        self.state = AlignmentState(aim_rad=aim)
        fine_alignment.start(self.state)
        self.t = 0.0

    def step(self, psi_settled, psi_goal=1.0, psi_rate=0.0, aim=None):
        done = fine_alignment.step(self.state, self.t, psi_settled, psi_rate, psi_goal, P,
                                   aim_rad=self.state.aim_rad if aim is None else aim,
                                   aim_tolerance_rad=AIM_TOLERANCE)
        self.t += DT
        return done

    def shaft(self):
        return self.state.aim_rad + self.state.offset_rad


def test_within_eps_psi_there_is_nothing_to_do():
    strokes = Strokes()
    assert strokes.step(psi_settled=1.0 - 0.5 * P.orientation_tolerance_rad)
    assert strokes.shaft() == 0.7


def test_a_stroke_turns_the_shaft_by_the_error_at_the_alignment_rate_then_back():
    """An error of 0.1 rad: the shaft turns towards it at alignment_rate_rad_s (so slowly
    that the object sticks to the patch), stops at 0.1 rad, is held for at least
    phase_pause_s and until the object is still, then returns to the aim at once."""
    strokes = Strokes(aim=0.7)
    psi = 0.9
    assert not strokes.step(psi)  # measured: the stroke starts
    offsets = []
    while strokes.state.stage == Stroke.FORWARD:
        assert not strokes.step(psi)
        offsets.append(strokes.shaft() - 0.7)
    ramp = [b - a for a, b in zip(offsets, offsets[1:-1])]
    assert ramp == pytest.approx([P.alignment_rate_rad_s * DT] * len(ramp))
    assert offsets[-1] == pytest.approx(0.1)
    held_from = strokes.t
    for _ in range(3):  # the object still turning: held
        strokes.step(psi, psi_rate=2.0 * P.settle_rate_rad_s)
    assert strokes.shaft() - 0.7 == pytest.approx(0.1)
    while strokes.state.stage == Stroke.HOLD:
        strokes.step(psi)
    assert strokes.t - held_from >= P.phase_pause_s
    assert strokes.shaft() == 0.7  # straight back
    while strokes.state.stage == Stroke.BACK:
        assert not strokes.step(psi + 0.095)  # the object kept most of the stroke
    assert strokes.step(psi + 0.095)  # measured within eps_psi: done
    assert strokes.state.strokes == 1


@pytest.mark.parametrize("psi, sign", [(1.0 - 0.5, 1.0), (1.0 + 0.5, -1.0),
                                       (1.0 - 2 * math.pi + 0.5, -1.0)])
def test_a_stroke_is_at_most_alignment_stroke_rad_the_short_way(psi, sign):
    strokes = Strokes()
    strokes.step(psi)
    assert strokes.state.stroke_rad == pytest.approx(sign * P.alignment_stroke_rad)


def test_alignment_ends_after_max_alignment_strokes():
    strokes = Strokes()
    stages = 0
    while not strokes.step(psi_settled=0.5):  # the object never turns
        stages += 1
        assert stages < 10000
    assert strokes.state.strokes == P.max_alignment_strokes


def test_a_measure_with_the_aim_off_the_goal_first_reaims_then_strokes():
    """The strokes' aim has drifted off the direction to the goal by more than the miss
    deadband: the shaft slews to the new aim (no stroke), the object is measured again once
    still, and ALIGN then corrects psi, so that MOVE_TO_GOAL starts aimed (a slew after
    ALIGN would drag the light card off psi_g)."""
    strokes = Strokes(aim=0.7)
    new_aim = 0.7 + 2.0 * AIM_TOLERANCE
    assert not strokes.step(1.0, aim=new_aim)
    assert strokes.state.stage == Stroke.BACK and strokes.state.strokes == 0
    assert strokes.shaft() == pytest.approx(new_aim)
    for _ in range(int(P.phase_pause_s / DT) + 2):  # back on the new aim, still: measured
        assert not strokes.step(0.8, aim=new_aim)
    assert strokes.state.strokes == 1 and strokes.state.stage != Stroke.BACK
    assert strokes.state.aim_rad == pytest.approx(new_aim)


def test_an_aim_within_the_miss_deadband_is_kept():
    strokes = Strokes(aim=0.7)
    assert strokes.step(1.0, aim=0.7 + 0.5 * AIM_TOLERANCE)  # within eps_psi: done, no slew
    assert strokes.state.aim_rad == pytest.approx(0.7)


def test_a_rest_is_measured_only_once_the_rate_has_stayed_settled_for_a_pause():
    """After a stroke's slew back the gate rejects the frames of the drag (psidot_hat
    unknown), may take one, and the filter's psi then still lags the object: a single
    period within the settle rate is not a still object. The measure waits until psidot_hat
    has stayed known and within the settle rate for phase_pause_s."""
    strokes = Strokes()
    strokes.step(0.9)
    while strokes.state.stage != Stroke.BACK:
        strokes.step(0.9)
    periods = round(P.phase_pause_s / DT)
    for _ in range(periods + 1):  # the slew's drag: frames rejected
        strokes.step(0.9, psi_rate=math.nan)
    strokes.step(0.95, psi_rate=0.0)  # one frame taken, the filter not yet caught up
    strokes.step(0.95, psi_rate=math.nan)
    assert strokes.state.stage == Stroke.BACK
    for _ in range(periods - 1):
        strokes.step(0.995, psi_rate=0.0)
    assert strokes.state.stage == Stroke.BACK
    strokes.step(0.995, psi_rate=0.0)  # still for phase_pause_s: the rest is over
    assert strokes.state.stage == Stroke.MEASURE
    assert strokes.step(0.995, psi_rate=0.0)  # measured within eps_psi: done
