"""Figures of a run: fixed-size, non-blank PNGs whose plotted data agree with the summary."""

import dataclasses

import numpy as np
import pytest
from matplotlib.image import imread

from pncag_fdm.core.errors import PncagError
from pncag_fdm.evaluation.metrics import summarize
from pncag_fdm.outputs.plotting import (
    COMPARISON_FIGURES,
    FIG_SIZE_PX,
    MAX_POINTS,
    RUN_FIGURES,
    keep_indices,
    make_comparison_figures,
    make_run_figures,
    plot_comparison,
    plot_run,
)
from pncag_fdm.outputs.runio import RunData
from pncag_fdm.scenarios.loader import load_scenario
from pncag_fdm.sim.loop import run as simulate


@pytest.fixture(scope="module")
def case3():
    result = simulate(load_scenario("paper-2d-case3"), model="point-mass")
    return RunData.from_result(result, summarize(result))


@pytest.fixture(scope="module")
def fake_jsbsim(case3):
    """The same flight relabelled as a JSBSim run, with attitude and a lagged 'achieved' acceleration."""
    c = dict(case3.columns)
    lag = 50  # samples
    for axis, name in zip("xyz", ("accel_x_mps2", "accel_y_mps2", "accel_z_mps2"), strict=True):
        cmd = c[f"a_cmd_{axis}_mps2"]
        c[name] = np.r_[np.zeros(lag), cmd[:-lag]]
    c["phi_rad"] = np.zeros_like(c["t_s"])
    c["theta_rad"] = np.zeros_like(c["t_s"])
    c["psi_rad"] = np.arctan2(c["own_vy_mps"], c["own_vx_mps"])
    return RunData(summary={**case3.summary, "model": "jsbsim"}, columns=c)


def _line(fig, gid):
    lines = [ln for ax in fig.axes for ln in ax.lines if ln.get_gid() == gid]
    assert len(lines) == 1, f"expected one line with gid {gid!r}, found {len(lines)}"
    return lines[0]


def _check_png(path):
    img = imread(path)
    assert img.shape[:2] == (FIG_SIZE_PX[1], FIG_SIZE_PX[0])  # rows = height, columns = width
    assert img.shape[2] in (3, 4)
    assert float(np.var(img[..., :3])) > 0.0  # not blank


def test_plot_run_writes_every_figure_at_its_fixed_size(case3, tmp_path):
    paths = plot_run(case3, tmp_path / "figs")
    assert [p.name for p in paths] == [f"{n}.png" for n in RUN_FIGURES]
    for p in paths:
        assert p.stat().st_size > 0
        _check_png(p)


def test_plotted_normalized_separation_reaches_the_summary_minimum(case3):
    fig = make_run_figures(case3)["separation"]
    line = _line(fig, "normalized:int0")
    y = np.asarray(line.get_ydata())
    # the run has more samples than the drawing budget: the line is decimated, its minimum kept exactly
    assert len(case3.t) > MAX_POINTS and len(y) < len(case3.t)
    assert y.min() == pytest.approx(case3.summary["min_normalized_separation"], rel=1e-12)
    assert y.min() == pytest.approx(case3.summary["intruders"][0]["min_normalized_separation"], rel=1e-12)
    x_at_min = np.asarray(line.get_xdata())[np.argmin(y)]
    assert x_at_min == pytest.approx(case3.summary["intruders"][0]["t_min_normalized_separation_s"])
    unit = _line(fig, "unit_line")
    assert set(np.asarray(unit.get_ydata(), dtype=float)) == {1.0}
    rng = np.asarray(_line(fig, "range:int0").get_ydata())
    assert rng.min() == pytest.approx(case3.summary["min_range_m"], rel=1e-12)


