"""The cyclic-radius kernel against the cycle model and the geometry: the radial drift under
theta = pi at rest changes sign where the kernel says (inward below r*, outward above,
none beyond the slip radius r_s), and r_c is capped by the object's outline."""

import json
import math
import pathlib

import numpy as np
import pytest

from vfm_drake.cli import main
from vfm_drake.config import InitialState
from vfm_drake.config.cyclic_radius import AUTO, PAPER_CYCLIC_RADIUS_M, resolve_cyclic_radius
from vfm_drake.config.objects import get_object
from vfm_drake.experiments.open_loop import simulate_open_loop
from vfm_drake.physics import cyclic_radius
from vfm_drake.physics.averaged import load_calibration

FREQUENCY_HZ = 168.0  # the paper's omega_o
CALIBRATION = load_calibration()
DATA = pathlib.Path(__file__).resolve().parents[1] / "vfm_drake" / "data"


def kernel_args(scenario, name):
    return dict(thin_object=get_object(name), contact=scenario.contact, erm=scenario.erm,
                frequency_hz=FREQUENCY_HZ)


def cycle_drift_m_s(scenario, name, r_m, seconds=1.5):
    """The cycle model's mean rdot [m/s] from 0.05 s (rotor at speed) to the end, at rest
    with the shaft along -r-hat (theta = pi on the true r-hat)."""
    scenario.object.name = name
    scenario.initial_state = InitialState(r_m=r_m, shaft_angle_rad=math.pi)
    result = simulate_open_loop(scenario=scenario, frequency_hz=FREQUENCY_HZ, seconds=seconds,
                                theta_rad=math.pi)
    assert not result.dropped
    start = np.searchsorted(result.times, 0.05)
    r, t = result.states[:, 0], result.times
    return (r[-1] - r[start]) / (t[-1] - t[start])


def test_reversal_ratio_is_the_tables_sign_change():
    """a* is where the table's drift turns from negative (below) to positive (above)."""
    a_star = cyclic_radius.reversal_amplitude_ratio(CALIBRATION)
    assert CALIBRATION.lookup(a_star)[0] == pytest.approx(0.0, abs=1e-12)
    assert CALIBRATION.lookup(a_star - 0.01)[0] < 0.0 < CALIBRATION.lookup(a_star + 0.01)[0]


def test_disk_drift_changes_sign_at_r_star_as_in_the_cycle_model(scenario):
    """The disk at 168 Hz: 1 mm inside r* the cycle model drifts the COM inward, 1 mm
    outside outward, as the kernel predicts; beyond r_s it does not move (no slip)."""
    kw = kernel_args(scenario, "disk")
    r_star = cyclic_radius.r_star(calibration=CALIBRATION, **kw)
    r_slip = cyclic_radius.slip_radius_m(**kw)
    assert 0.0 < r_star < r_slip
    for r_m in (r_star - 0.001, r_star + 0.001):
        predicted = cyclic_radius.radial_drift_m_s(calibration=CALIBRATION, r_m=r_m, **kw)
        measured = cycle_drift_m_s(scenario, "disk", r_m)
        assert np.sign(measured) == np.sign(predicted) == np.sign(r_m - r_star)
        assert abs(measured) > 1e-5  # 0.01 mm/s: a drift, not numerical creep
    assert abs(cycle_drift_m_s(scenario, "disk", r_slip + 0.001)) < 1e-6


def test_phone_drifts_outward_from_o_until_it_sticks(scenario):
    """The 172 g phone at 168 Hz is in the reverse zone already at O (r* = 0): the cycle
    model drifts it outward at half its slip radius, and not at all beyond it."""
    kw = kernel_args(scenario, "phone")
    assert cyclic_radius.r_star(calibration=CALIBRATION, **kw) == 0.0
    r_slip = cyclic_radius.slip_radius_m(**kw)
    assert cycle_drift_m_s(scenario, "phone", 0.5 * r_slip) > 1e-5
    assert abs(cycle_drift_m_s(scenario, "phone", r_slip + 0.0005)) < 1e-6


