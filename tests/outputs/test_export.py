"""Run folders read back, and replay exports (ACMI, KML, CSV) that reproduce the flown positions."""

import dataclasses
import importlib.util
import json
import math
import re
import subprocess
import sys
import warnings
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from pncag_fdm.core.errors import PncagError
from pncag_fdm.core.geodesy import LocalFrame
from pncag_fdm.evaluation.metrics import summarize
from pncag_fdm.outputs.export import (
    FILE_NAMES,
    INTRUDER_ID0,
    MARKER_ID0,
    OWN_ID,
    decimate_indices,
    export_run,
    write_acmi,
    write_geodetic_parquet,
    write_kml,
)
from pncag_fdm.outputs.runio import RunData, load_run
from pncag_fdm.scenarios.loader import load_scenario
from pncag_fdm.sim.loop import run as simulate

MM = 1e-3


@pytest.fixture(scope="module")
def result():
    return simulate(load_scenario("paper-2d-case3"), model="point-mass")


@pytest.fixture(scope="module")
def case3(result):
    return RunData.from_result(result, summarize(result))


@pytest.fixture(scope="module")
def frame(case3):
    return LocalFrame(case3.summary["origin_lat_deg"], case3.summary["origin_lon_deg"])


def _write_folder(path, result, summary):
    path.mkdir()
    (path / "summary.json").write_text(json.dumps(summary))
    result.to_csv(path / "trajectory.csv")
    return path


# ---------------------------------------------------------------------- a small ACMI reader
def read_acmi(path):
    """ACMI 2.2 text -> (header lines, global properties, {id: {"t": [...], "T": [[...]], props}}, events)."""
    lines = path.read_text(encoding="utf-8").splitlines()
    header, body = lines[:2], lines[2:]
    glob, objects, events = {}, {}, []
    t = None
    for line in body:
        if line.startswith("#"):
            t = float(line[1:])
            continue
        fields = re.split(r"(?<!\\),", line)
        oid, props = fields[0], dict(f.split("=", 1) for f in fields[1:])
        if oid == "0":
            if "Event" in props:
                events.append((t, props["Event"]))
            else:
                glob.update(props)
            continue
        obj = objects.setdefault(oid, {"t": [], "T": [], "props": {}})
        if "T" in props:
            obj["t"].append(t)
            obj["T"].append([float(v) for v in props.pop("T").split("|")])
        obj["props"].update(props)
    return header, glob, objects, events


def _to_local(frame, lat_deg, lon_deg, alt_m):
    x, y, z = frame.to_local(np.radians(lat_deg), np.radians(lon_deg), np.asarray(alt_m, dtype=float))
    return np.column_stack([x, y, z])


# ---------------------------------------------------------------------- runio
def test_load_run_reads_back_a_run_folder(result, case3, tmp_path):
    folder = _write_folder(tmp_path / "run", result, case3.summary)
    loaded = load_run(folder)
    assert loaded.path == folder and loaded.summary == json.loads(json.dumps(case3.summary))
    assert set(loaded.columns) == set(case3.columns)
    for name, values in case3.columns.items():
        np.testing.assert_allclose(loaded.columns[name], values, rtol=1e-11, atol=1e-9, err_msg=name)
    assert loaded.n_intruders == 1 and loaded.intruder_name(0) == case3.summary["intruders"][0]["name"]
    assert loaded.separation(0).normalized.min() == pytest.approx(case3.summary["min_normalized_separation"])