def test_top_view_draws_the_flown_track_in_km_and_the_safety_circle(case3):
    fig = make_run_figures(case3)["top_view"]
    own = _line(fig, "own_track")
    x, y = np.asarray(own.get_xdata()), np.asarray(own.get_ydata())
    assert (x[0], y[0]) == pytest.approx((case3.columns["own_x_m"][0] / 1e3, case3.columns["own_y_m"][0] / 1e3))
    assert (x[-1], y[-1]) == pytest.approx((case3.columns["own_x_m"][-1] / 1e3, case3.columns["own_y_m"][-1] / 1e3))
    # avoidance segments exist and are a part of the track
    avoid = np.asarray(_line(fig, "own_avoidance").get_xdata())
    assert 0 < np.count_nonzero(np.isfinite(avoid)) < len(avoid)
    circle = next(p for ax in fig.axes for p in ax.patches if p.get_gid() == "int0_safety_circle")
    assert circle.get_radius() == pytest.approx(case3.safety_radius_m / 1e3)
    # the circle is centred on the intruder at the ownship's closest approach
    k = int(np.argmin(case3.separation(0).range_m))
    assert circle.center == pytest.approx((case3.columns["int0_x_m"][k] / 1e3, case3.columns["int0_y_m"][k] / 1e3))
    goal = _line(fig, "goal")
    assert (goal.get_xdata()[0], goal.get_ydata()[0]) == pytest.approx(
        (case3.summary["goal_m"][0] / 1e3, case3.summary["goal_m"][1] / 1e3)
    )


def test_achieved_acceleration_is_drawn_only_when_the_run_has_it(case3, fake_jsbsim):
    plain = make_run_figures(case3)["acceleration"]
    assert not [ln for ax in plain.axes for ln in ax.lines if str(ln.get_gid()).startswith("a_achieved")]
    peak = np.asarray(_line(plain, "a_h_cmd_mps2").get_ydata())
    assert np.abs(peak).max() == pytest.approx(np.abs(case3.columns["a_h_cmd_mps2"]).max())
    fig = make_run_figures(fake_jsbsim)["acceleration"]
    ach = np.asarray(_line(fig, "a_achieved:x").get_ydata())
    assert np.abs(ach).max() == pytest.approx(np.abs(fake_jsbsim.columns["accel_x_mps2"]).max())


def test_mode_timeline_keeps_every_mode_switch(case3):
    line = _line(make_run_figures(case3)["mode_timeline"], "timeline:mode")
    y = np.asarray(line.get_ydata())
    assert np.count_nonzero(np.diff(y)) == case3.summary["mode_switches"]


def test_plot_run_copes_with_absent_optional_columns(case3):
    cols = {
        k: v
        for k, v in case3.columns.items()
        if k in ("t_s", "own_x_m", "own_y_m", "own_z_m", "mode") or k.startswith("int0_")
    }
    figs = make_run_figures(dataclasses.replace(case3, columns=cols))
    assert list(figs) == list(RUN_FIGURES)
    texts = [t.get_text() for ax in figs["acceleration"].axes for t in ax.texts]
    assert "no ENU acceleration columns in this run" in texts
    # the mode timeline shows only the signals the run has
    assert [ln.get_gid() for ax in figs["mode_timeline"].axes for ln in ax.lines] == ["timeline:mode"]


def test_plot_comparison_overlays_the_runs(case3, fake_jsbsim, tmp_path):
    runs = {"point-mass": case3, "jsbsim": fake_jsbsim}
    paths = plot_comparison(runs, tmp_path / "cmp")
    assert [p.name for p in paths] == [f"{n}.png" for n in COMPARISON_FIGURES]
    for p in paths:
        _check_png(p)
    figs = make_comparison_figures(runs)
    for label, run in runs.items():
        y = np.asarray(_line(figs["comparison_normalized_separation"], f"normalized:{label}").get_ydata())
        assert y.min() == pytest.approx(run.summary["min_normalized_separation"], rel=1e-12)
    acc = figs["comparison_acceleration"]
    _line(acc, "a_achieved:x:jsbsim")
    assert not [ln for ax in acc.axes for ln in ax.lines if ln.get_gid() == "a_achieved:x:point-mass"]


def test_plot_comparison_refuses_mixed_or_no_runs(case3):
    other = dataclasses.replace(case3, summary={**case3.summary, "scenario": "paper-2d-case1"})
    with pytest.raises(PncagError, match="one scenario"):
        make_comparison_figures({"a": case3, "b": other})
    with pytest.raises(PncagError, match="non-empty"):
        make_comparison_figures({})


def test_keep_indices_preserves_extremes_and_changes_within_budget():
    n = 200_000
    t = np.linspace(0.0, 100.0, n)
    y = np.sin(7.3 * t) + 1e-3 * t
    y[123_457] = -5.0  # a one-sample dip must survive
    mode = (t > 42.0).astype(float)
    idx = keep_indices(n, series=(y,), steps=(mode,))
    assert len(idx) <= 2 * MAX_POINTS
    assert idx[0] == 0 and idx[-1] == n - 1 and np.all(np.diff(idx) > 0)
    assert y[idx].min() == y.min() and y[idx].max() == y.max()
    k = int(np.flatnonzero(np.diff(mode))[0])
    assert k in idx and k + 1 in idx
    assert np.array_equal(keep_indices(10, series=(np.arange(10.0),)), np.arange(10))


