"""vfm-drake perception-check: its JSON keys, its saved frame and its bad input."""

import json

import cv2
import pytest

from vfm_drake.cli import main


def test_perception_check_writes_the_fixed_keys(tmp_path):
    out = tmp_path / "perception.json"
    frame = tmp_path / "frame.png"
    assert main(["perception-check", "--frames", "4", "--json", str(out), "--save-frame",
                 str(frame), "--quiet"]) == 0
    data = json.loads(out.read_text())
    assert {"frames", "detected", "position_error_mm", "orientation_error_deg",
            "ms_per_frame", "params"} <= set(data)
    assert data["frames"] == 4 and data["detected"] == 4
    assert set(data["position_error_mm"]) == {"mean", "std", "max"}
    assert set(data["orientation_error_deg"]) == {"mean", "std", "max"}
    assert set(data["ms_per_frame"]) == {"render", "estimate"}
    assert data["position_error_mm"]["max"] < 5.0
    assert cv2.imread(str(frame)).shape == (480, 640, 3)


@pytest.mark.parametrize("args, message", [
    (["--frames", "0"], "--frames 0 is not allowed"),
    (["--save-frame", "frame.jpg"], "--save-frame frame.jpg is not allowed"),
    (["--object", "spoon"], "--object 'spoon' is unknown"),
])
def test_perception_check_bad_input_is_one_line_and_status_2(capsys, args, message):
    assert main(["perception-check", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_perception_check_help_gives_units_and_defaults(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["perception-check", "--help"])
    assert exit_info.value.code == 0
    text = capsys.readouterr().out
    assert "default 200" in text and "[mm]" in text and "[deg]" in text
