"""load_calibration parses each distinct table once (a campaign's trial loads it three
times), but must still give what the file says now, as an object of the caller's own."""

from pathlib import Path

from vfm_drake.physics.averaged import load_calibration


def test_a_changed_file_is_read_again_and_each_caller_gets_its_own_copy(tmp_path):
    shipped = load_calibration()
    shipped.drift_speed_ratio[0] = -1.0  # the caller's copy: no other caller sees this
    assert load_calibration().drift_speed_ratio[0] != -1.0
    table = tmp_path / "table.yaml"
    text = Path(__file__).parents[1].joinpath(
        "vfm_drake/data/averaged_calibration.yaml").read_text()
    table.write_text(text)
    assert load_calibration(str(table)).static_friction == load_calibration().static_friction
    table.write_text(text.replace("static_friction:", "static_friction: 0.123 #", 1))
    assert load_calibration(str(table)).static_friction == 0.123
