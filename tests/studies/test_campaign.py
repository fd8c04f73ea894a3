"""Campaigns: encounters flown unequipped and equipped, written as Parquet parts, resumed, summarized."""

import json
import math

import numpy as np
import pyarrow.parquet as pq
import pytest
from templates import PARAMETRIC, row_key

from pncag_fdm.core.errors import ScenarioError
from pncag_fdm.studies.campaign import load_campaign, read_rows, run_campaign


def _config(tmp_path, text=PARAMETRIC, name="c.toml"):
    p = tmp_path / name
    p.write_text(text)
    return load_campaign(p)


def test_a_small_campaign_its_rows_and_its_statistics(tmp_path):
    cfg = _config(tmp_path)
    stats = run_campaign(cfg, tmp_path / "out", progress=False, chunk=5)
    rows = read_rows(tmp_path / "out")
    assert len(rows) == 24 and {r["avoidance"] for r in rows} == {"none", "pncag"}
    assert all(r["error"] == "" for r in rows)
    table = pq.read_table(tmp_path / "out" / "flights")  # the parts read as one table
    assert table.num_rows == 24
    none = [r for r in rows if r["avoidance"] == "none"]
    eq = [r for r in rows if r["avoidance"] == "pncag"]
    assert sum(r["nmac"] for r in none) > 0 and sum(r["nmac"] for r in eq) == 0  # HMD 300 m, VMD 50 m: NMACs
    assert all(r["drawn_hmd_m"] == next(e for e in eq if e["encounter"] == r["encounter"])["drawn_hmd_m"] for r in none)
    saved = json.loads((tmp_path / "out" / "campaign.json").read_text())
    assert saved == stats and stats["encounters"] == 12 and stats["failed"] == 0
    p = stats["avoidance"]["pncag"]
    assert p["risk_ratio"] == 0.0 and p["induced_nmac"] == 0 and p["resolved_nmac"] == sum(r["nmac"] for r in none)
    assert stats["avoidance"]["none"]["p_nmac"] == pytest.approx(sum(r["nmac"] for r in none) / 12)
    figures = sorted(p.name for p in (tmp_path / "out" / "figures").glob("*.png"))
    assert figures == ["hmd_vmd.png", "manoeuvre.png", "risk_ratio.png", "separation.png"]
    # the manoeuvre sizes: the unequipped flights never avoid; the weighted mean is the rows' mean (weights 1)
    m = p["manoeuvre"]["max_accel_cmd_avoidance_mps2"]
    assert stats["avoidance"]["none"]["manoeuvre"]["max_accel_cmd_avoidance_mps2"]["max"] == 0.0
    assert m["n"] == 12 and m["mean"] == pytest.approx(np.mean([r["max_accel_cmd_avoidance_mps2"] for r in eq]))
    assert m["max"] == max(r["max_accel_cmd_avoidance_mps2"] for r in eq) > 0.0


def test_resume_flies_only_what_is_missing_and_workers_do_not_change_rows(tmp_path):
    cfg = _config(tmp_path)
    run_campaign(cfg, tmp_path / "a", progress=False, chunk=5)
    full = read_rows(tmp_path / "a")
    parts = sorted((tmp_path / "a" / "flights").glob("part-*.parquet"))
    kept = {p: p.stat().st_mtime_ns for p in parts[:2]}
    parts[2].unlink()  # as if killed before the last part was written
    run_campaign(cfg, tmp_path / "a", progress=False, chunk=5)
    assert all(p.stat().st_mtime_ns == t for p, t in kept.items())  # not flown again
    assert row_key(read_rows(tmp_path / "a")) == row_key(full)
    run_campaign(cfg, tmp_path / "b", workers=2, progress=False, chunk=5)
    assert row_key(read_rows(tmp_path / "b")) == row_key(full)
    # resumed with another chunk size: the missing encounters are found from the parts' rows, not their names
    parts = sorted((tmp_path / "b" / "flights").glob("part-*.parquet"))
    parts[1].unlink()  # encounters 5-9
    run_campaign(cfg, tmp_path / "b", progress=False, chunk=3)
    assert row_key(read_rows(tmp_path / "b")) == row_key(full)
    names = sorted(p.name for p in (tmp_path / "b" / "flights").glob("part-*.parquet"))
    assert names == [f"part-{i:09d}.parquet" for i in (0, 5, 8, 10)]


