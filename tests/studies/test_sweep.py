"""Sweeps: one campaign per value of a key, checked before anything flies; the TOML writer; the statistics."""

import json
import math
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from templates import SWEEP

from pncag_fdm.cli import main
from pncag_fdm.evaluation.statistics import weighted_quantile
from pncag_fdm.studies.campaign import read_rows
from pncag_fdm.studies.sweep import METRICS, distributions, dumps, plan_sweep

ROOT = Path(__file__).resolve().parents[2]

DRAWN = ("weight", "drawn_hmd_m", "drawn_vmd_m", "drawn_t_cpa_s", "drawn_own_speed_mps", "drawn_intruder_speed_mps")


@pytest.fixture
def config(tmp_path):
    p = tmp_path / "c.toml"
    p.write_text(SWEEP)
    return p


def _parts(folder):
    return {p: p.stat().st_mtime_ns for p in sorted(Path(folder).rglob("part-*.parquet"))}


def test_a_small_sweep_flies_one_campaign_per_value_on_the_same_encounters(config, tmp_path, capsys, monkeypatch):
    out = tmp_path / "sweep"
    args = ["sweep", str(config), "--param", "guidance.navigation_constant", "--values", "2,4"]
    assert main([*args, "--out", str(out), "--workers", "1", "--quiet"]) == 0
    printed = capsys.readouterr().out
    names = ["guidance.navigation_constant=2", "guidance.navigation_constant=4"]
    assert sorted(p.name for p in out.iterdir() if p.is_dir()) == ["figures", *names]
    for name in names:  # each an ordinary campaign folder: its file with the one key set
        text = (out / name / "campaign.toml").read_text()
        assert tomllib.loads(text)["guidance"]["navigation_constant"] == float(name.split("=")[1])
        assert tomllib.loads(text)["encounters"] == tomllib.loads(SWEEP)["encounters"]
    saved = json.loads((out / "sweep.json").read_text())
    rows = saved["rows"]
    assert saved["param"] == "guidance.navigation_constant" and saved["values"] == [2.0, 4.0]
    assert [(r["value"], r["avoidance"]) for r in rows] == [(v, a) for v in (2.0, 4.0) for a in ("none", "pncag")]
    for r in rows:  # the campaign's statistics, as its campaign.json has them
        stats = json.loads((out / r["folder"] / "campaign.json").read_text())
        e = stats["avoidance"][r["avoidance"]]
        assert r["encounters"] == 20 and r["failed"] == 0 and r["p_nmac"] == e["p_nmac"]
        assert [r["p_lowc_do365_ci95_low"], r["p_lowc_do365_ci95_high"]] == e["p_lowc_do365_ci95"]
        assert r.get("risk_ratio") == e.get("risk_ratio")
        flights = [f for f in read_rows(out / r["folder"]) if f["avoidance"] == r["avoidance"]]
        accel = [f["max_accel_cmd_avoidance_mps2"] for f in flights]
        assert r["max_accel_cmd_avoidance_mps2_mean"] == pytest.approx(np.mean(accel), rel=1e-12)  # weights 1
        assert r["max_accel_cmd_avoidance_mps2_n"] == 20
    csv_lines = (out / "sweep.csv").read_text().splitlines()
    assert len(csv_lines) == 5 and csv_lines[0].startswith("param,value,avoidance,folder,")
    assert len(printed.splitlines()) >= 6 and "guidance.navigation_constant=4  pncag" in printed
    # the same encounters at both values: the drawn columns agree; the law's flights do not
    a, b = ({(f["encounter"], f["avoidance"]): f for f in read_rows(out / n)} for n in names)
    assert set(a) == set(b) and len(a) == 40
    assert all(a[k][c] == b[k][c] for k in a for c in DRAWN)
    assert all(a[k]["min_range_m"] == b[k]["min_range_m"] for k in a if k[1] == "none")
    assert any(a[k]["max_accel_cmd_avoidance_mps2"] != b[k]["max_accel_cmd_avoidance_mps2"] for k in a)
    figures = sorted(p.name for p in (out / "figures").glob("*.png"))
    assert figures == ["sweep_commands.png", "sweep_events.png", "sweep_path.png"]
    # run again: nothing new is flown, the same rows come out; without matplotlib a note instead of figures
    before = _parts(out)
    monkeypatch.setitem(
        sys.modules, "pncag_fdm.outputs.plotting", None
    )  # import pncag_fdm.outputs.plotting: ImportError
    assert main([*args, "--out", str(out), "--workers", "1", "--quiet", "--figures", str(tmp_path / "f")]) == 0
    assert "matplotlib is not installed" in capsys.readouterr().out and not (tmp_path / "f").exists()
    assert _parts(out) == before and json.loads((out / "sweep.json").read_text())["rows"] == rows


