"""A campaign that one flight cannot kill: one row schema, draws that cannot start, faults injected on purpose.

Every fault below is injected deliberately (a hook before each flight, :mod:`faults`; a model whose state
turns non-finite; a part write that fails; a part file damaged between runs). In each case the campaign
finishes, or stops with one line saying why, loses no finished flight and repeats none: its rows are
compared with those of the same campaign flown without the fault.
"""

import errno
import json
import math

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from faults import KillAlways, KillOnce, RaiseShare
from templates import PARAMETRIC, row_key

from pncag_fdm.core.errors import PncagError
from pncag_fdm.outputs.parts import PartError
from pncag_fdm.studies.campaign import fly_encounter, load_campaign, read_rows, run_campaign

#: 12 encounters in chunks of 3: four parts
CHUNK = 3


def _cfg(tmp_path, text=PARAMETRIC, name="c.toml"):
    p = tmp_path / name
    p.write_text(text)
    return load_campaign(p)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The PARAMETRIC campaign flown without a fault: its file and its rows by (encounter, law)."""
    folder = tmp_path_factory.mktemp("ref")
    cfg = _cfg(folder)
    run_campaign(cfg, folder / "out", progress=False, chunk=CHUNK, figures=False)
    return folder / "c.toml", {(r["encounter"], r["avoidance"]): r for r in read_rows(folder / "out")}


def _same(a: dict, b: dict) -> bool:
    return row_key([a]) == row_key([b])


def _close(a: dict, b: dict) -> bool:
    """The same row to 1e-9 relative in every float (the compiled path's rule against the scalar one)."""
    if set(a) != set(b):
        return False
    for k, x in a.items():
        y = b[k]
        if isinstance(x, float) and isinstance(y, float):
            if not (x == y or (math.isnan(x) and math.isnan(y)) or abs(x - y) <= 1e-9 * max(1.0, abs(x))):
                return False
        elif x != y:
            return False
    return True


def _no_temporary_files(out):
    return [p for p in out.rglob("*") if p.name.startswith(".") and p.name.endswith(".tmp")] == []


# --- one row schema ---------------------------------------------------------------------------------------


def test_parts_mixing_every_kind_of_row_read_as_one_table(tmp_path):
    """Flown (compiled and scalar), failed, redrawn and rejected rows in one part, and parts of one kind each.

    Before the schema, a part that mixed an error row with flown rows held NaN in boolean columns and
    pyarrow refused it ("Could not convert nan with type float: tried to convert to boolean").
    """
    from pncag_fdm.outputs.parts import write_part

    three = PARAMETRIC.replace('avoidance = ["none", "pncag"]', 'avoidance = ["none", "pncag", "mvp"]')
    cfg = _cfg(tmp_path, three)
    schema = cfg.schema
    # every law flies compiled on truth: the equipped flight of the same encounter flown on the scalar path
    scalar = {
        r["avoidance"]: r
        for r in fly_encounter(_cfg(tmp_path, three.replace("[campaign]", "[campaign]\ncompiled = false"), "s.toml"), 0)
    }
    flown = [scalar["pncag"] if r["avoidance"] == "pncag" else r for r in fly_encounter(cfg, 0)]
    assert {r["engine"] for r in flown} == {"compiled", "scalar"}
    failed = fly_encounter(cfg, 1, hook=RaiseShare(1.0))
    assert all(r["error"].startswith("InjectedFault: ") for r in failed)
    rejected = [{**r, "encounter": 2, "rejected": True, "error": "unstartable: test"} for r in failed]
    rejected = [{k: v for k, v in r.items() if k in ("encounter", "avoidance", "model", "seed", "rejected", "error")}
                for r in rejected]  # fmt: skip
    draw_error = [{"encounter": 3, "avoidance": a, "error": "ValueError: a draw that failed"} for a in cfg.avoidance]
    parts = tmp_path / "flights"
    parts.mkdir()
    write_part(parts, 0, flown + failed + rejected + draw_error, schema)
    write_part(parts, 4, [{**r, "encounter": 4} for r in draw_error], schema)
    write_part(parts, 5, [{**r, "encounter": 5} for r in flown], schema)
    table = pq.read_table(parts)  # the folder as one dataset: one schema
    assert table.num_rows == 18 and table.schema == schema.arrow()
    assert table.schema.field("nmac").type == pa.bool_() and table.schema.field("mode_switches").type == pa.int64()
    rows = {(r["encounter"], r["avoidance"]): r for r in table.to_pylist()}
    assert rows[(0, "pncag")]["engine"] == "scalar" and rows[(0, "none")]["nmac"] in (True, False)
    assert rows[(1, "none")]["nmac"] is None and math.isnan(rows[(1, "none")]["min_range_m"])  # missing values
    assert (
        rows[(2, "mvp")]["rejected"] is True and rows[(2, "mvp")]["engine"] == "" and rows[(3, "none")]["draw"] is None
    )
    assert rows[(0, "none")]["rejected"] is False and rows[(0, "none")]["draw"] == 0


def test_every_column_a_flight_writes_is_declared_with_its_kind(tmp_path):
    """2D and 3D law, every law, every sensor, the three encounter sources: no key outside the schema."""
    from pncag_fdm.evaluation.rows import RowSchema

    kinds = {"bool": (bool,), "int": (int,), "float": (float,), "str": (str,)}
    base = PARAMETRIC.replace("encounters = 12", "encounters = 2")
    base = base.replace('avoidance = ["none", "pncag"]', 'avoidance = ["none", "pncag", "mvp"]')
    texts = []
    for law in ("2d", "3d"):
        for sensor in ("truth", "radar", "adsb", "radar+adsb"):
            t = base.replace('law = "3d"', f'law = "{law}"')
            texts.append(t.replace('model = "point-mass"', f'model = "point-mass"\nsensor = "{sensor}"'))
    mitll = (
        '[campaign]\nname = "m"\nencounters = 2\nseed = 1\navoidance = ["none", "pncag"]\n'
        '[encounters]\nsource = "mit-ll-uncor"\nt_cpa_s = 60.0\nduration_s = 80.0\n[simulation]\ndt_s = 0.05\n'
    )
    texts.append(mitll)
    # the scalar path's rows too (every sensor is compiled now): the same files with campaign.compiled off
    texts += [t.replace('model = "point-mass"', 'model = "point-mass"\ncompiled = false') for t in texts[2:4]]
    engines = set()
    for n, text in enumerate(texts):
        cfg = _cfg(tmp_path, text, f"c{n}.toml")
        schema: RowSchema = cfg.schema
        for r in fly_encounter(cfg, 1):
            assert r["error"] == "", r["error"]
            assert set(r) <= set(schema.names), sorted(set(r) - set(schema.names))
            for k, v in r.items():
                assert v is None or isinstance(v, kinds[schema.by_name[k].kind]), (k, v)
            engines.add(r["engine"])
            schema.table([r])
    assert engines == {"compiled", "scalar"}


def test_an_undeclared_column_is_an_error_not_a_dropped_figure():
    from pncag_fdm.evaluation.rows import campaign_columns

    schema = campaign_columns("parametric")
    with pytest.raises(ValueError, match="not declared in pncag_fdm.evaluation.rows: new_figure"):
        schema.complete({"encounter": 0, "new_figure": 1.0})
    with pytest.raises(ValueError, match="column nmac: expected true or false"):
        schema.complete({"encounter": 0, "nmac": "yes"})


# --- draws that cannot start -------------------------------------------------------------------------------

#: the issue's campaign: a 3D parametric campaign whose encounter 472 draws a slow overtake that starts
#: inside the safety region (REFERENCE: the campaign default cylinder, 1341 m and 151 m)
ISSUE = """
[campaign]
name = "i20"
encounters = 4000
seed = 90210
avoidance = ["none", "pncag"]
model = "point-mass"
sensor = "truth"

[encounters]
source = "parametric"
hmd_m = [0.0, 1500.0]
vmd_m = [-300.0, 300.0]
t_cpa_s = [60.0, 120.0]
own_speed_mps = [90.0, 110.0]
intruder_speed_mps = [40.0, 160.0]
relative_heading_deg = [0.0, 360.0]
intruder_vertical_rate_mps = 0.0
own_altitude_m = 3000.0
"""


def test_the_draw_that_killed_a_campaign_is_drawn_again_from_its_own_stream(tmp_path):
    cfg = _cfg(tmp_path, ISSUE)
    rows = fly_encounter(cfg, 472)
    assert [r["draw"] for r in rows] == [1, 1] and all(r["error"] == "" and not r["rejected"] for r in rows)
    assert all(r["spawn_key"] == "472;1" for r in rows)  # the redraw's own stream: SeedSequence(seed, (472, 1))
    assert rows[0]["min_normalized_separation"] > 1.0  # a flight that started outside the region
    rejected = fly_encounter(
        _cfg(tmp_path, ISSUE.replace('sensor = "truth"', 'sensor = "truth"\nunstartable = "reject"')), 472
    )
    assert all(r["rejected"] and r["draw"] == 0 and "safety region" in r["error"] for r in rejected)
    # a rejected row carries its first draw: hmd_m is the first number drawn (encounters.parametric's order)
    first = np.random.default_rng(np.random.SeedSequence(90210, spawn_key=(472,))).uniform(0.0, 1500.0)
    assert rejected[0]["drawn_hmd_m"] == first != rows[0]["drawn_hmd_m"]
    assert fly_encounter(cfg, 471)[0]["draw"] == 0  # its neighbour starts at its first draw: rows as before


#: slow overtakes, of whose first draws a third start inside the 2D law's circle (4 of the 12)
OVERTAKES = PARAMETRIC.replace("relative_heading_deg = [90.0, 270.0]", "relative_heading_deg = [-20.0, 20.0]")
OVERTAKES = OVERTAKES.replace("intruder_speed_mps = [40.0, 60.0]", "intruder_speed_mps = [20.0, 60.0]")
OVERTAKES = OVERTAKES.replace("t_cpa_s = [40.0, 60.0]", "t_cpa_s = [40.0, 80.0]").replace('law = "3d"', 'law = "2d"')


@pytest.mark.parametrize("policy", ["redraw", "reject"])
def test_draws_that_cannot_start_are_counted_and_left_out_as_the_policy_says(tmp_path, policy):
    text = OVERTAKES.replace("[campaign]", f'[campaign]\nunstartable = "{policy}"')
    stats = run_campaign(_cfg(tmp_path, text), tmp_path / "o", progress=False, chunk=CHUNK, figures=False)
    rows = read_rows(tmp_path / "o")
    per = {r["encounter"]: r for r in rows if r["avoidance"] == "none"}
    assert len(rows) == 24 and set(per) == set(range(12))
    redrawn = [i for i, r in per.items() if r["draw"] and not r["rejected"]]
    rejected = [i for i, r in per.items() if r["rejected"]]
    saved = json.loads((tmp_path / "o" / "campaign.json").read_text())
    assert saved["draws"] == stats["draws"] and stats["rejected"] == len(rejected)
    if policy == "redraw":
        assert (
            len(redrawn) == 4 and not rejected and stats["paired"] == 12 and stats["draws"]["redrawn"] == len(redrawn)
        )
        assert stats["draws"]["refused"] == sum(per[i]["draw"] for i in redrawn)
        assert "drawn again" in (tmp_path / "o" / "campaign.md").read_text()
    else:
        assert len(rejected) == 4 and not redrawn and stats["paired"] == 12 - len(rejected)
        assert stats["avoidance"]["none"]["flights"] == 12 - len(rejected)
        assert "rejected (no draw could start) are left out" in (tmp_path / "o" / "campaign.md").read_text()
        assert all(per[i]["error"].startswith("unstartable: ") and "safety region" in per[i]["error"] for i in rejected)


def test_the_draw_census_counts_what_the_campaign_redraws_without_flying(tmp_path):
    import subprocess
    import sys
    from pathlib import Path

    (tmp_path / "o.toml").write_text(OVERTAKES)
    script = Path(__file__).resolve().parents[2] / "scripts" / "campaign_draws.py"
    out = subprocess.run(
        [sys.executable, str(script), str(tmp_path / "o.toml"), "--quiet", "--json", str(tmp_path / "c.json")],
        capture_output=True, text=True, check=True,
    ).stdout  # fmt: skip
    census = json.loads((tmp_path / "c.json").read_text())
    flown = [fly_encounter(_cfg(tmp_path, OVERTAKES), i)[0]["draw"] for i in range(12)]
    assert census["redrawn"] == sum(1 for k in flown if k > 0) == 4 and census["rejected"] == 0
    assert census["by_draw"] == {str(k): flown.count(k) for k in sorted(set(flown))}
    assert "redrawn: 4 (33.3333%)" in out
    bad = subprocess.run([sys.executable, str(script), str(tmp_path / "missing.toml")], capture_output=True, text=True)
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "missing.toml" in bad.stderr


def test_a_campaign_whose_every_draw_starts_inside_the_region_is_refused_when_read(tmp_path):
    text = PARAMETRIC.replace("relative_heading_deg = [90.0, 270.0]", "relative_heading_deg = 0.0")
    text = text.replace("intruder_speed_mps = [40.0, 60.0]", "intruder_speed_mps = [60.0, 80.0]")
    text = text.replace("own_speed_mps = [60.0, 80.0]", "own_speed_mps = 70.0").replace(
        "hmd_m = [-300.0, 300.0]", "hmd_m = 0.0"
    )
    with pytest.raises(
        PncagError, match=r"safety region.*no draw of encounter 0 could start in campaign.max_draws = 10"
    ):
        _cfg(tmp_path, text)


@pytest.mark.parametrize(
    ("old", "new", "match"),
    [
        (
            "[campaign]",
            '[campaign]\nunstartable = "skip"',
            "campaign.unstartable': expected one of 'redraw', 'reject', got 'skip'",
        ),
        ("[campaign]", "[campaign]\nmax_draws = 0", "campaign.max_draws': expected a whole number from 1 to 1000"),
        ("[campaign]", '[campaign]\nmax_draws = 3\nunstartable = "reject"', "only with campaign.unstartable"),
    ],
)
def test_bad_draw_policies_are_one_line_errors(tmp_path, old, new, match):
    with pytest.raises(PncagError, match=match):
        _cfg(tmp_path, PARAMETRIC.replace(old, new))


# --- faults in flights ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("workers", [1, 2])
def test_flights_that_raise_at_random_are_rows_and_the_rest_are_untouched(tmp_path, reference, workers):
    _, ref = reference
    hook = RaiseShare(0.3, seed=7)
    stats = run_campaign(
        load_campaign(reference[0]), tmp_path / "o", progress=False, chunk=CHUNK, figures=False,
        workers=workers, hook=hook,
    )  # fmt: skip
    rows = {(r["encounter"], r["avoidance"]): r for r in read_rows(tmp_path / "o")}
    assert set(rows) == set(ref)
    chosen = {k for k in ref if hook.chosen(*k)}
    assert 0 < len(chosen) < len(ref)
    for k, r in rows.items():
        if k in chosen:
            assert r["error"] == f"InjectedFault: injected fault in encounter {k[0]} ({k[1]})"
        else:
            assert _same(r, ref[k]), k
    bad = {e for e, _ in chosen}
    assert stats["failed"] == len(bad) and stats["paired"] == 12 - len(bad)
    assert stats["failed_flights"] == {a: sum(1 for e, b in chosen if b == a) for a in ("none", "pncag")}
    assert stats["avoidance"]["pncag"]["flights"] == 12 - len(bad)  # left out of the paired ratios: counted


def test_a_model_whose_state_turns_non_finite_is_a_failed_row(tmp_path, reference, monkeypatch):
    """Every third point-mass flight returns NaN (and one infinity) from its 200th step on."""
    from pncag_fdm.dynamics.point_mass import PointMass

    made = {"n": 0}
    init, advance = PointMass.__init__, PointMass.advance

    def faulty_init(self, *a, **k):
        init(self, *a, **k)
        made["n"] += 1
        self._fault = math.inf if made["n"] == 3 else math.nan if made["n"] % 3 == 0 else None
        self._steps = 0

    def faulty_advance(self, n):
        rows = advance(self, n)
        if self._fault is None:
            return rows
        out = []
        for r in rows:
            self._steps += 1
            out.append(r if self._steps < 200 else (r[0], self._fault, *r[2:]))
        return out

    monkeypatch.setattr(PointMass, "__init__", faulty_init)
    monkeypatch.setattr(PointMass, "advance", faulty_advance)
    text = PARAMETRIC.replace("[campaign]", "[campaign]\ncompiled = false")
    stats = run_campaign(_cfg(tmp_path, text), tmp_path / "o", progress=False, chunk=CHUNK, figures=False)
    rows = read_rows(tmp_path / "o")
    bad = [r for r in rows if r["error"]]
    assert len(bad) == 8 and all(r["end_reason"] == "non-finite" for r in bad)
    assert all(r["error"].startswith("NonFiniteState: ") and math.isfinite(r["min_range_m"]) for r in bad)
    assert all(r["flight_time_s"] == pytest.approx(199 * 0.025) for r in bad)  # the flight up to the last finite step
    assert stats["failed"] == len({r["encounter"] for r in bad})
    _, ref = reference
    good = [r for r in rows if not r["error"]]
    # the reference flew compiled: the same rows to the compiled path's 1e-9
    assert good and all(_close(r, {**ref[(r["encounter"], r["avoidance"])], "engine": "scalar"}) for r in good)


def test_a_worker_killed_mid_chunk_has_its_chunk_flown_again_and_nothing_twice(tmp_path, reference):
    _, ref = reference
    marker = tmp_path / "killed"
    stats = run_campaign(
        load_campaign(reference[0]), tmp_path / "o", progress=False, chunk=CHUNK, figures=False, workers=2,
        hook=KillOnce(4, marker),
    )  # fmt: skip
    assert marker.exists()  # a worker did die
    rows = read_rows(tmp_path / "o")
    assert len(rows) == 24 and {(r["encounter"], r["avoidance"]) for r in rows} == set(ref)
    assert all(_same(r, ref[(r["encounter"], r["avoidance"])]) for r in rows)
    assert stats["failed"] == 0 and stats["paired"] == 12


def test_a_chunk_that_kills_every_worker_stops_the_campaign_with_one_line_and_resumes(tmp_path, reference):
    _, ref = reference
    cfg = load_campaign(reference[0])
    with pytest.raises(PncagError, match=r"^encounters 3-5: the worker flying them died 3 times") as err:
        run_campaign(cfg, tmp_path / "o", progress=False, chunk=CHUNK, figures=False, workers=2, hook=KillAlways(4))
    assert "\n" not in str(err.value)
    kept = {p.name: p.stat().st_mtime_ns for p in (tmp_path / "o" / "flights").glob("part-*.parquet")}
    assert "part-000000003.parquet" not in kept and _no_temporary_files(tmp_path / "o")
    run_campaign(cfg, tmp_path / "o", progress=False, chunk=CHUNK, figures=False)  # the fault gone: it resumes
    after = {p.name: p.stat().st_mtime_ns for p in (tmp_path / "o" / "flights").glob("part-*.parquet")}
    assert all(after[n] == t for n, t in kept.items()) and len(after) == 4
    rows = read_rows(tmp_path / "o")
    assert len(rows) == 24 and all(_same(r, ref[(r["encounter"], r["avoidance"])]) for r in rows)


# --- faults in storage ---------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("error", "text"),
    [(OSError(errno.ENOSPC, "No space left on device"), "No space left on device"),
     (PermissionError(errno.EACCES, "Permission denied"), "Permission denied")],
)  # fmt: skip
def test_a_part_write_that_fails_is_one_line_and_nothing_half_written(tmp_path, reference, monkeypatch, error, text):
    """The second part's write fails after writing half a file (as a full disk leaves it)."""
    _, ref = reference
    calls = {"n": 0}
    write = pq.write_table

    def failing(table, where, **kw):
        calls["n"] += 1
        if calls["n"] == 2:
            with open(where, "wb") as f:
                f.write(b"PAR1" + b"\0" * 100)
            raise error
        return write(table, where, **kw)

    monkeypatch.setattr(pq, "write_table", failing)
    out = tmp_path / "o"
    cfg = load_campaign(reference[0])
    with pytest.raises(PncagError) as err:
        run_campaign(cfg, out, progress=False, chunk=CHUNK, figures=False)
    assert str(err.value) == f"{out / 'flights' / 'part-000000003.parquet'}: cannot write the campaign part: {text}"
    assert sorted(p.name for p in (out / "flights").iterdir()) == ["part-000000000.parquet"]
    assert _no_temporary_files(out) and not (out / "campaign.json").exists()
    monkeypatch.setattr(pq, "write_table", write)
    run_campaign(cfg, out, progress=False, chunk=CHUNK, figures=False)
    rows = read_rows(out)
    assert len(rows) == 24 and all(_same(r, ref[(r["encounter"], r["avoidance"])]) for r in rows)