def test_a_folder_of_another_campaign_is_refused(tmp_path):
    from pncag_fdm.core.errors import PncagError

    run_campaign(_config(tmp_path), tmp_path / "out", progress=False)
    other = _config(tmp_path, PARAMETRIC.replace("seed = 3", "seed = 4"), "d.toml")
    with pytest.raises(PncagError, match="holds another campaign"):
        run_campaign(other, tmp_path / "out", progress=False)


def test_a_campaign_grows_when_only_its_count_does(tmp_path):
    from pncag_fdm.core.errors import PncagError

    small = _config(tmp_path, PARAMETRIC.replace("encounters = 12", "encounters = 6"), "small.toml")
    run_campaign(small, tmp_path / "out", progress=False, chunk=5)
    kept = {p: p.stat().st_mtime_ns for p in (tmp_path / "out" / "flights").glob("part-*.parquet")}
    told = []
    grown = _config(tmp_path, "# the same campaign, more encounters\n" + PARAMETRIC, "grown.toml")
    stats = run_campaign(grown, tmp_path / "out", progress=False, chunk=5, notice=told.append)
    assert told == [f"{tmp_path / 'out'}: the campaign grows from 6 to 12 encounters; its rows are kept"]
    assert all(p.stat().st_mtime_ns == t for p, t in kept.items())  # encounters 0-5 not flown again
    assert stats["encounters"] == 12 and (tmp_path / "out" / "campaign.toml").read_text() == grown.text
    run_campaign(_config(tmp_path), tmp_path / "whole", progress=False)
    assert row_key(read_rows(tmp_path / "out")) == row_key(read_rows(tmp_path / "whole"))
    # it cannot shrink, and a count with another change is another campaign
    with pytest.raises(PncagError, match=r"small.toml: key 'campaign.encounters': expected at least 12") as err:
        run_campaign(small, tmp_path / "out", progress=False)
    assert "\n" not in str(err.value)
    other = _config(tmp_path, PARAMETRIC.replace("seed = 3", "seed = 4").replace("= 12", "= 20"), "other.toml")
    with pytest.raises(PncagError, match="holds another campaign"):
        run_campaign(other, tmp_path / "out", progress=False)
    assert len(read_rows(tmp_path / "out")) == 24  # nothing lost or written by the refusals


@pytest.mark.parametrize(
    ("old", "new", "match"),
    [
        ("encounters = 12", "encounters = 0", "campaign.encounters"),
        ('avoidance = ["none", "pncag"]', 'avoidance = ["tcas"]', "campaign.avoidance"),
        ('model = "point-mass"', 'model = "x"', "campaign.model"),
        ('source = "parametric"', 'source = "table"', "encounters.source"),
        ('source = "parametric"', 'source = "csv"', "encounters.hmd_m.*unknown key"),
        ("hmd_m = [-300.0, 300.0]", "hmd_m = [300.0, -300.0]", "encounters.hmd_m"),
        ("safety_radius_m = 1300.0", "safety_radius_m = -1.0", "guidance.safety_radius_m"),
        ("[campaign]", "[campaign]\nbogus = 1", "campaign.bogus"),
    ],
)
def test_bad_campaign_files_are_one_line_errors(tmp_path, old, new, match):
    with pytest.raises(ScenarioError, match=match) as err:
        _config(tmp_path, PARAMETRIC.replace(old, new, 1))
    assert "\n" not in str(err.value) and "c.toml" in str(err.value)


def test_an_encounter_model_campaign(tmp_path):
    text = PARAMETRIC.split("[encounters]")[0] + '[encounters]\nsource = "mit-ll-uncor"\nown_speed_mps = 60.0\n'
    text += "own_altitude_m = 1000.0\n" + "[guidance]" + PARAMETRIC.split("[guidance]")[1]
    cfg = _config(tmp_path, text.replace("encounters = 12", "encounters = 4"))
    stats = run_campaign(cfg, tmp_path / "m", progress=False)
    rows = read_rows(tmp_path / "m")
    assert stats["encounters"] == 4 and len(rows) == 8
    assert all(r["weight"] > 0.0 and np.isfinite(r["intruder_initial_speed_mps"]) for r in rows)


