"""Campaigns: encounters flown unequipped and equipped, written as Parquet parts, resumed, summarized."""

import json
import math

import numpy as np
import pyarrow.parquet as pq
import pytest

from pncag_fdm.campaign import load_campaign, read_rows, run_campaign
from pncag_fdm.errors import ScenarioError

PARAMETRIC = """
origin_lat_deg = 40.0
origin_lon_deg = -75.0

[campaign]
name = "small"
encounters = 12
seed = 3
avoidance = ["none", "pncag"]
model = "point-mass"

[encounters]
source = "parametric"
hmd_m = [-300.0, 300.0]
vmd_m = [-50.0, 50.0]
t_cpa_s = [40.0, 60.0]
own_speed_mps = [60.0, 80.0]
intruder_speed_mps = [40.0, 60.0]
relative_heading_deg = [90.0, 270.0]
intruder_vertical_rate_mps = 0.0
own_altitude_m = 1500.0

[guidance]
law = "3d"
safety_radius_m = 1300.0
safety_half_height_m = 150.0
altitude_min_m = 300.0
altitude_max_m = 4000.0

[simulation]
dt_s = 0.025
"""


def _config(tmp_path, text=PARAMETRIC, name="c.toml"):
    p = tmp_path / name
    p.write_text(text)
    return load_campaign(p)


def _key(rows):
    return sorted(
        tuple((k, v) for k, v in sorted(r.items()) if not (isinstance(v, float) and math.isnan(v))) for r in rows
    )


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


def test_resume_flies_only_what_is_missing_and_workers_do_not_change_rows(tmp_path):
    cfg = _config(tmp_path)
    run_campaign(cfg, tmp_path / "a", progress=False, chunk=5)
    full = read_rows(tmp_path / "a")
    parts = sorted((tmp_path / "a" / "flights").glob("part-*.parquet"))
    kept = {p: p.stat().st_mtime_ns for p in parts[:2]}
    parts[2].unlink()  # as if killed before the last part was written
    run_campaign(cfg, tmp_path / "a", progress=False, chunk=5)
    assert all(p.stat().st_mtime_ns == t for p, t in kept.items())  # not flown again
    assert _key(read_rows(tmp_path / "a")) == _key(full)
    run_campaign(cfg, tmp_path / "b", workers=2, progress=False, chunk=5)
    assert _key(read_rows(tmp_path / "b")) == _key(full)


def test_a_folder_of_another_campaign_is_refused(tmp_path):
    from pncag_fdm.errors import PncagError

    run_campaign(_config(tmp_path), tmp_path / "out", progress=False)
    other = _config(tmp_path, PARAMETRIC.replace("seed = 3", "seed = 4"), "d.toml")
    with pytest.raises(PncagError, match="holds another campaign"):
        run_campaign(other, tmp_path / "out", progress=False)


@pytest.mark.parametrize(
    ("old", "new", "match"),
    [
        ("encounters = 12", "encounters = 0", "campaign.encounters"),
        ('avoidance = ["none", "pncag"]', 'avoidance = ["mvp"]', "campaign.avoidance"),
        ('model = "point-mass"', 'model = "x"', "campaign.model"),
        ('source = "parametric"', 'source = "csv"', "encounters.source"),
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
    assert "campaign small: 6 encounters, 0 failed" in out and "risk ratio" in out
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