def test_the_cli_says_a_failed_write_in_one_line_with_exit_2(tmp_path, reference, monkeypatch, capsys):
    from pncag_fdm.cli import main

    def full(table, where, **kw):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(pq, "write_table", full)
    assert main(["campaign", str(reference[0]), "--out", str(tmp_path / "o"), "--workers", "1", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("pncag: error: ") and "No space left on device" in err, err


def _damage(path, how):
    data = path.read_bytes()
    if how == "truncated":
        path.write_bytes(data[: len(data) // 2])
    elif how == "empty":
        path.write_bytes(b"")
    else:  # a few bytes flipped in the middle of the data pages: the footer still reads
        mid = len(data) // 3
        path.write_bytes(data[:mid] + bytes(b ^ 0xFF for b in data[mid : mid + 8]) + data[mid + 8 :])


@pytest.mark.parametrize("how", ["truncated", "empty", "corrupted"])
def test_a_damaged_part_is_found_on_resume_moved_aside_and_flown_again(tmp_path, reference, how):
    _, ref = reference
    cfg = load_campaign(reference[0])
    out = tmp_path / "o"
    run_campaign(cfg, out, progress=False, chunk=CHUNK, figures=False)
    parts = sorted((out / "flights").glob("part-*.parquet"))
    _damage(parts[1], how)
    with pytest.raises(PartError, match=r"part-000000003.parquet: not a whole part file"):
        read_rows(out)  # never read as if whole
    kept = {p.name: p.stat().st_mtime_ns for p in parts if p != parts[1]}
    said = []
    run_campaign(cfg, out, progress=False, chunk=CHUNK, figures=False, notice=said.append)
    assert len(said) == 1 and said[0].startswith(f"{parts[1]}: not a whole part file") and "flown again" in said[0]
    assert (out / "quarantine" / "part-000000003.parquet").exists()
    after = {p.name: p.stat().st_mtime_ns for p in (out / "flights").glob("part-*.parquet")}
    assert all(after[n] == t for n, t in kept.items()) and len(after) == 4
    rows = read_rows(out)
    assert len(rows) == 24 and all(_same(r, ref[(r["encounter"], r["avoidance"])]) for r in rows)


def test_a_part_of_another_schema_is_refused_with_one_line_naming_it(tmp_path, reference):
    cfg = load_campaign(reference[0])
    out = tmp_path / "o"
    run_campaign(cfg, out, progress=False, chunk=CHUNK, figures=False)
    p = out / "flights" / "part-000000006.parquet"
    table = pq.read_table(p).drop_columns(["draw", "rejected"])  # as an older version wrote it
    pq.write_table(table, p)
    with pytest.raises(PartError, match=r"part-000000006.parquet: its columns are not the campaign's \(lacks draw, "
                       r"rejected\): another version of pncag_fdm wrote it"):  # fmt: skip
        run_campaign(cfg, out, progress=False, chunk=CHUNK, figures=False)
    with pytest.raises(PartError, match="its columns differ from the other parts'"):
        read_rows(out)


def test_the_cli_reads_a_damaged_folder_in_one_line(tmp_path, reference, capsys):
    from pncag_fdm.cli import main

    out = tmp_path / "o"
    run_campaign(load_campaign(reference[0]), out, progress=False, chunk=CHUNK, figures=False)
    _damage(out / "flights" / "part-000000000.parquet", "truncated")
    assert main(["run", str(out), "--encounter", "1", "--model", "point-mass"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "part-000000000.parquet: not a whole part file" in err, err
