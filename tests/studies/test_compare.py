"""The comparison of models, its report, and the plot / export / compare / paper verbs of the CLI."""

import json

import pytest

from pncag_fdm.cli import main
from pncag_fdm.evaluation.metrics import summarize
from pncag_fdm.scenarios.loader import load_scenario
from pncag_fdm.sim.loop import run
from pncag_fdm.studies.compare import compare_runs, model_figures, trajectory_deviation


@pytest.fixture(scope="module")
def case3():
    sc = load_scenario("paper-2d-case3")
    a = run(sc, model="point-mass")
    b = run(sc, model="point-mass-continuous")
    return (a, summarize(a)), (b, summarize(b))


def test_figures_agree_with_summaries(case3):
    (a, sa), _ = case3
    f = model_figures(a.columns, sa)
    assert f["min_range_m"] == pytest.approx(sa["min_range_m"], rel=1e-12)
    assert f["t_min_range_s"] == pytest.approx(sa["t_cpa_s"])
    assert f["min_normalized_separation"] == sa["min_normalized_separation"]
    # point-mass: the achieved acceleration is the command (normal to v_rel, held): tracking error of the
    # order of the command's change over one 0.05 s hold, a few per cent of the 1.2 m/s^2 command
    assert f["accel_tracking_rms_mps2"] < 0.05
    # extra path of a 1 km detour over 20 km: a few tens of metres (Pythagoras: 2 * 1000^2 / 10000 = 200 m max)
    assert 0.0 < f["extra_path_length_m"] < 200.0


def test_deviation_of_a_run_from_itself_is_zero(case3):
    (a, _), _ = case3
    d = trajectory_deviation(a.columns, a.columns)
    assert d["max_horizontal_deviation_m"] == 0.0 and d["max_vertical_deviation_m"] == 0.0


def test_compare_runs_differences(case3):
    (a, sa), (b, sb) = case3
    comp = compare_runs({"fixed": (a.columns, sa), "continuous": (b.columns, sb)})
    d = comp["differences"]["continuous"]
    assert d["min_range_m"] == pytest.approx(
        comp["models"]["continuous"]["min_range_m"] - comp["models"]["fixed"]["min_range_m"]
    )
    # the two integrations of the same model: within a metre along the whole flight
    assert comp["deviation"]["continuous"]["max_horizontal_deviation_m"] < 1.0


@pytest.mark.slow
def test_cli_compare_plot_export(tmp_path, capsys):
    out = tmp_path / "cmp"
    assert main(["compare", "paper-2d-case2", "--out", str(out)]) == 0
    comp = json.loads((out / "comparison.json").read_text())
    assert set(comp["models"]) == {"point-mass", "jsbsim-f16"}
    for label in comp["models"]:
        s = json.loads((out / "runs" / label / "summary.json").read_text())
        assert comp["models"][label]["min_normalized_separation"] == s["min_normalized_separation"]
    report = (out / "report.md").read_text()
    assert "jsbsim-f16 - point-mass" in report and "comparison_top_view.png" in report
    run_dir = out / "runs" / "jsbsim-f16"
    assert main(["plot", str(run_dir)]) == 0
    assert (run_dir / "top_view.png").stat().st_size > 10_000
    assert main(["export", str(run_dir), "--formats", "acmi,kml"]) == 0
    assert (run_dir / "replay.acmi").read_text().startswith("FileType=text/acmi/tacview")


def test_cli_plot_and_export_errors(tmp_path, capsys):
    assert main(["plot", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert str(tmp_path) in err and err.count("\n") == 1
    assert main(["export", str(tmp_path), "--formats", "gpx"]) == 2
    assert "gpx" in capsys.readouterr().err
    assert main(["compare", "no-such-scenario", "--out", str(tmp_path / "x")]) == 2
    assert not (tmp_path / "x").exists()


def test_paper_readme_markers(tmp_path):
    from pncag_fdm.core.errors import PncagError
    from pncag_fdm.studies.paper import END, START, update_readme

    readme = tmp_path / "R.md"
    readme.write_text(f"head\n{START}\nold\n{END}\ntail\n")
    update_readme(readme, f"{START}\nnew\n{END}")
    assert readme.read_text() == f"head\n{START}\nnew\n{END}\ntail\n"
    readme.write_text("no markers")
    with pytest.raises(PncagError, match="markers"):
        update_readme(readme, "x")


@pytest.mark.slow
def test_cli_paper_one_case(tmp_path, capsys):
    out = tmp_path / "paper"
    assert main(["paper", "--out", str(out), "--case", "paper-2d-case2", "--airframe", "f16", "--airframe", "A4"]) == 0
    rows = json.loads((out / "table.json").read_text())
    assert [r["model"] for r in rows] == ["point-mass", "jsbsim-f16", "jsbsim-A4"]
    assert all(r["reached_goal"] for r in rows)
    assert (out / "paper-2d-case2" / "comparison_top_view.png").is_file()
    assert "| paper-2d-case2 | Fig. 5 | jsbsim-A4 |" in (out / "table.md").read_text()
    assert main(["paper", "--out", str(tmp_path / "x"), "--case", "nope"]) == 2
    assert not (tmp_path / "x").exists()


def test_fly_models_refuses_a_shared_information_source():
    """A tracked source keeps its tracker's state: a second model would start where the first ended."""
    from pncag_fdm.sim.sources import information_source
    from pncag_fdm.studies.compare import fly_models

    sc = load_scenario("paper-2d-case1")
    with pytest.raises(ValueError, match="sensor= and seed="):
        fly_models(sc, models=("point-mass",), intruder_source=information_source(sc, "radar", 0))