def test_cyclic_radius_in_the_reverse_zone_for_the_disk(scenario):
    """The disk's r_c lies between r* and r_s, where the drift under theta = pi is outward
    and slow (under a tenth of r_c per full turn at 40 deg/s), well inside its outline."""
    kw = kernel_args(scenario, "disk")
    rc = cyclic_radius.cyclic_radius_m(calibration=CALIBRATION, kick_duration_s=0.1, **kw)
    assert (cyclic_radius.r_star(calibration=CALIBRATION, **kw) < rc
            < cyclic_radius.slip_radius_m(**kw))
    drift = cyclic_radius.radial_drift_m_s(calibration=CALIBRATION, r_m=rc, **kw)
    turn_s = 2 * math.pi / math.radians(40.0)
    assert 0.0 < drift * turn_s < 0.1 * rc
    assert rc < 0.5 * get_object("disk").inradius_m


@pytest.mark.parametrize("name", ["ruler", "card"])
def test_outline_caps_the_radius(scenario, name):
    """For the light ruler and card r* lies beyond the outline at 168 Hz: r_c is the
    inradius less the kick's excursion (0.1 s at the drift speed at O), so the contact stays
    on the object; the drift there is inward, so the kernel tells that the circle cannot
    hold at this frequency."""
    kw = kernel_args(scenario, name)
    thin_object = kw["thin_object"]
    rc = cyclic_radius.cyclic_radius_m(calibration=CALIBRATION, kick_duration_s=0.1, **kw)
    kick = 0.1 * -cyclic_radius.radial_drift_m_s(calibration=CALIBRATION, r_m=0.0, **kw)
    assert rc == pytest.approx(thin_object.inradius_m - kick)
    assert 0.0 < rc < thin_object.inradius_m < cyclic_radius.r_star(calibration=CALIBRATION,
                                                                     **kw)
    assert cyclic_radius.radial_drift_m_s(calibration=CALIBRATION, r_m=rc, **kw) < 0.0


def test_reversal_frequency_puts_r_star_where_asked(scenario):
    """The frequency that puts the ruler's r* at 5 mm, inside its 10 mm inradius, gives
    r* = 5 mm; it is below 168 Hz (the light ruler needs a gentler vibration)."""
    kw = kernel_args(scenario, "ruler")
    del kw["frequency_hz"]
    f = cyclic_radius.reversal_frequency_hz(calibration=CALIBRATION, r_m=0.005, **kw)
    assert f < FREQUENCY_HZ
    assert cyclic_radius.r_star(calibration=CALIBRATION, frequency_hz=f, **kw) == \
        pytest.approx(0.005, rel=1e-9)


def test_no_slip_at_o_is_an_error(scenario):
    """Below the slip threshold at O there is no drift field to find r_c in."""
    kw = kernel_args(scenario, "disk")
    kw["frequency_hz"] = 100.0
    with pytest.raises(ValueError, match="does not slip"):
        cyclic_radius.r_star(calibration=CALIBRATION, **kw)