@pytest.mark.parametrize(
    "damage, expected",
    [
        ("no-summary", "no summary.json"),
        ("no-trajectory", "no trajectory.csv"),
        ("bad-json", "not valid JSON"),
        ("json-list", "expected a JSON object"),
        ("summary-key", "summary.json: lacks origin_lat_deg"),
        ("bad-csv", "not a numeric CSV table"),
        ("empty-csv", "empty file"),
        ("short-header", "column names in the header"),
        ("missing-column", "lacks the required column(s) own_z_m"),
        ("time-order", "t_s is not strictly increasing"),
    ],
)
def test_load_run_names_the_folder_and_the_problem(result, case3, tmp_path, damage, expected):
    folder = _write_folder(tmp_path / "run", result, case3.summary)
    traj, summ = folder / "trajectory.csv", folder / "summary.json"
    text = traj.read_text().splitlines()
    if damage == "no-summary":
        summ.unlink()
    elif damage == "no-trajectory":
        traj.unlink()
    elif damage == "bad-json":
        summ.write_text('{"scenario": ')
    elif damage == "json-list":
        summ.write_text("[1, 2]")
    elif damage == "summary-key":
        summ.write_text(json.dumps({k: v for k, v in case3.summary.items() if k != "origin_lat_deg"}))
    elif damage == "bad-csv":
        traj.write_text("\n".join([text[0], text[1], "abc," + text[2].split(",", 1)[1]]) + "\n")
    elif damage == "empty-csv":
        traj.write_text("")
    elif damage == "short-header":
        traj.write_text("\n".join([text[0].rsplit(",", 1)[0], *text[1:5]]) + "\n")
    elif damage == "missing-column":
        names = text[0].split(",")
        k = names.index("own_z_m")
        rows = [",".join(f for j, f in enumerate(r.split(",")) if j != k) for r in text[:5]]
        traj.write_text("\n".join(rows) + "\n")
    elif damage == "time-order":
        traj.write_text("\n".join([text[0], text[2], text[1], *text[3:6]]) + "\n")
    with pytest.raises(PncagError) as info:
        load_run(folder)
    message = str(info.value)
    assert str(folder) in message and expected in message and "\n" not in message


def test_load_run_refuses_a_missing_folder(tmp_path):
    with pytest.raises(PncagError, match="not a run folder"):
        load_run(tmp_path / "nowhere")


def test_from_result_validates_like_load_run(result, case3):
    with pytest.raises(PncagError, match="in memory.*lacks law"):
        RunData.from_result(result, {k: v for k, v in case3.summary.items() if k != "law"})
    cols = dict(case3.columns)
    cols["int1_x_m"] = cols["int0_x_m"]
    with pytest.raises(PncagError, match="lacks int1_y_m"):
        dataclasses.replace(case3, columns=cols)


# ---------------------------------------------------------------------- decimation
def test_decimate_indices_keeps_one_sample_per_interval_and_the_last():
    t = np.round(np.arange(0.0, 1.005, 0.01), 10)
    idx = decimate_indices(t, 0.1)
    assert np.allclose(t[idx], np.r_[np.arange(0.0, 1.01, 0.1)])
    idx = decimate_indices(np.r_[t, 1.013], 0.1)
    assert idx[-1] == len(t)  # the last sample, off the grid, is kept
    assert np.array_equal(decimate_indices(t, None), np.arange(len(t)))
    for bad in (0.0, -1.0, math.nan, "0.1", True):
        with pytest.raises(PncagError, match="every_s"):
            decimate_indices(t, bad)


# ---------------------------------------------------------------------- ACMI
def test_acmi_parses_and_reproduces_the_flown_positions(case3, frame, tmp_path):
    path = write_acmi(case3, tmp_path / "r.acmi", every_s=0.1)
    header, glob, objects, events = read_acmi(path)
    assert header == ["FileType=text/acmi/tacview", "FileVersion=2.2"]
    assert path.read_text().splitlines()[2].startswith("0,ReferenceTime=")
    ref_lon, ref_lat = float(glob["ReferenceLongitude"]), float(glob["ReferenceLatitude"])
    own, intr, marker = (objects[f"{i:x}"] for i in (OWN_ID, INTRUDER_ID0, MARKER_ID0))
    assert own["props"]["Type"] == "Air+FixedWing" and intr["props"]["Type"] == "Air+FixedWing"
    assert intr["props"]["Name"] == case3.intruder_name(0)
    assert float(marker["props"]["Radius"]) == case3.safety_radius_m
    idx = decimate_indices(case3.t, 0.1)
    assert own["t"] == pytest.approx(case3.t[idx].tolist(), abs=1e-6)
    for obj, flown in (
        (own, case3.own_position()),
        (intr, case3.intruder_position(0)),
        (marker, case3.intruder_position(0)),
    ):
        tr = np.asarray(obj["T"])
        back = _to_local(frame, tr[:, 1] + ref_lat, tr[:, 0] + ref_lon, tr[:, 2])
        assert np.abs(back - flown[idx]).max() < MM
    # mode changes are events: the run switches mode summary["mode_switches"] times
    assert len(events) == case3.summary["mode_switches"] + (1 if case3.columns["mode"][0] == 1 else 0)


