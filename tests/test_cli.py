"""The vfm-drake command line: JSON outputs with their fixed keys, and bad input."""

import json
import subprocess
import sys

import pytest

from vfm_drake.cli import main


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "vfm_drake.cli", *args], capture_output=True,
                          text=True, timeout=300)


def test_drift_writes_the_fixed_keys(tmp_path, capsys):
    out = tmp_path / "drift.json"
    assert main(["drift", "--object", "card", "--frequency-hz", "200", "--seconds", "0.3",
                 "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert {"object", "frequency_hz", "duty_cycle", "fidelity", "drift_velocity_mm_s",
            "params"} <= set(data)
    assert data["object"] == "card" and data["fidelity"] == "cycle"
    assert data["drift_velocity_mm_s"] > 1.0
    assert data["params"]["contact"]["static_friction"] == pytest.approx(0.6)
    assert "drift" in capsys.readouterr().out


def test_simulate_writes_the_fixed_keys(tmp_path):
    out = tmp_path / "simulate.json"
    assert main(["simulate", "--object", "card", "--theta-deg", "0", "--frequency-hz", "220",
                 "--r0-mm", "5", "--phi0-deg", "30", "--seconds", "0.3", "--fidelity",
                 "averaged", "--json", str(out), "--quiet"]) == 0
    data = json.loads(out.read_text())
    assert {"final_state", "dropped", "sim_seconds", "wall_seconds", "params"} <= set(data)
    assert set(data["final_state"]) == {"r_mm", "phi_deg", "psi_deg"}
    assert data["final_state"]["r_mm"] > 5.0
    assert data["final_state"]["phi_deg"] == pytest.approx(30.0, abs=0.5)
    assert data["dropped"] is False
    assert data["sim_seconds"] == pytest.approx(0.3)


def test_manipulate_writes_the_fixed_keys(tmp_path):
    out = tmp_path / "manipulate.json"
    assert main(["manipulate", "--fidelity", "averaged", "--timeout-s", "2", "--json",
                 str(out), "--quiet"]) == 0
    data = json.loads(out.read_text())
    assert {"goal", "final_state", "final_estimate", "position_error_mm",
            "orientation_error_deg", "success", "dropped", "reason", "phase_durations_s",
            "sim_seconds", "wall_seconds", "params"} <= set(data)
    assert data["goal"] == pytest.approx({"r_mm": 15.0, "phi_deg": 60.0, "psi_deg": 45.0})
    assert data["success"] is False and data["reason"] == "timeout"


def test_bench_writes_both_factors_and_the_machine(tmp_path, monkeypatch):
    import vfm_drake.experiments.benchmark as benchmark

    monkeypatch.setitem(benchmark.DEFAULTS, "cycle_seconds", 0.1)
    monkeypatch.setitem(benchmark.DEFAULTS, "averaged_seconds", 1.0)
    monkeypatch.setitem(benchmark.DEFAULTS, "repeats", 1)
    monkeypatch.setitem(benchmark.DEFAULTS, "closed_loop", False)
    monkeypatch.setitem(benchmark.DEFAULTS, "peer", False)
    monkeypatch.setitem(benchmark.DEFAULTS, "compile_time", False)
    monkeypatch.setitem(benchmark.DEFAULTS, "sil_seconds", 0.0)
    out = tmp_path / "bench.json"
    assert main(["bench", "--trials", "0", "--json", str(out), "--quiet"]) == 0
    data = json.loads(out.read_text())
    for fidelity in ("cycle", "averaged"):
        assert data["open_loop"][fidelity]["compiled"] > 0
        assert data["open_loop"][fidelity]["python"] > 0
    assert {"processor", "cpus", "python", "drake"} <= set(data["machine"])


@pytest.mark.parametrize("args, field", [
    (["drift", "--object", "spoon", "--frequency-hz", "200"], "--object"),
    (["drift", "--frequency-hz", "-5"], "--frequency-hz"),
    (["drift", "--frequency-hz", "nan"], "--frequency-hz"),
    (["drift", "--frequency-hz", "200", "--duty", "1.5"], "--duty"),
    (["drift", "--frequency-hz", "200", "--seconds", "0"], "--seconds"),
    (["simulate", "--theta-deg", "inf", "--frequency-hz", "200"], "--theta-deg"),
    (["simulate", "--theta-deg", "0", "--frequency-hz", "200", "--r0-mm", "-1"], "--r0-mm"),
    (["drift", "--frequency-hz", "abc"], "--frequency-hz"),
    (["drift", "--frequency-hz", "200", "--scenario", "/no/such/file.yaml"], "/no/such"),
    (["drift", "--frequency-hz", "200", "--json", "/no/such/dir/out.json"], "--json"),
    (["manipulate", "--goal", "nan", "0", "0"], "--goal"),
    (["manipulate", "--goal", "500", "0", "0"], "--goal r"),
    (["manipulate", "--start", "-3", "0", "0"], "--start r"),
    (["manipulate", "--object", "spoon"], "--object"),
    (["campaign", "--trials", "0"], "--trials"),
])
def test_bad_input_is_one_line_and_exit_2(args, field):
    result = run_cli(*args)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert field in lines[0]
    assert "Traceback" not in result.stderr


@pytest.mark.parametrize("yaml_text, field", [
    ("contact:\n  static_fricton: 0.6\n", "static_fricton"),
    ("contact:\n  static_friction: lots\n", "lots"),
    ("contact:\n  kinetic_friction: 0.9\n", "contact.kinetic_friction"),
    ("simulation:\n  fidelity: exact\n", "simulation.fidelity"),
    ("contact: {static_friction: 0.6\n", "is not YAML"),
    ("object:\n  name: spoon\n", "object.name"),
    ("object:\n  outline_m: [[0, 0], [1, 0]]\n  thickness_m: 0.001\n  mass_kg: 0.01\n",
     "object.outline_m"),
    ("object:\n  outline_m: [[0, 0], [0.05, 0], [0, 0.05]]\n", "object.thickness_m"),
])
def test_bad_scenario_names_the_field(tmp_path, yaml_text, field):
    scenario = tmp_path / "bad.yaml"
    scenario.write_text(yaml_text)
    result = run_cli("drift", "--frequency-hz", "200", "--scenario", str(scenario))
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and field in lines[0], result.stderr


def test_an_existing_json_survives_a_failed_run(tmp_path):
    out = tmp_path / "keep.json"
    out.write_text('{"kept": true}\n')
    result = run_cli("drift", "--frequency-hz", "-1", "--json", str(out))
    assert result.returncode == 2
    assert json.loads(out.read_text()) == {"kept": True}


@pytest.mark.parametrize("command", [[], ["drift"], ["simulate"], ["bench"],
                                     ["calibrate-averaged"], ["manipulate"], ["campaign"],
                                     ["sweep-frequency"], ["cyclic"], ["tasks"]])
def test_help_exits_0(command):
    result = run_cli(*command, "--help")
    assert result.returncode == 0
    assert "usage" in result.stdout


DRIFT = ["drift", "--frequency-hz", "0", "--seconds", "0.1", "--fidelity", "averaged"]


def test_scenario_layers_apply_in_order_file_texts_then_flags(tmp_path):
    """Each layer names only what it changes; a later layer wins: --scenario, then each
    --scenario-text in order, then the shorthand flags."""
    scenario = tmp_path / "lab.yaml"
    scenario.write_text("controller:\n  duty_cycle: 0.5\n  translation: constant\n"
                        "contact:\n  grip_force_n: 0.6\n")
    out = tmp_path / "drift.json"
    assert main([*DRIFT, "--scenario", str(scenario),
                 "--scenario-text", "{controller: {duty_cycle: 0.4}}",
                 "--scenario-text", "{controller: {duty_cycle: 0.3}, "
                                    "simulation: {fidelity: cycle}}",
                 "--json", str(out), "--quiet"]) == 0
    params = json.loads(out.read_text())["params"]
    assert params["controller"]["duty_cycle"] == 0.3            # the last text
    assert params["controller"]["translation"] == "constant"    # the file, untouched
    assert params["contact"]["grip_force_n"] == 0.6             # the file
    assert params["contact"]["static_friction"] == 0.6          # the shipped default
    assert params["simulation"]["fidelity"] == "averaged"       # --fidelity, last


@pytest.mark.parametrize("text, named", [
    ("{controller: {duty_cycl: 0.4}}", "duty_cycl"),
    ("{controller: {duty_cycle: 1.4}}", "controller.duty_cycle"),
    ("{controller: {duty_cycle: lots}}", "lots"),
    ("{controller: ", "--scenario-text"),
])
def test_a_bad_scenario_text_names_the_field_and_exits_2(text, named, capsys):
    assert main([*DRIFT, "--scenario-text", text]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and named in err, err


def test_every_command_with_a_scenario_takes_scenario_text_with_an_example():
    from vfm_drake.cli import build_parser
    from vfm_drake.cli.arguments import SCENARIO_TEXT_EXAMPLE

    parser = build_parser()
    commands = parser._subparsers._group_actions[0].choices
    with_scenario = {name for name, p in commands.items()
                     if "--scenario" in p._option_string_actions}
    assert {"manipulate", "campaign", "tasks", "cyclic", "sweep-frequency", "drift",
            "simulate", "calibrate-averaged", "perception-check", "driver",
            "sil"} <= with_scenario
    for name in with_scenario:
        assert SCENARIO_TEXT_EXAMPLE in " ".join(commands[name].format_help().split())
