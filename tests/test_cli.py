"""The command line: run, scenarios, and one-line errors with exit status 2."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from pncag_fdm.cli import main
from pncag_fdm.core.errors import PncagError
from pncag_fdm.outputs.plotting import RUN_FIGURES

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


@pytest.mark.slow
def test_run_with_the_compiled_update_flies_the_same_flight(tmp_path, capsys):
    """`pncag run --compiled-update` on JSBSim: the same trajectory file and summary as the scalar loop's."""
    a, b = tmp_path / "a", tmp_path / "b"
    assert main(["run", "paper-2d-case2", "--out", str(a)]) == 0
    assert main(["run", "paper-2d-case2", "--compiled-update", "--out", str(b)]) == 0
    assert (a / "trajectory.csv").read_bytes() == (b / "trajectory.csv").read_bytes()
    assert json.loads((a / "summary.json").read_text()) == json.loads((b / "summary.json").read_text())


def test_run_refuses_the_compiled_update_off_jsbsim(capsys):
    assert main(["run", "paper-2d-case1", "--model", "point-mass", "--compiled-update"]) == 2
    err = capsys.readouterr().err
    assert "--compiled-update" in err and "jsbsim" in err and len(err.strip().splitlines()) == 1


# ---------------------------------------------------------------------- plot, export, paper: bad input
@pytest.fixture(scope="module")
def run_folder(tmp_path_factory):
    """A run folder written by 'pncag run --out' (copy it before damaging it)."""
    out = tmp_path_factory.mktemp("flown") / "case1"
    assert main(["run", "paper-2d-case1", "--model", "point-mass", "--out", str(out), "--json"]) == 0
    return out


def _copy_run(run_folder, tmp_path):
    import shutil

    return Path(shutil.copytree(run_folder, tmp_path / "run"))


def _listing(folder):
    """Every path under ``folder`` (hidden ones too), relative."""
    return sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*"))


def _one_line_error(capsys, *fragments):
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("pncag") and "Traceback" not in err and "Warning" not in err, err
    for fragment in fragments:
        assert fragment in err, (fragment, err)
    return err


@pytest.mark.parametrize("command", ["plot", "export"])
@pytest.mark.parametrize(
    "key, value, fragment",
    [
        ("goal_m", "x", "expected an array of 3 finite numbers"),
        ("start_m", [1], "expected an array of 3 finite numbers"),
        ("goal_m", [0.0, 1e300, 0.0], "expected an array of 3 finite numbers"),
        ("min_normalized_separation", "x", "expected a finite non-negative number"),
        ("scenario", None, "expected a non-empty string"),
        ("intruders", "x", "expected an array of objects"),
        ("intruders", ["a"], "expected an object"),
        ("origin_lat_deg", 200.0, "expected a latitude"),
    ],
)
def test_plot_and_export_refuse_a_corrupt_summary(run_folder, tmp_path, capsys, recwarn, command, key, value, fragment):
    run = _copy_run(run_folder, tmp_path)
    summary = json.loads((run / "summary.json").read_text())
    summary[key] = value
    (run / "summary.json").write_text(json.dumps(summary))
    before = _listing(tmp_path)
    assert main([command, str(run)]) == 2
    key_name = key if key != "intruders" or value == "x" else "intruders[0]"
    _one_line_error(capsys, str(run / "summary.json"), f"key '{key_name}'", fragment)
    assert _listing(tmp_path) == before and not recwarn.list