def test_plot_run_leaves_nothing_when_a_figure_fails(case3, tmp_path, monkeypatch):
    from matplotlib.figure import Figure

    out = tmp_path / "figs"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    calls = []
    savefig = Figure.savefig

    def fail_third(self, *args, **kwargs):
        calls.append(args[0])
        if len(calls) == 3:
            raise OSError(28, "No space left on device")
        return savefig(self, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", fail_third)
    with pytest.raises(PncagError) as info:
        plot_run(case3, out)
    assert "cannot write the output: No space left on device" in str(info.value) and str(out) in str(info.value)
    assert len(calls) == 3 and all(p.parent != out for p in calls)  # drawn elsewhere, not in place
    assert sorted(p.name for p in out.iterdir()) == ["keep.txt"]  # the two figures drawn are not left
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figs"]  # nor the temporary folder
    monkeypatch.undo()
    paths = plot_run(case3, out)
    assert paths == [out / f"{n}.png" for n in RUN_FIGURES]
    assert sorted(p.name for p in out.iterdir()) == sorted(["keep.txt", *(f"{n}.png" for n in RUN_FIGURES)])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figs"]


def test_plot_run_refuses_an_output_path_that_is_a_file(case3, tmp_path):
    target = tmp_path / "figs"
    target.write_text("not a folder")
    with pytest.raises(PncagError, match="exists and is not a folder"):
        plot_run(case3, target)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figs"] and target.read_text() == "not a folder"


def test_runs_with_extreme_but_valid_values_are_drawn(case3, tmp_path):
    cols = {k: v.copy() for k, v in case3.columns.items()}
    cols["own_x_m"][100] = 1e9  # the largest coordinate accepted
    cols["a_cmd_x_mps2"][100] = 1e300  # optional columns are drawn as they are
    cols["a_h_cmd_mps2"][100] = np.nan
    paths = plot_run(dataclasses.replace(case3, columns=cols), tmp_path / "figs")
    for p in paths:
        _check_png(p)


def _campaign_rows(laws, n=6):
    rows = []
    for i in range(n):
        for law in laws:
            eq = law != "none"
            rows.append({"encounter": i, "avoidance": law, "error": "", "weight": 1.0, "nmac": (not eq) and i == 0,
                         "lowc_do365": i < 2, "min_horizontal_range_m": 100.0 * (i + 1) + 500.0 * eq,
                         "hmd_m": 50.0 * i, "vmd_m": 10.0 * i})  # fmt: skip
    return rows


def _manoeuvre(n):
    return {"n": n, "mean": 1.0, "p95": 2.0}


def test_campaign_figures_come_from_their_table_and_a_figure_its_laws_cannot_draw_is_left_out():
    """The campaign's figures are CAMPAIGN_FIGURES in that order; the paired figures (hmd_vmd, risk_ratio)
    need an unequipped and an equipped law, and the manoeuvre figure a manoeuvre statistic."""
    from pncag_fdm.outputs.plotting import CAMPAIGN_FIGURES, make_campaign_figures

    stats = {"avoidance": {"none": {"manoeuvre": {"max_lateral_deviation_m": _manoeuvre(6)}},
                           "pncag": {"risk_ratio": 0.0, "risk_ratio_ci95": [0.0, 3.0], "lowc_ratio": 1.0,
                                     "manoeuvre": {"max_lateral_deviation_m": _manoeuvre(6)}}}}  # fmt: skip
    figs = make_campaign_figures(_campaign_rows(("none", "pncag")), stats)
    assert list(figs) == list(CAMPAIGN_FIGURES)
    hmd_vmd = figs["hmd_vmd"].axes[0]
    # the events by the equipped outcome: encounters 0 and 1 lost well clear; 2..5 kept it
    counts = sorted(line.get_label() for line in hmd_vmd.get_lines())
    assert counts == ["kept well clear (4)", "lost DO-365 well clear (2)"]
    only_none = make_campaign_figures(_campaign_rows(("none",)), {"avoidance": {"none": {}}})
    assert list(only_none) == ["separation"]
