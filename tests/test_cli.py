"""The command line: run, scenarios, and one-line errors with exit status 2."""

import json
import subprocess
import sys

import numpy as np
import pytest

from pncag_fdm.cli import main

REQUIRED_SUMMARY = (
    "scenario",
    "model",
    "end_reason",
    "min_range_m",
    "min_horizontal_range_m",
    "min_normalized_separation",
    "t_cpa_s",
    "max_accel_cmd_mps2",
    "mode_switches",
    "time_in_avoidance_s",
    "max_lateral_deviation_m",
    "max_vertical_deviation_m",
    "reached_goal",
    "intruders",
)


def test_run_writes_summary_and_trajectory(tmp_path, capsys):
    out = tmp_path / "case2"
    assert main(["run", "paper-2d-case2", "--model", "point-mass", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    for k in REQUIRED_SUMMARY:
        assert k in summary
    assert summary["scenario"] == "paper-2d-case2" and summary["model"] == "point-mass"
    data = np.genfromtxt(out / "trajectory.csv", delimiter=",", names=True)
    assert len(data) > 1000
    # the trajectory reproduces the summary's closest approach
    rng = np.hypot(data["int0_x_m"] - data["own_x_m"], data["int0_y_m"] - data["own_y_m"])
    assert rng.min() == pytest.approx(summary["min_range_m"], rel=1e-9)
    assert sorted(p.name for p in out.iterdir()) == ["summary.json", "trajectory.csv"]
    assert "min_normalized_separation" in capsys.readouterr().out


def test_scenarios_lists_names_first(capsys):
    assert main(["scenarios"]) == 0
    lines = capsys.readouterr().out.splitlines()
    names = [ln.split("\t")[0] for ln in lines]
    assert "paper-2d-case1" in names and names == sorted(names)


@pytest.mark.parametrize(
    "args, fragment",
    [
        (["run", "no-such-scenario"], "unknown scenario"),
        (["run", "paper-2d-case1", "--model", "warp"], "invalid choice"),
        (["frobnicate"], "invalid choice"),
        (
            ["run", "paper-2d-case1", "--model", "point-mass", "--sensor", "radar", "--seed", "-1"],
            "--seed: expected a non-negative integer, got '-1'",
        ),
        (["run", "paper-2d-case1", "--seed", "1.5"], "--seed: expected a non-negative integer"),
        (["compare", "paper-2d-case1", "--seed", "x", "--out", "o"], "--seed: expected a non-negative integer"),
    ],
)
def test_errors_are_one_line_exit_2(tmp_path, capsys, args, fragment):
    out = tmp_path / "out"
    assert main_exit(args + ["--out", str(out)] if args[0] == "run" else args) == 2
    err = capsys.readouterr().err
    assert fragment in err and err.count("\n") == 1 and "Traceback" not in err
    assert not out.exists()


def test_bad_scenario_leaves_nothing_behind(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("name = 'x'\n")
    out = tmp_path / "out"
    assert main(["run", str(bad), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and err.count("\n") == 1
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]


def test_module_entry_point(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "pncag_fdm", "run", str(tmp_path / "missing.toml")], capture_output=True, text=True
    )
    assert proc.returncode == 2 and "unknown scenario" in proc.stderr and "Traceback" not in proc.stderr


def main_exit(args):
    try:
        return main(args)
    except SystemExit as exc:
        return exc.code


def test_unknown_airframe_named_in_one_line(tmp_path, capsys):
    assert main(["run", "paper-2d-case1", "--airframe", "nope", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "airframe 'nope'" in err and err.count("\n") == 1 and not (tmp_path / "o").exists()
    assert main(["run", "paper-2d-case1", "--model", "point-mass", "--airframe", "f16"]) == 2
    assert "only the jsbsim model" in capsys.readouterr().err