def test_acmi_longitudes_stay_continuous_across_the_antimeridian(tmp_path):
    """Origin at 179.98 deg E: the intruder flies from about 179.94 E to 179.98 W. The ACMI offsets
    from the reference longitude stay within a degree, and the positions round-trip to the flown ones."""
    sc = dataclasses.replace(load_scenario("paper-2d-case3"), origin_lon_deg=179.98)
    res = simulate(sc, model="point-mass")
    rd = RunData.from_result(res, summarize(res))
    fr = LocalFrame(sc.origin_lat_deg, sc.origin_lon_deg)
    _, lon, _ = fr.to_geodetic(rd.intruder_position(0)[:, 0], rd.intruder_position(0)[:, 1], 0.0 * rd.t)
    assert np.degrees(lon).max() > 179.0 and np.degrees(lon).min() < -179.0  # it does cross
    _, glob, objects, _ = read_acmi(write_acmi(rd, tmp_path / "r.acmi", every_s=1.0))
    ref_lon, ref_lat = float(glob["ReferenceLongitude"]), float(glob["ReferenceLatitude"])
    tr = np.asarray(objects[f"{INTRUDER_ID0:x}"]["T"])
    assert np.abs(tr[:, 0]).max() < 1.0
    back = _to_local(fr, tr[:, 1] + ref_lat, tr[:, 0] + ref_lon, tr[:, 2])
    idx = decimate_indices(rd.t, 1.0)
    assert np.abs(back - rd.intruder_position(0)[idx]).max() < MM


def test_acmi_yaw_is_the_true_heading_of_the_velocity(case3, frame, tmp_path):
    _, glob, objects, _ = read_acmi(write_acmi(case3, tmp_path / "r.acmi", every_s=5.0))
    ref_lon, ref_lat = float(glob["ReferenceLongitude"]), float(glob["ReferenceLatitude"])
    idx = decimate_indices(case3.t, 5.0)
    c = case3.columns
    convergence = {}
    for oid, prefix in ((OWN_ID, "own"), (INTRUDER_ID0, "int0")):
        tr = np.asarray(objects[f"{oid:x}"]["T"])
        diffs = []
        for row, k in zip(tr, idx, strict=True):
            lat, lon = math.radians(row[1] + ref_lat), math.radians(row[0] + ref_lon)
            psi = math.atan2(c[f"{prefix}_vy_mps"][k], c[f"{prefix}_vx_mps"][k])
            # cross-check against the Jacobian-based conversion of LocalFrame
            expected = math.degrees(frame.true_heading_from_psi(lat, lon, psi))
            assert (row[5] - expected + 180.0) % 360.0 - 180.0 == pytest.approx(0.0, abs=2e-3)
            assert row[3] == 0.0  # no attitude columns: roll 0
            diffs.append((row[5] - (90.0 - math.degrees(psi)) + 180.0) % 360.0 - 180.0)
        convergence[prefix] = np.abs(diffs).max()
    # heading = 90 deg - psi up to the grid convergence: nil on the origin's meridian (the ownship
    # flies near it), a fraction of a degree 37 km east of it (the intruder)
    assert convergence["own"] < 0.01 < convergence["int0"] < 0.5


def test_acmi_takes_attitude_columns_when_present(case3, tmp_path):
    cols = dict(case3.columns)
    cols["phi_rad"] = np.full_like(cols["t_s"], 0.5)
    cols["theta_rad"] = np.full_like(cols["t_s"], -0.1)
    cols["psi_rad"] = np.full_like(cols["t_s"], math.pi / 2)  # grid north
    run = dataclasses.replace(case3, columns=cols)
    _, _, objects, _ = read_acmi(write_acmi(run, tmp_path / "r.acmi", every_s=10.0))
    tr = np.asarray(objects[f"{OWN_ID:x}"]["T"])
    assert tr[:, 3] == pytest.approx(math.degrees(0.5), abs=1e-3)
    assert tr[:, 4] == pytest.approx(math.degrees(-0.1), abs=1e-3)
    # the track stays within a few km of the origin's meridian: grid north is true north within 0.05 deg
    assert np.abs((tr[:, 5] + 180.0) % 360.0 - 180.0).max() < 0.05


