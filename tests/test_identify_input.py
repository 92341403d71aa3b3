"""Issue 16: `vfm-drake identify` on bad logs and bad field names is one clear line and
exit status 2; `vfm-drake probe` and `identify` end to end on the command line."""

import lcm
import pytest
import yaml

from vfm_drake.cli import main
from vfm_drake.config import load_scenario

FIELDS = "contact.grip_force_n"


@pytest.fixture(scope="module")
def probe_log(tmp_path_factory):
    """A short probe log of the default gripper, written by the command line."""
    path = tmp_path_factory.mktemp("probe") / "probe.lcmlog"
    assert main(["probe", "--protocol", "short", "--log", str(path), "--quiet"]) == 0
    return path


def _identify(capsys, log, *extra, params=FIELDS, output="fitted.yaml"):
    status = main(["identify", str(log), "--params", params, "--output", str(output),
                   "--max-evaluations", "2", *extra])
    return status, capsys.readouterr()


def _copy(source, target, keep=lambda event: True):
    out = lcm.EventLog(str(target), "w", overwrite=True)
    for event in lcm.EventLog(str(source), "r"):
        if keep(event):
            out.write_event(event.timestamp, event.channel, event.data)
    out.close()
    return target


def _bad(tmp_path, probe_log, case):
    if case == "empty":
        path = tmp_path / "empty.lcmlog"
        path.write_bytes(b"")
    elif case == "not a log":
        path = tmp_path / "text.lcmlog"
        path.write_text("hello\n" * 100)
    elif case == "truncated":
        path = tmp_path / "truncated.lcmlog"
        data = probe_log.read_bytes()
        path.write_bytes(data[:len(data) // 2 + 7])
    elif case == "wrong channels":
        path = tmp_path / "other.lcmlog"
        log = lcm.EventLog(str(path), "w", overwrite=True)
        for k in range(10):
            log.write_event(k, "SOMETHING_ELSE", b"12345678")
        log.close()
    else:  # no segment markers
        path = _copy(probe_log, tmp_path / "unmarked.lcmlog",
                     keep=lambda event: event.channel != "VFM_PROBE_SEGMENT")
    return path


@pytest.mark.parametrize("case, says", [
    ("empty", "empty"), ("not a log", "not an LCM log"), ("truncated", "truncated"),
    ("wrong channels", "wrong channels"), ("no segment markers", "no segment markers")])
def test_a_bad_log_is_one_line_and_exit_2(tmp_path, capsys, probe_log, case, says):
    status, captured = _identify(capsys, _bad(tmp_path, probe_log, case),
                                 output=tmp_path / "fitted.yaml")
    lines = captured.err.strip().splitlines()
    assert status == 2 and len(lines) == 1 and says in lines[0], captured.err
    assert not (tmp_path / "fitted.yaml").exists()


@pytest.mark.parametrize("params, says", [
    ("contact.grip_force", "contact.grip_force is not a scenario field"),
    ("contact", "is a section, not a field"),
    ("friction.static", "friction.static is not a scenario field"),
    ("object.name", "object.name"),
    ("contact.static_friction", "--fidelity averaged")])
def test_a_bad_parameter_name_is_one_line_and_exit_2(tmp_path, capsys, probe_log, params,
                                                     says):
    extra = ("--fidelity", "averaged") if params == "contact.static_friction" else ()
    status, captured = _identify(capsys, probe_log, *extra, params=params,
                                 output=tmp_path / "fitted.yaml")
    lines = captured.err.strip().splitlines()
    assert status == 2 and len(lines) == 1 and says in lines[0], captured.err


def test_identify_writes_a_scenario_every_command_takes(tmp_path, capsys, probe_log):
    output, plot = tmp_path / "fitted.yaml", tmp_path / "fit.png"
    status, captured = _identify(capsys, probe_log, "--plot", str(plot), output=output)
    assert status == 0, captured.err
    assert "contact.grip_force_n = " in captured.out
    fitted = load_scenario(str(output))
    assert fitted.contact.grip_force_n > 0.0
    assert yaml.safe_load(output.read_text())["contact"]["grip_force_n"] == pytest.approx(
        fitted.contact.grip_force_n)
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # The fitted scenario drives another command.
    assert main(["drift", "--frequency-hz", "200", "--seconds", "0.2", "--scenario",
                 str(output), "--quiet"]) == 0