def test_auto_resolves_for_the_scenarios_object_and_a_number_is_kept(scenario):
    """controller.cyclic_radius_m: auto (the default) is the kernel's r_c for the disk,
    whose circle holds at omega_o; for the card, whose drift is inward everywhere inside
    its outline, the paper's 7.75 mm; for the ruler that capped by its outline less the
    drift at O over the kick and over the slew's quarter turn to theta = pi / 2 at the
    shaft's no-load speed, and less eps_r (the way out may end eps_r past r_c). A number
    is used as given; where the vibration does not slip the contact at O there is no
    circle either (the paper's radius), and cyclic-radius, with no drift field to show,
    refuses it (exit 2)."""
    assert scenario.controller.cyclic_radius_m == AUTO
    disk = cyclic_radius.cyclic_radius_m(calibration=CALIBRATION, kick_duration_s=0.1,
                                         **kernel_args(scenario, "disk"))
    ruler_cap = cyclic_radius.outline_limit_m(calibration=CALIBRATION, kick_duration_s=0.1,
                                              **kernel_args(scenario, "ruler"))
    drift_at_o = -cyclic_radius.radial_drift_m_s(calibration=CALIBRATION, r_m=0.0,
                                                 **kernel_args(scenario, "ruler"))
    quarter_turn_s = ((math.pi / 2 - scenario.controller.kick_angle_rad)
                      / scenario.steering.no_load_speed_rad_s)
    ruler_cap -= drift_at_o * quarter_turn_s + scenario.controller.position_tolerance_m
    assert ruler_cap < PAPER_CYCLIC_RADIUS_M
    for name, expected in (("disk", disk), ("card", PAPER_CYCLIC_RADIUS_M),
                           ("ruler", ruler_cap)):
        scenario.object.name = name
        assert resolve_cyclic_radius(scenario).controller.cyclic_radius_m == pytest.approx(
            expected, rel=1e-12)
    scenario.controller.cyclic_radius_m = 0.009
    assert resolve_cyclic_radius(scenario).controller.cyclic_radius_m == 0.009
    scenario.controller.cyclic_radius_m = AUTO
    scenario.object.name = "disk"
    scenario.controller.rotation_frequency_hz = 100.0  # no slip at O: no circle
    assert resolve_cyclic_radius(scenario).controller.cyclic_radius_m == PAPER_CYCLIC_RADIUS_M
    assert main(["cyclic-radius", "--scenario-text",
                 "controller: {rotation_frequency_hz: 100}"]) == 2


@pytest.mark.parametrize("name, holds", [("disk", True), ("ruler", False)])
def test_cyclic_radius_command(tmp_path, scenario, name, holds):
    """`vfm-drake cyclic-radius` reports auto's r_c, whether the circle holds there (the
    disk's does, the light ruler's cannot at 168 Hz), a profile whose drift is inward
    below r* and outward between r* and r_s, and writes the plot."""
    data, png = tmp_path / "r.json", tmp_path / "r.png"
    assert main(["cyclic-radius", "--object", name, "--json", str(data), "--plot", str(png),
                 "--quiet"]) == 0
    s = json.loads(data.read_text())
    scenario.object.name = name
    assert s["cyclic_radius_m"] == resolve_cyclic_radius(scenario).controller.cyclic_radius_m
    assert s["circle_holds"] is holds
    for point in s["profile"]:
        if point["r_m"] < s["r_star_m"]:
            assert point["drift_m_s"] < 0.0
        elif point["r_m"] < s["slip_radius_m"]:
            assert point["drift_m_s"] > 0.0
    assert png.read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize("value, allowed", [("automatic", "auto or a radius in m"),
                                            ("1", "a number with a decimal point"),
                                            ("0.0", "in (0, 0.5] m")])
def test_a_bad_cyclic_radius_is_one_line_naming_the_field(value, allowed, capsys):
    assert main(["cyclic-radius", "--scenario-text",
                 f"controller: {{cyclic_radius_m: {value}}}"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "controller.cyclic_radius_m = " in err and allowed in err


def test_auto_without_a_reverse_drift_zone_is_the_papers_radius(scenario):
    """A drift table that never reverses (the compliant normal law's: drift along the shaft
    at every amplitude) drifts the object inward under theta = pi at every radius: no
    circle holds, and auto is the paper's 7.75 mm (not an error: robustness draws such
    physics)."""
    table = str(DATA / "averaged_calibration_compliant_disk.yaml")
    assert not cyclic_radius.has_reverse_drift_zone(load_calibration(table))
    scenario.simulation.averaged_calibration_file = table
    assert resolve_cyclic_radius(scenario).controller.cyclic_radius_m == PAPER_CYCLIC_RADIUS_M