def _damage_trajectory(run, damage):
    traj = run / "trajectory.csv"
    lines = traj.read_text().splitlines()
    names = lines[0].split(",")

    def set_column(name, value):
        k = names.index(name)
        rows = [r.split(",") for r in lines[1:]]
        for r in rows:
            r[k] = value
        traj.write_text("\n".join([lines[0], *(",".join(r) for r in rows)]) + "\n")

    if damage == "huge-own-x":
        set_column("own_x_m", "1e300")
    elif damage == "nan-intruder":
        set_column("int0_y_m", "nan")
    elif damage == "inf-intruder-velocity":
        set_column("int0_vx_mps", "inf")
    elif damage == "header-only":
        traj.write_text(lines[0] + "\n")
    elif damage == "binary":
        traj.write_bytes(b"\x00\x01\x02\x03")
    elif damage == "short-row":
        traj.write_text("\n".join([*lines[:5], lines[5].rsplit(",", 1)[0], *lines[6:]]) + "\n")
    elif damage == "truncated":
        text = traj.read_text()
        traj.write_text(text[: len(text) // 2])


@pytest.mark.parametrize("command", ["plot", "export"])
@pytest.mark.parametrize(
    "damage, fragments",
    [
        ("huge-own-x", ["column own_x_m: expected values within +-1e+09 m, got 1e+300"]),
        ("nan-intruder", ["column int0_y_m: expected finite values, got nan"]),
        ("inf-intruder-velocity", ["column int0_vx_mps: expected finite values, got inf"]),
        ("header-only", ["no data rows"]),
        ("binary", ["line 1: expected a header of comma-separated column names"]),
        ("short-row", ["line 6: not a numeric CSV table", "values, expected"]),
        ("truncated", ["not a numeric CSV table", "values, expected"]),
    ],
)
def test_plot_and_export_refuse_a_bad_trajectory(run_folder, tmp_path, capsys, recwarn, command, damage, fragments):
    run = _copy_run(run_folder, tmp_path)
    _damage_trajectory(run, damage)
    before = _listing(tmp_path)
    assert main([command, str(run)]) == 2
    err = _one_line_error(capsys, str(run / "trajectory.csv"), *fragments)
    assert "usecols" not in err
    assert _listing(tmp_path) == before and not recwarn.list  # no figure, no export, no temporary folder


def test_a_huge_coordinate_is_one_line_from_the_shell(run_folder, tmp_path):
    run = _copy_run(run_folder, tmp_path)
    _damage_trajectory(run, "huge-own-x")
    before = _listing(tmp_path)
    for command in ("plot", "export"):
        proc = subprocess.run([sys.executable, "-m", "pncag_fdm", command, str(run)], capture_output=True, text=True)
        assert proc.returncode == 2 and proc.stderr.count("\n") == 1 and "own_x_m" in proc.stderr, proc.stderr
    assert _listing(tmp_path) == before


def test_plot_and_export_write_all_or_nothing(run_folder, tmp_path, capsys, monkeypatch):
    import pncag_fdm.outputs.export as export

    run = _copy_run(run_folder, tmp_path)
    before = _listing(tmp_path)

    def broken(run, path, **kw):
        raise PncagError(f"{path}: cannot write: disk full")

    monkeypatch.setattr(export, "write_geodetic_csv", broken)
    assert main(["export", str(run), "--formats", "acmi,kml,csv"]) == 2
    _one_line_error(capsys, "geodetic.csv: cannot write")
    assert _listing(tmp_path) == before  # neither replay.acmi nor tracks.kml, written before, is left
    monkeypatch.undo()
    assert main(["export", str(run), "--out", str(tmp_path / "exp")]) == 0
    assert _listing(tmp_path / "exp") == ["geodetic.csv", "replay.acmi", "tracks.kml"]
    assert main(["plot", str(run)]) == 0
    assert _listing(run) == sorted(["summary.json", "trajectory.csv", *(f"{n}.png" for n in RUN_FIGURES)])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["exp", "run"]  # no temporary folder left


@pytest.mark.parametrize("every", ["inf", "nan", "0", "-1", "x", "-inf"])
def test_export_every_must_be_finite_and_positive(run_folder, tmp_path, capsys, every):
    run = _copy_run(run_folder, tmp_path)
    before = _listing(tmp_path)
    assert main_exit(["export", str(run), f"--every={every}"]) == 2
    err = _one_line_error(capsys, "--every", "expected a finite positive number of seconds", repr(every))
    assert "every_s" not in err
    assert _listing(tmp_path) == before


def test_export_every_below_the_sample_spacing_keeps_every_sample(run_folder, tmp_path, capsys, recwarn):
    run = _copy_run(run_folder, tmp_path)
    out = tmp_path / "exp"
    assert main(["export", str(run), "--every", "1e-300", "--formats", "csv", "--out", str(out)]) == 0
    n_samples = len((run / "trajectory.csv").read_text().splitlines()) - 1
    assert len((out / "geodetic.csv").read_text().splitlines()) - 1 == n_samples
    assert not recwarn.list and capsys.readouterr().err == ""


@pytest.mark.parametrize("command", ["run", "compare", "plot", "export", "paper"])
def test_an_empty_out_is_refused(run_folder, tmp_path, capsys, monkeypatch, command):
    monkeypatch.chdir(tmp_path)
    head = {
        "run": ["run", "paper-2d-case1", "--model", "point-mass"],
        "compare": ["compare", "paper-2d-case1"],
        "plot": ["plot", str(run_folder)],
        "export": ["export", str(run_folder)],
        "paper": ["paper", "--case", "paper-2d-case1", "--quiet"],
    }[command]
    before = _listing(run_folder)
    assert main_exit([*head, "--out", ""]) == 2
    _one_line_error(capsys, "--out", "expected a folder path, got ''")
    assert list(tmp_path.iterdir()) == [] and _listing(run_folder) == before


@pytest.mark.parametrize("readme", ["no-markers", "end-before-start", "start-only", "folder", "missing", "binary"])
def test_paper_checks_the_readme_before_flying(tmp_path, capsys, monkeypatch, readme):
    import pncag_fdm.studies.compare as compare
    from pncag_fdm.studies.paper import END, START

    def no_flight(*args, **kwargs):
        raise AssertionError("a case was flown before the README was checked")

    monkeypatch.setattr(compare, "fly_models", no_flight)
    path = tmp_path / "README.md"
    content = {
        "no-markers": "# title\n",
        "end-before-start": f"{END}\n{START}\n",
        "start-only": f"{START}\n",
        "binary": b"\xff\xfe\x00",
    }.get(readme)
    if isinstance(content, bytes):
        path.write_bytes(content)
    elif content is not None:
        path.write_text(content)
    elif readme == "folder":
        path.mkdir()
    out = tmp_path / "paper"
    assert main(["paper", "--out", str(out), "--readme", str(path), "--quiet"]) == 2
    err = _one_line_error(capsys, str(path), "--readme")
    if readme in ("no-markers", "end-before-start", "start-only"):
        assert "markers" in err and path.read_text() == content
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == (
        [] if readme == "missing" else ["README.md"]
    )