def test_the_cli_runs_a_campaign_and_refuses_a_bad_one(tmp_path, capsys):
    from pncag_fdm.cli import main

    cfg = tmp_path / "c.toml"
    cfg.write_text(PARAMETRIC.replace("encounters = 12", "encounters = 6"))
    assert main(["campaign", str(cfg), "--out", str(tmp_path / "o"), "--workers", "1", "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "campaign small: 6 encounters, 0 with a failed flight, 0 rejected, 0 redrawn" in out and "risk ratio" in out
    bad = tmp_path / "b.toml"
    bad.write_text(PARAMETRIC.replace('model = "point-mass"', 'model = "x"'))
    assert main(["campaign", str(bad), "--out", str(tmp_path / "p")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "campaign.model" in err and not (tmp_path / "p").exists()


def test_the_default_cylinder_is_sized_above_do365_well_clear(tmp_path):
    """Without a [guidance] table: the 3D law, R_p and R_h 10 % above DO-365's 4000 ft and 450 ft."""
    text = PARAMETRIC.split("[guidance]")[0] + "[simulation]\ndt_s = 0.025\n"
    cfg = _config(tmp_path, text)
    g = cfg.template["guidance"]
    assert g["law"] == "3d"
    assert g["safety_radius_m"] == pytest.approx(1.1 * 4000 * 0.3048) and g["safety_half_height_m"] == pytest.approx(
        1.1 * 450 * 0.3048
    )
    assert _config(tmp_path, PARAMETRIC).template["guidance"]["safety_radius_m"] == 1300.0  # the file's own


CSV_ROWS = """# two encounters made elsewhere: a head-on one and a crossing one, the second with a weight
own_x_m,own_y_m,own_z_m,own_speed_mps,own_heading_deg,intruder_x_m,intruder_y_m,intruder_z_m,intruder_speed_mps,intruder_heading_deg,weight,duration_s
0,0,1500,70,0,200,7000,1500,50,180,1.0,90
0,0,1500,70,0,-4000,4000,1520,60,90,2.5,90
"""


def _csv_campaign(tmp_path, rows=CSV_ROWS, encounters=2):
    (tmp_path / "enc.csv").write_text(rows)
    text = PARAMETRIC.split("[encounters]")[0].replace("encounters = 12", f"encounters = {encounters}")
    text += '[encounters]\nsource = "csv"\nfile = "enc.csv"\n[guidance]' + PARAMETRIC.split("[guidance]")[1]
    return _config(tmp_path, text)


def test_a_csv_encounter_campaign_flies_the_rows_with_their_weights(tmp_path):
    cfg = _csv_campaign(tmp_path)
    stats = run_campaign(cfg, tmp_path / "o", progress=False)
    rows = read_rows(tmp_path / "o")
    assert stats["encounters"] == 2 and stats["failed"] == 0 and len(rows) == 4
    by = {(r["encounter"], r["avoidance"]): r for r in rows}
    assert by[(1, "none")]["weight"] == 2.5 and by[(0, "pncag")]["weight"] == 1.0
    assert by[(0, "none")]["drawn_intruder_x_m"] == 200.0 and by[(0, "none")]["flight_time_s"] == pytest.approx(90.0)
    # the head-on row passes 200 m apart unequipped; the 3D law keeps out of its cylinder (the random sweeps'
    # worst point-mass figure is 0.99999, so 0.999 is a margin, not a fit)
    assert by[(0, "none")]["hmd_m"] < 250.0 and by[(0, "pncag")]["min_normalized_separation"] > 0.999


@pytest.mark.parametrize(
    ("rows", "match"),
    [
        (CSV_ROWS.replace("own_speed_mps,", "speed,"), "missing column 'own_speed_mps'"),
        (CSV_ROWS.replace("0,0,1500,70,0,200", "0,0,1500,seventy,0,200"), "line 3: column 'own_speed_mps'"),
        (CSV_ROWS.replace(",1.0,90\n", ",1.0\n"), "line 3: expected 12 values"),
        (CSV_ROWS.replace(",2.5,90", ",-1,90"), "column 'weight'"),
    ],
)
def test_bad_csv_encounters_are_one_line_errors_naming_file_line_and_column(tmp_path, rows, match):
    with pytest.raises(ScenarioError, match=match) as err:
        _csv_campaign(tmp_path, rows)
    assert "\n" not in str(err.value) and "enc.csv" in str(err.value)


def test_a_campaign_asking_more_encounters_than_the_csv_has_is_refused(tmp_path):
    with pytest.raises(ScenarioError, match="campaign.encounters.*at most the 2 rows"):
        _csv_campaign(tmp_path, encounters=3)


def test_trajectories_are_kept_and_thinned_on_request(tmp_path):
    cfg = _csv_campaign(tmp_path)
    run_campaign(cfg, tmp_path / "o", progress=False, save_trajectories=True, every_s=1.0)
    files = sorted((tmp_path / "o" / "trajectories").glob("*.csv"))
    assert [f.name for f in files] == [f"{i:09d}-{a}.csv" for i in (0, 1) for a in ("none", "pncag")]
    t = np.loadtxt(files[0], delimiter=",", skiprows=1)[:, 0]
    assert t[0] == 0.0 and np.allclose(np.diff(t)[:-1], 1.0) and t[-1] == pytest.approx(90.0)
    assert {r["engine"] for r in read_rows(tmp_path / "o")} == {"scalar"}


def test_a_killed_campaign_resumes_without_losing_or_repeating_a_flight(tmp_path):
    """A real campaign process killed with SIGKILL once parts are written; the same command finishes it."""
    import os
    import signal
    import subprocess
    import sys
    import time

    cfg_path = tmp_path / "c.toml"
    cfg_path.write_text(PARAMETRIC.replace("encounters = 12", "encounters = 40"))
    out = tmp_path / "o"
    cmd = [sys.executable, "-m", "pncag_fdm", "campaign", str(cfg_path), "--out", str(out), "--workers", "2"]
    cmd += ["--quiet"]
    import pncag_fdm.studies.campaign as campaign

    assert campaign.CHUNK == 50  # 40 encounters would be one part: use the chunk the test can kill between
    env = {**os.environ, "PNCAG_CAMPAIGN_CHUNK": "4"}
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 300
    while len(list((out / "flights").glob("part-*.parquet"))) < 2 and time.monotonic() < deadline:
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    before = {p.name: p.stat().st_mtime_ns for p in (out / "flights").glob("part-*.parquet")}
    assert 2 <= len(before) < 10, "killed too late to test a resume"
    time.sleep(1.0)  # the workers notice their parent is gone and stop
    after_kill = {p.name: p.stat().st_mtime_ns for p in (out / "flights").glob("part-*.parquet")}
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    parts = {p.name: p.stat().st_mtime_ns for p in (out / "flights").glob("part-*.parquet")}
    assert len(parts) == 10 and all(parts[n] == t for n, t in after_kill.items())  # what was written stays
    rows = read_rows(out)
    assert sorted((r["encounter"], r["avoidance"]) for r in rows) == sorted(
        (i, a) for i in range(40) for a in ("none", "pncag")
    )  # nothing lost, nothing twice
    full = tmp_path / "full"
    run_campaign(load_campaign(cfg_path), full, progress=False, chunk=4)
    assert row_key(rows) == row_key(read_rows(full))


def _jsbsim_campaign(encounters: int) -> str:
    """The parametric template on JSBSim: the f16 at 150 m/s and 4000 m, 100 m/s intruders 20 s away."""
    text = PARAMETRIC.replace('model = "point-mass"', 'model = "jsbsim"')
    text = text.replace("encounters = 12", f"encounters = {encounters}")
    text = text.replace("own_speed_mps = [60.0, 80.0]", "own_speed_mps = 150.0").replace(
        "own_altitude_m = 1500.0", "own_altitude_m = 4000.0"
    )
    text = text.replace("t_cpa_s = [40.0, 60.0]", "t_cpa_s = 20.0").replace(
        "intruder_speed_mps = [40.0, 60.0]", "intruder_speed_mps = 100.0"
    )
    return text.replace("altitude_max_m = 4000.0", "altitude_max_m = 8000.0")


@pytest.mark.slow
def test_jsbsim_rows_do_not_depend_on_the_number_of_workers(tmp_path):
    """One JSBSim FDM per worker, warmed up: the same rows on one worker and on two (events to the bit)."""
    cfg = _config(tmp_path, _jsbsim_campaign(4))
    run_campaign(cfg, tmp_path / "one", workers=1, progress=False, chunk=1)
    run_campaign(cfg, tmp_path / "two", workers=2, progress=False, chunk=1)
    one = {(r["encounter"], r["avoidance"]): r for r in read_rows(tmp_path / "one")}
    two = {(r["encounter"], r["avoidance"]): r for r in read_rows(tmp_path / "two")}
    assert all(r["error"] == "" for r in one.values()) and len(one) == 8 and set(one) == set(two)
    for k, r in one.items():
        for c, a in r.items():
            b = two[k][c]
            if isinstance(a, float) and not isinstance(a, bool):
                # a reused FDM remembers its earlier flights in the last bits: positions move by at most a few
                # micrometres (measured 2e-9 to 6e-6 m), which no figure of a row is meant to resolve
                assert math.isclose(a, b, rel_tol=1e-6, abs_tol=1e-5) or (math.isnan(a) and math.isnan(b)), (k, c)
            else:
                assert a == b, (k, c, a, b)


@pytest.mark.slow
def test_jsbsim_flights_with_the_update_compiled_are_the_scalar_flights(tmp_path):
    """A JSBSim campaign on radar flies the law's update compiled (engine compiled-update) unless
    ``campaign.compiled`` is false (engine scalar): the same flights, every figure of every row to the bit."""
    text = _jsbsim_campaign(2).replace('avoidance = ["none", "pncag"]', 'avoidance = ["none", "pncag", "mvp"]')
    text = text.replace("[campaign]", '[campaign]\nsensor = "radar"')
    fast = _config(tmp_path, text)
    slow = _config(tmp_path, text.replace("[campaign]", "[campaign]\ncompiled = false"), name="slow.toml")
    run_campaign(fast, tmp_path / "fast", workers=1, progress=False, figures=False)
    run_campaign(slow, tmp_path / "slow", workers=1, progress=False, figures=False)
    a = {(r["encounter"], r["avoidance"]): r for r in read_rows(tmp_path / "fast")}
    b = {(r["encounter"], r["avoidance"]): r for r in read_rows(tmp_path / "slow")}
    assert set(a) == set(b) and len(a) == 6 and all(r["error"] == "" for r in a.values())
    assert {r["engine"] for r in a.values()} == {"compiled-update"} and {r["engine"] for r in b.values()} == {"scalar"}
    assert any(r["time_in_avoidance_s"] > 0.0 for r in a.values())

    def same(x, y) -> bool:
        return x == y or (isinstance(x, float) and isinstance(y, float) and math.isnan(x) and math.isnan(y))

    for k, r in a.items():
        assert r.keys() == b[k].keys()
        assert [c for c in r if c != "engine" and not same(r[c], b[k][c])] == [], k


def test_one_encounter_of_a_campaign_folder_flies_again_alone(tmp_path, capsys):
    """`pncag run DIR --encounter I` flies the row's flight again on the scalar path: the same figures (the
    campaign's row is the compiled path's, whose sums of sample weights are sequential where NumPy's are
    pairwise: 1e-9 relative, the compiled path's standard; the distances to the bit)."""
    from pncag_fdm.cli import main

    text = PARAMETRIC.replace("encounters = 12", "encounters = 4").replace('model = "point-mass"', "")
    text = text.replace("[campaign]", '[campaign]\nmodel = "point-mass"\nsensor = "radar"')
    cfg_path = tmp_path / "c.toml"
    cfg_path.write_text(text)
    run_campaign(load_campaign(cfg_path), tmp_path / "o", progress=False, figures=False)
    row = next(r for r in read_rows(tmp_path / "o") if r["encounter"] == 2 and r["avoidance"] == "pncag")
    assert main(["run", str(tmp_path / "o"), "--encounter", "2", "--avoidance", "pncag", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["spawn_key"] == [2] and summary["information"] == "radar" and summary["model"] == "point-mass"
    for k in ("min_range_m", "hmd_m", "vmd_m", "time_in_avoidance_s", "int0_time_to_cpa_at_first_avoidance_s"):
        v = summary[k] if k in summary else summary["intruders"][0][k.removeprefix("int0_")]
        assert v == row[k] if k.endswith("_m") else v == pytest.approx(row[k], rel=1e-9, abs=1e-9), k
    assert row["engine"] == "compiled"
    assert main(["run", str(tmp_path / "o"), "--encounter", "9"]) == 2
    assert "--encounter 9: expected 0 to 3" in capsys.readouterr().err


def test_an_ownship_that_cannot_be_trimmed_is_a_rejected_row_and_the_campaign_goes_on(tmp_path):
    """JSBSim cannot trim the f16 at 25 m/s: no draw can start, every row says so; the statistics count them."""
    text = PARAMETRIC.replace('model = "point-mass"', 'model = "jsbsim"').replace("encounters = 12", "encounters = 3")
    text = text.replace("own_speed_mps = [60.0, 80.0]", "own_speed_mps = 25.0")
    stats = run_campaign(_config(tmp_path, text), tmp_path / "o", progress=False, figures=False)
    rows = read_rows(tmp_path / "o")
    assert len(rows) == 6 and all(r["rejected"] and r["draw"] == 9 for r in rows)
    assert all(r["error"].startswith("unstartable (10 draws): TrimError: ") and "f16" in r["error"] for r in rows)
    assert all(math.isnan(r["min_range_m"]) and r["nmac"] is None for r in rows)  # no flight, no figure
    assert stats["encounters"] == 3 and stats["rejected"] == 3 and stats["failed"] == 0 and stats["paired"] == 0
    assert stats["draws"] == {"redrawn": 0, "refused": 30, "rejected": 3} and stats["avoidance"] == {}


def test_three_laws_side_by_side_on_the_same_encounters(tmp_path):
    """pncag, mvp and none on the same encounters: each law its rows, its ratios against none, its manoeuvres."""
    text = PARAMETRIC.replace('avoidance = ["none", "pncag"]', 'avoidance = ["none", "pncag", "mvp"]')
    text = text.replace("encounters = 12", "encounters = 6")
    stats = run_campaign(_config(tmp_path, text), tmp_path / "out", progress=False, figures=False)
    rows = read_rows(tmp_path / "out")
    assert sorted((r["encounter"], r["avoidance"]) for r in rows) == sorted(
        (i, a) for i in range(6) for a in ("none", "pncag", "mvp")
    )
    mvp = [r for r in rows if r["avoidance"] == "mvp"]
    assert all(r["engine"] == "compiled" for r in mvp) and all(r["error"] == "" for r in mvp)
    assert sum(r["nmac"] for r in mvp) == 0 < sum(r["nmac"] for r in rows if r["avoidance"] == "none")
    for law in ("pncag", "mvp"):
        e = stats["avoidance"][law]
        assert e["risk_ratio"] == 0.0 and set(e["manoeuvre"]) >= {"max_lateral_deviation_m", "goal_delay_s"}
    # MVP's 3D default resolves in either plane (directions = auto: both); it does manoeuvre
    assert stats["avoidance"]["mvp"]["manoeuvre"]["time_in_avoidance_s"]["max"] > 0.0
    # the side-by-side table: a row per law in the order flown, the ratios only against none
    table = (tmp_path / "out" / "campaign.md").read_text().splitlines()
    assert [r.split(" | ")[0] for r in table[2:5]] == ["| none", "| pncag", "| mvp"]
    assert table[2].split(" | ")[3] == "-" and table[4].split(" | ")[3].startswith("0 [0, ")


@pytest.mark.slow
def test_the_well_clear_region_keeps_do365_well_clear_where_the_paper_region_loses_it(tmp_path):
    """1,000 MIT LL encounters (docs/campaign/mitll-2d-wellclear.toml's first 1,000, seed 2026) flown with the
    paper's region and with the well-clear region, on the compiled path. Over 10,000 of them the LoWC ratio is
    0.23 [0.18, 0.29] with the paper's region and 0.05 [0.03, 0.08] with the well-clear one (README, "Results:
    the well-clear region"). Here the region must lose well clear in fewer encounters, induce no more losses,
    and keep its ratio under 0.15: at 1,000 encounters the ratio's interval is about twice as wide as at
    10,000, and 0.15 is the 10,000-encounter upper bound, 0.08, widened by that factor. Every command stays
    within its 20 m/s^2 bound."""
    from pathlib import Path

    text = (Path(__file__).parents[2] / "docs" / "campaign" / "mitll-2d-wellclear.toml").read_text()
    text = text.replace("encounters = 10000", "encounters = 1000")
    stats = {}
    for region in ("paper", "do365"):
        cfg = _config(tmp_path, text.replace('region = "do365"', f'region = "{region}"'), f"{region}.toml")
        stats[region] = run_campaign(cfg, tmp_path / region, progress=False)["avoidance"]["pncag"]
        rows = [r for r in read_rows(tmp_path / region) if r["avoidance"] == "pncag"]
        assert all(r["engine"] == "compiled" for r in rows) and max(r["max_accel_cmd_mps2"] for r in rows) <= 20.0 * (
            1.0 + 1e-9
        )
    paper, wc = stats["paper"], stats["do365"]
    assert wc["induced_lowc"] <= paper["induced_lowc"]
    assert wc["lowc_ratio"] < paper["lowc_ratio"] and wc["lowc_ratio"] <= 0.15


@pytest.mark.slow
def test_the_uncertainty_aware_law_on_radar_resolves_more_and_induces_fewer_losses(tmp_path):
    """150 MIT LL encounters on radar tracks (docs/campaign/mitll-2d-wellclear-radar.toml's first 150, seed
    2026), the 2D law with the well-clear region, flown with the uncertainty-aware logic and without it
    (``uncertainty.mode = "off"``, the paper's law on the tracks). Measured on these 150: the law flying the
    tracks as truth induces 4 losses of well clear and resolves 73 of 90 (ratio 0.50); the aware law induces
    none and resolves 87 (ratio 0.009; over 1,000 encounters 0.51 and 0.019, README "Results: the
    well-clear region on radar and ADS-B tracks"). Here the aware law must induce fewer losses, resolve
    more, keep its ratio under 0.3 (the issue's target on radar) and its avoidance commands within the
    tracked bound, g sqrt(3)."""
    from pathlib import Path

    from pncag_fdm.guidance.uncertainty import DEFAULT_MAX_ACCEL_MPS2

    text = (Path(__file__).parents[2] / "docs" / "campaign" / "mitll-2d-wellclear-radar.toml").read_text()
    text = text.replace("encounters = 1000", "encounters = 150").replace(
        'avoidance = ["none", "pncag", "mvp"]', 'avoidance = ["none", "pncag"]'
    )
    stats = {}
    for mode in ("aware", "off"):
        cfg = _config(tmp_path, text.replace('mode = "aware"', f'mode = "{mode}"'), f"{mode}.toml")
        stats[mode] = run_campaign(cfg, tmp_path / mode, progress=False)["avoidance"]["pncag"]
        if mode == "aware":
            rows = [r for r in read_rows(tmp_path / mode) if r["avoidance"] == "pncag"]
            assert max(r["max_accel_cmd_avoidance_mps2"] for r in rows) <= DEFAULT_MAX_ACCEL_MPS2 * (1.0 + 1e-9)
    aware, off = stats["aware"], stats["off"]
    assert aware["induced_lowc"] < off["induced_lowc"] and aware["resolved_lowc"] > off["resolved_lowc"]
    assert aware["lowc_ratio"] <= 0.3


@pytest.mark.slow
def test_the_3d_well_clear_region_keeps_well_clear_where_the_paper_cylinder_loses_it(tmp_path):
    """docs/campaign/mitll-3d-wellclear.toml's 2,000 MIT LL encounters (seed 2026, perfect information, the
    compiled path), the 3D law with the swept well-clear region (the campaign defaults, margin 0.2) and with
    the paper's region (the 1341 m, 151 m cylinder, reached at its front edge). Measured: the paper's region
    0.827 (17 induced, 244 resolved), the swept one 0.0503 (0 / 1,153) (README, "Results: the well-clear
    region in 3D"). The swept region must lose well clear in fewer encounters, induce no more, and keep its
    ratio under the issue's 0.1."""
    from pathlib import Path

    text = (Path(__file__).parents[2] / "docs" / "campaign" / "mitll-3d-wellclear.toml").read_text()
    text = text.replace('avoidance = ["none", "pncag", "mvp"]', 'avoidance = ["none", "pncag"]')
    stats = {}
    for region in ("paper", "do365"):
        cfg = _config(tmp_path, text.replace("[guidance]\n", f'[guidance]\nregion = "{region}"\n'), f"{region}.toml")
        stats[region] = run_campaign(cfg, tmp_path / region, progress=False, figures=False)["avoidance"]["pncag"]
    paper, wc = stats["paper"], stats["do365"]
    assert wc["induced_lowc"] <= paper["induced_lowc"] and wc["resolved_lowc"] > paper["resolved_lowc"]
    assert wc["lowc_ratio"] < paper["lowc_ratio"] and wc["lowc_ratio"] <= 0.1


@pytest.mark.slow
def test_the_f3442_region_keeps_f3442_well_clear_better_than_mvp(tmp_path):
    """The first 1,000 encounters of docs/campaign/mitll-3d-f3442.toml (the 3D law protecting F3442's well
    clear, MVP in the same cylinder, seed 2026, compiled). Measured: PNCAG's F3442 LoWC ratio 0 (0 induced,
    437 resolved), MVP's 0.078 (7 induced, 432 resolved); over 10,000, 0.0007 and 0.118 (README, "Results:
    F3442's well clear"). PNCAG must keep the issue's 0.1, stay below MVP and induce no loss."""
    from pathlib import Path

    text = (Path(__file__).parents[2] / "docs" / "campaign" / "mitll-3d-f3442.toml").read_text()
    cfg = _config(tmp_path, text.replace("encounters = 10000", "encounters = 1000"), "f.toml")
    stats = run_campaign(cfg, tmp_path / "o", progress=False, figures=False)["avoidance"]
    pncag, mvp = stats["pncag"], stats["mvp"]
    assert pncag["lowc_f3442_ratio"] <= 0.1 and pncag["lowc_f3442_ratio"] < mvp["lowc_f3442_ratio"]
    assert pncag["induced_lowc_f3442"] == 0 and pncag["resolved_lowc_f3442"] > 400


def test_a_campaign_under_way_is_reported_without_flying(tmp_path, capsys):
    """pncag campaign --report: the table of the encounters a folder holds so far (here the first 6 of 12, as
    if the run were stopped there), the same figures as the whole campaign's rows restricted to them; nothing
    flown, and the one-line refusals."""
    from pncag_fdm.cli import main
    from pncag_fdm.studies.campaign import summarize_campaign

    cfg = _config(tmp_path)
    run_campaign(cfg, tmp_path / "whole", progress=False, chunk=6)
    out = tmp_path / "part"
    run_campaign(cfg, out, progress=False, chunk=6)
    parts = sorted((out / "flights").glob("part-*.parquet"))
    parts[1].unlink()  # encounters 6-11 not flown yet
    before = sorted(p.name for p in (out / "flights").glob("*"))
    assert main(["campaign", str(cfg.path), "--out", str(out), "--report"]) == 0
    printed = capsys.readouterr().out
    assert "campaign small: 6 of 12 encounters flown so far" in printed and "risk ratio" in printed
    assert sorted(p.name for p in (out / "flights").glob("*")) == before  # nothing flown
    stats = json.loads((out / "campaign.json").read_text())
    assert stats == summarize_campaign(tmp_path / "whole", encounters=set(range(6)))
    assert (out / "figures" / "hmd_vmd.png").exists()
    assert main(["campaign", str(cfg.path), "--out", str(out), "--report", "--workers", "2"]) == 2
    assert "--report flies nothing: not with --workers" in capsys.readouterr().err
    assert main(["campaign", str(cfg.path), "--out", str(tmp_path / "none"), "--report"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "nothing flown to report" in err and not (tmp_path / "none").exists()