# ---------------------------------------------------------------------- KML, CSV, Parquet
def test_kml_parses_and_reproduces_every_flown_position(case3, frame, tmp_path):
    root = ET.parse(write_kml(case3, tmp_path / "t.kml")).getroot()
    ns = {"k": "http://www.opengis.net/kml/2.2"}
    assert root.tag == "{http://www.opengis.net/kml/2.2}kml"
    marks = {pm.find("k:name", ns).text: pm for pm in root.iter("{http://www.opengis.net/kml/2.2}Placemark")}
    assert set(marks) == {"ownship", case3.intruder_name(0), "start", "goal"}
    for name, flown in (("ownship", case3.own_position()), (case3.intruder_name(0), case3.intruder_position(0))):
        ls = marks[name].find("k:LineString", ns)
        assert ls.find("k:altitudeMode", ns).text == "absolute"
        coords = np.array([[float(v) for v in tup.split(",")] for tup in ls.find("k:coordinates", ns).text.split()])
        assert coords.shape == (len(case3.t), 3)
        back = _to_local(frame, coords[:, 1], coords[:, 0], coords[:, 2])
        assert np.abs(back - flown).max() < MM
    lon, lat, alt = (float(v) for v in marks["goal"].find("k:Point/k:coordinates", ns).text.split(","))
    assert _to_local(frame, [lat], [lon], [alt])[0] == pytest.approx(case3.summary["goal_m"], abs=MM)


def test_export_run_writes_the_chosen_formats(case3, frame, tmp_path):
    paths = export_run(case3, tmp_path / "exp", formats=("csv", "acmi"), every_s=1.0)
    assert [p.name for p in paths] == [FILE_NAMES["csv"], FILE_NAMES["acmi"]]
    table = np.genfromtxt(paths[0], delimiter=",", names=True)
    idx = decimate_indices(case3.t, 1.0)
    assert table["t_s"] == pytest.approx(case3.t[idx])
    back = _to_local(frame, table["int0_lat_deg"], table["int0_lon_deg"], table["int0_alt_m"])
    assert np.abs(back - case3.intruder_position(0)[idx]).max() < MM
    with pytest.raises(PncagError, match="unknown export format"):
        export_run(case3, tmp_path / "exp", formats=("gpx",))


def test_parquet_needs_pyarrow(case3, tmp_path):
    path = tmp_path / "g.parquet"
    if importlib.util.find_spec("pyarrow") is None:
        with pytest.raises(PncagError, match="pyarrow"):
            write_geodetic_parquet(case3, path)
        assert not path.exists()
    else:
        import pyarrow.parquet as pq

        table = pq.read_table(write_geodetic_parquet(case3, path)).to_pydict()
        assert len(table["t_s"]) == len(case3.t)


def test_runio_and_export_do_not_load_matplotlib():
    code = "import sys, pncag_fdm.outputs.runio, pncag_fdm.outputs.export; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


# ---------------------------------------------------------------------- bad input, all-or-nothing output
def test_decimate_indices_below_the_sample_spacing_keeps_every_sample():
    t = np.round(np.arange(0.0, 1.005, 0.01), 10)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for every in (1e-300, 5e-324, 1e-3, float(np.min(np.diff(t)))):
            assert np.array_equal(decimate_indices(t, every), np.arange(len(t))), every
    assert np.array_equal(decimate_indices(t[:1], 0.1), [0])
    for bad in (math.inf, -math.inf):
        with pytest.raises(PncagError, match="finite positive"):
            decimate_indices(t, bad)