@pytest.mark.parametrize(
    ("param", "values", "match"),
    [
        ("guidance.navigation_constant", "2,abc", "guidance.navigation_constant = 'abc': expected a number"),
        ("guidance.bogus", "1,2", "--param guidance.bogus: not a key.*'guidance.bogus': unknown key"),
        ("bogus.x", "1", "--param bogus.x: not a key.*'bogus': unknown key"),
        ("campaign.bogus", "1", "--param campaign.bogus: not a key"),
        ("guidance", "1", "--param guidance: .*a table \\[guidance\\], not a scalar key"),
        ("encounters.hmd_m", "1,2", "--param encounters.hmd_m: .*an array, not a scalar key"),
        ("ownship.goal_m", "1", "--param ownship.goal_m: .*an array, not a scalar key"),
        ("guidance.navigation_constant", "", "--values '': expected a comma-separated list"),
        ("guidance.navigation_constant", "2,,3", "an empty value of guidance.navigation_constant"),
        ("guidance.navigation_constant", "2,3,2.0", "guidance.navigation_constant = '2.0': the same value as '2'"),
        ("campaign.encounters", "10,2.5", "campaign.encounters = '2.5': expected a whole number"),
        (
            "guidance.safety_radius_m",
            "1000,-1",
            "guidance.safety_radius_m = '-1' is refused: .*c.toml: key 'guidance.safety_radius_m': expected a positive",
        ),
        ("simulation.dt_s", "0.01,0.003", "simulation.dt_s = '0.003' is refused: .*guidance.rate_hz"),
    ],
)
def test_a_bad_sweep_is_one_line_exit_2_and_leaves_nothing(config, tmp_path, capsys, param, values, match):
    import re

    out = tmp_path / "never"
    assert main(["sweep", str(config), "--param", param, "--values", values, "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("pncag: error: ") and re.search(match, err), err
    assert not out.exists()


@pytest.mark.parametrize(
    ("extra", "match"),
    [(["--workers", "0"], "--workers 0: expected at least 1"), (["--workers", "1", "--scheduler", "h:1"], "not with")],
)
def test_bad_options_are_one_line_exit_2_and_leave_nothing(config, tmp_path, capsys, extra, match):
    out = tmp_path / "never"
    args = ["sweep", str(config), "--param", "guidance.rate_hz", "--values", "10,20", "--out", str(out), *extra]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and match in err and not out.exists()


def test_a_bad_value_from_the_command_line_flies_nothing(config, tmp_path):
    """The real command: a refused value after a good one; exit 2, one line, no folder, nothing flown."""
    out = tmp_path / "never"
    cmd = [sys.executable, "-m", "pncag_fdm", "sweep", str(config), "--param", "guidance.safety_radius_m"]
    done = subprocess.run([*cmd, "--values", "900,-1", "--out", str(out)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.count("\n") == 1 and "guidance.safety_radius_m = '-1' is refused" in done.stderr
    assert not out.exists()


def test_a_folder_of_another_campaign_is_refused_before_anything_flies(config, tmp_path):
    from pncag_fdm.core.errors import PncagError

    out = tmp_path / "s"
    (out / "guidance.rate_hz=10").mkdir(parents=True)
    (out / "guidance.rate_hz=10" / "campaign.toml").write_text("[campaign]\n")
    with pytest.raises(PncagError, match="guidance.rate_hz=10: the folder holds another campaign"):
        plan_sweep(config, "guidance.rate_hz", "20,10", out)
    assert sorted(p.name for p in out.iterdir()) == ["guidance.rate_hz=10"]


def test_keys_absent_from_the_file_take_their_schema_type(config):
    """A key left at its default is swept as its type: N = 2 is the float 2.0, a string key takes text."""
    plan = plan_sweep(config, "guidance.navigation_constant", "2, 2.5")
    assert [v.value for v in plan.values] == [2.0, 2.5] and all(type(v.value) is float for v in plan.values)
    assert [v.folder for v in plan.values] == ["guidance.navigation_constant=2", "guidance.navigation_constant=2.5"]
    assert [v.config.template["guidance"]["navigation_constant"] for v in plan.values] == [2.0, 2.5]
    laws = plan_sweep(config, "guidance.law", "2d,3d")
    assert [v.value for v in laws.values] == ["2d", "3d"]
    radar = plan_sweep(config, "sensors.radar.range_sigma_m", "10,30")
    assert radar.values[1].config.template["sensors"] == {"radar": {"range_sigma_m": 30.0}}
    mvp = plan_sweep(config, "mvp.speed", "true,false")
    assert [v.value for v in mvp.values] == [True, False] and mvp.values[1].folder == "mvp.speed=false"
    from pncag_fdm.core.errors import PncagError

    with pytest.raises(PncagError, match="mvp.speed = '1': expected true or false"):
        plan_sweep(config, "mvp.speed", "true,1")


# ---------------------------------------------------------------------- the TOML writer
def test_the_writer_round_trips_the_campaign_files_and_awkward_values():
    files = sorted((ROOT / "docs").rglob("*.toml")) + sorted((ROOT / "pncag_fdm" / "scenarios" / "data").glob("*.toml"))
    assert len(files) > 5
    for f in files:
        m = tomllib.loads(f.read_text(encoding="utf-8"))
        assert tomllib.loads(dumps(m)) == m, f
    awkward = {
        "a.b": 'quote " backslash \\ tab \t newline \n bell \x07 del \x7f é 😀',
        "": 0,
        "floats": [0.1, 1e-300, 5e-324, 1.7976931348623157e308, 1e16, -0.0, math.inf, -math.inf, 2.0 / 3.0],
        "ints": [-(2**63), 2**63 - 1, 0],
        "mixed": [[1, 2], [], "x", True, {"inline": {"deep": [1.5]}}],
        "empty": {},
        "t": {"x": 1, "sub": {"y": [{"z": 1}], "e": {}}, "after": False},
        "aot": [{"k": 1, "sub": {"v": "w"}, "inner": [{"q": 2}]}, {"k": 2}],
    }
    back = tomllib.loads(dumps(awkward))
    assert back == awkward
    assert math.copysign(1.0, back["floats"][5]) == -1.0  # -0.0 kept (== 0.0 would not tell)
    assert math.isnan(tomllib.loads(dumps({"n": math.nan}))["n"])
    with pytest.raises(TypeError, match="cannot write"):
        dumps({"when": object()})


_SCALARS = (
    st.integers(min_value=-(2**63), max_value=2**63 - 1)
    | st.floats(allow_nan=False)
    | st.booleans()
    | st.text(alphabet=st.characters(exclude_categories=("Cs",)), max_size=8)
)
_KEYS = st.text(alphabet=st.characters(exclude_categories=("Cs",)), max_size=6)
_VALUES = st.recursive(_SCALARS, lambda inner: st.lists(inner, max_size=3) | st.dictionaries(_KEYS, inner, max_size=3))
_TABLES = st.recursive(
    st.dictionaries(_KEYS, _VALUES, max_size=4),
    lambda inner: st.dictionaries(_KEYS, inner | st.lists(inner, min_size=1, max_size=2) | _VALUES, max_size=3),
    max_leaves=12,
)


@given(_TABLES)
def test_the_writer_round_trips_any_mapping(m):
    assert tomllib.loads(dumps(m)) == m


# ---------------------------------------------------------------------- statistics
def test_weighted_quantiles_are_numpys_inverted_cdf_and_repeat_weights():
    rng = np.random.default_rng(np.random.SeedSequence(1))
    x = rng.normal(size=101)
    for q in (0.05, 0.5, 0.95):
        assert weighted_quantile(x, q, np.ones_like(x)) == np.quantile(x, q, method="inverted_cdf")
    counts = rng.integers(1, 5, size=101)  # a whole-number weight is that many copies
    for q in (0.05, 0.5, 0.95):
        assert weighted_quantile(x, q, counts) == np.quantile(np.repeat(x, counts), q, method="inverted_cdf")


def _rows(values, weights, law="pncag", **extra):
    return [
        {"encounter": i, "avoidance": law, "weight": w, "error": "", "max_accel_cmd_mps2": v, **extra}
        for i, (v, w) in enumerate(zip(values, weights, strict=True))
    ]


def test_distributions_are_weighted_nan_safe_and_their_interval_is_the_standard_error():
    rng = np.random.default_rng(np.random.SeedSequence(2))
    x = rng.normal(10.0, 2.0, size=400)
    rows = _rows(x, np.ones(400))
    d = distributions(rows)["pncag"]["max_accel_cmd_mps2"]
    assert d["mean"] == pytest.approx(x.mean(), rel=1e-12) and d["n"] == 400
    assert d["median"] == np.quantile(x, 0.5, method="inverted_cdf")
    # the bootstrap interval of a mean is +-1.96 standard errors; 2000 resamples put its ends within a few
    # percent of that, so 10 % is a margin that still fails a wrong resampling (e.g. of the flights per law)
    half = 1.96 * x.std(ddof=1) / math.sqrt(400)
    assert d["mean_ci95_high"] - d["mean_ci95_low"] == pytest.approx(2.0 * half, rel=0.10)
    assert distributions(rows) == distributions(rows)  # a fixed seed: the same interval every time
    # weights: the mean of two values weighted 3 to 1; a NaN figure is left out; a failed encounter too
    rows = _rows([1.0, 5.0, math.nan, 100.0], [3.0, 1.0, 1.0, 1.0])
    rows[3]["error"] = "TrimError: no"
    d = distributions(rows)["pncag"]["max_accel_cmd_mps2"]
    assert d["mean"] == pytest.approx(2.0) and d["n"] == 2 and d["median"] == 1.0 and d["p95"] == 5.0
    assert set(distributions(rows)["pncag"]) == {"max_accel_cmd_mps2"}  # the metrics the rows have
    assert "time_in_avoidance_s" in METRICS


def test_the_sweep_figures_use_a_log_axis_where_values_span_decades():
    from pncag_fdm.outputs.plotting import make_sweep_figures

    rows = []
    for n, accel in ((1.5, 300.0), (3.0, 3.0), (5.0, 1.0)):
        for law in ("none", "pncag"):
            rows.append({"value": n, "avoidance": law, "p_nmac": 0.0 if law == "pncag" else 2e-3,
                         "p_nmac_ci95_low": 0.0, "p_nmac_ci95_high": 3e-3,
                         "max_accel_cmd_avoidance_mps2_mean": accel if law == "pncag" else 0.0,
                         "max_accel_cmd_avoidance_mps2_mean_ci95_low": 0.0,
                         "max_accel_cmd_avoidance_mps2_mean_ci95_high": 2 * accel,
                         "max_accel_cmd_avoidance_mps2_p95": 3 * accel})  # fmt: skip
    figs = make_sweep_figures(rows, "guidance.navigation_constant", marks={2.0: "N = 2"})
    assert set(figs) == {"sweep_events", "sweep_commands"}
    accel = next(ax for ax in figs["sweep_commands"].axes if ax.get_title().startswith("peak command in avoidance"))
    assert accel.get_yscale() == "log" and "zeros not drawn" in accel.get_title()
    lines = {ln.get_gid(): ln for ln in accel.lines if ln.get_gid()}
    assert list(lines["sweep:max_accel_cmd_avoidance_mps2:mean:pncag"].get_ydata()) == [300.0, 3.0, 1.0]
    assert "sweep:max_accel_cmd_avoidance_mps2:mean:none" not in lines  # zeros, not drawn on a log axis
    assert list(lines["sweep:max_accel_cmd_avoidance_mps2:tail:pncag"].get_ydata()) == [900.0, 9.0, 3.0]
    nmac = next(ax for ax in figs["sweep_events"].axes if ax.get_title().startswith("P(NMAC)"))
    assert nmac.get_yscale() == "linear"  # one positive value: no decades to span
    assert any(list(ln.get_xdata()) == [2.0, 2.0] for ln in nmac.lines)  # the mark


# the campaign's own separation figure, drawn with no flight to show, has an empty legend and says so
@pytest.mark.filterwarnings("ignore:No artists with labels found to put in legend")
def test_values_whose_flights_fail_are_rows_with_their_errors_and_the_sweep_goes_on(tmp_path, capsys):
    """JSBSim cannot trim the f16 at 25 or 30 m/s: every encounter is a rejected row, the sweep finishes."""
    text = SWEEP.replace('model = "point-mass"', 'model = "jsbsim"').replace("encounters = 20", "encounters = 2")
    text = text.replace("own_speed_mps = [60.0, 80.0]", "own_speed_mps = 60.0")
    (tmp_path / "j.toml").write_text(text)
    out = tmp_path / "s"
    args = ["sweep", str(tmp_path / "j.toml"), "--param", "encounters.own_speed_mps", "--values", "25,30"]
    assert main([*args, "--out", str(out), "--workers", "1", "--quiet"]) == 0
    rows = json.loads((out / "sweep.json").read_text())["rows"]
    assert [(r["value"], r["avoidance"], r["failed"], r["rejected"], r["flights"]) for r in rows] == [
        (25.0, "none", 0, 2, 0), (25.0, "pncag", 0, 2, 0), (30.0, "none", 0, 2, 0), (30.0, "pncag", 0, 2, 0)
    ]  # fmt: skip
    assert all(r["p_nmac"] is None and "max_accel_cmd_mps2_mean" not in r for r in rows)
    flights = read_rows(out / "encounters.own_speed_mps=25")
    assert len(flights) == 4 and all(f["rejected"] and "TrimError: " in f["error"] for f in flights)
    assert capsys.readouterr().out.count("encounters.own_speed_mps=30  pncag") == 1