@pytest.mark.parametrize(
    "column, value, fragment",
    [
        ("own_x_m", 1e300, "column own_x_m: expected values within +-1e+09 m, got 1e+300 at sample 7"),
        ("own_vy_mps", math.nan, "column own_vy_mps: expected finite values, got nan at sample 7"),
        ("int0_z_m", -math.inf, "column int0_z_m: expected finite values, got -inf at sample 7"),
        ("int0_vx_mps", 2e6, "column int0_vx_mps: expected values within +-1e+06 m/s"),
        ("t_s", 1e12, "column t_s: expected values within +-1e+09 s"),
        ("threat", math.nan, "column threat: expected finite values"),
        ("side", 0.5, "column side: expected whole numbers, got 0.5"),
    ],
)
def test_true_states_must_be_finite_and_of_sane_magnitude(case3, column, value, fragment):
    cols = dict(case3.columns)
    cols[column] = cols[column].copy()
    cols[column][7] = value
    with pytest.raises(PncagError) as info:
        dataclasses.replace(case3, columns=cols)
    assert fragment in str(info.value) and "in memory" in str(info.value)


def test_track_estimates_may_be_nan(case3, tmp_path):
    cols = dict(case3.columns)
    for q in ("x_m", "y_m", "z_m", "vx_mps", "vy_mps", "vz_mps"):
        cols[f"int0_est_{q}"] = np.full_like(cols["t_s"], np.nan)  # no track over the whole run
    run = dataclasses.replace(case3, columns=cols)
    assert [p.name for p in export_run(run, tmp_path, formats=("csv",), every_s=10.0)] == ["geodetic.csv"]


@pytest.mark.parametrize(
    "key, value, fragment",
    [
        ("goal_m", "x", "summary: key 'goal_m': expected an array of 3 finite numbers"),
        ("start_m", [1], "summary: key 'start_m': expected an array of 3 finite numbers"),
        ("min_normalized_separation", "x", "summary: key 'min_normalized_separation': expected a finite"),
        ("model", 3, "summary: key 'model': expected a non-empty string, got 3"),
        ("intruders", [{"name": 5}], "summary: key 'intruders[0].name': expected a string, got 5"),
        ("origin_lon_deg", 400.0, "summary: key 'origin_lon_deg': expected a longitude in [-180, 360]"),
    ],
)
def test_summary_fields_read_by_plots_and_exports_are_checked(case3, key, value, fragment):
    with pytest.raises(PncagError) as info:
        dataclasses.replace(case3, summary={**case3.summary, key: value})
    assert fragment in str(info.value) and "\n" not in str(info.value)
    ok = dataclasses.replace(case3, summary={**case3.summary, "min_normalized_separation": None, "goal_m": None})
    assert ok.summary["goal_m"] is None


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("HEADER\n", "no data rows"),
        ("HEADER\n\n\n", "no data rows"),
        ("HEADER\nROW\nROW,1\n", "line 3: not a numeric CSV table"),
        ("HEADER\nROW\nBADROW\n", "line 3: not a numeric CSV table: column own_y_m: expected a number, got 'abc'"),
    ],
)
def test_load_run_reports_a_bad_trajectory_line_without_warnings(result, case3, tmp_path, text, fragment):
    folder = _write_folder(tmp_path / "run", result, case3.summary)
    traj = folder / "trajectory.csv"
    lines = traj.read_text().splitlines()
    bad = lines[1].split(",")
    bad[2] = "abc"
    traj.write_text(text.replace("HEADER", lines[0]).replace("BADROW", ",".join(bad)).replace("ROW", lines[1]))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(PncagError) as info:
            load_run(folder)
    message = str(info.value)
    assert message.startswith(str(traj)) and fragment in message and "usecols" not in message and "\n" not in message


def test_export_run_leaves_nothing_when_a_format_fails(case3, tmp_path, monkeypatch):
    import pncag_fdm.outputs.export as export

    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("mine")

    def broken(run, path, **kw):
        raise PncagError(f"{path}: cannot write")

    monkeypatch.setattr(export, "write_kml", broken)
    with pytest.raises(PncagError, match="tracks.kml: cannot write"):
        export_run(case3, out, formats=("acmi", "kml", "csv"), every_s=10.0)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no temporary folder left
    assert sorted(p.name for p in out.iterdir()) == ["keep.txt"]  # replay.acmi, written first, is not left
    monkeypatch.undo()
    paths = export_run(case3, out, formats=("acmi", "csv"), every_s=10.0)
    assert paths == [out / FILE_NAMES["acmi"], out / FILE_NAMES["csv"]]
    assert sorted(p.name for p in out.iterdir()) == sorted(["keep.txt", FILE_NAMES["acmi"], FILE_NAMES["csv"]])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]
