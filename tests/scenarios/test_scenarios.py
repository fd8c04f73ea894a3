"""Scenario loading and validation: every bad input gets a one-line ScenarioError naming file and key."""

import math
import re
from pathlib import Path

import pytest

from pncag_fdm.core.errors import ScenarioError
from pncag_fdm.core.keys import default_cell
from pncag_fdm.core.units import DEG
from pncag_fdm.scenarios.loader import load_scenario, shipped_scenarios
from pncag_fdm.scenarios.schema import KEYS

ROOT = Path(__file__).resolve().parents[2]
BASE = (Path(__file__).parents[2] / "pncag_fdm/scenarios/data/paper-2d-case1.toml").read_text()


def _write(tmp_path, text, name="s.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def _expect(tmp_path, text, *fragments):
    p = _write(tmp_path, text)
    with pytest.raises(ScenarioError) as exc:
        load_scenario(p)
    msg = str(exc.value)
    assert "\n" not in msg
    assert str(p) in msg
    for f in fragments:
        assert f in msg, msg
    return msg


def test_shipped_scenarios_load():
    names = shipped_scenarios()
    for n in ("paper-2d-case1", "paper-2d-case2", "paper-2d-case3"):
        assert n in names
    for n in names:
        sc = load_scenario(n)
        assert sc.name == n
        assert sc.source.strip()


def test_units_converted_at_the_seam():
    sc = load_scenario("paper-2d-case3")
    # heading 135 deg (from north, clockwise) is psi = -45 deg (from east, counter-clockwise)
    assert sc.intruders[0].psi_rad == pytest.approx(-45 * DEG)
    assert sc.ownship.psi_rad == pytest.approx(math.pi / 2)
    v = sc.intruders[0].velocity_mps
    assert v[0] == pytest.approx(100 / math.sqrt(2)) and v[1] == pytest.approx(-100 / math.sqrt(2))


@pytest.mark.parametrize(
    "old, new, fragments",
    [
        ("speed_mps = 100.0", "", ("missing key 'ownship.speed_mps'",)),
        ("rate_hz = 20.0", "rate_hz = 20.0\nbogus = 1", ("key 'guidance.bogus': unknown key",)),
        ("speed_mps = 100.0", 'speed_mps = "fast"', ("ownship.speed_mps", "expected a number")),
        ("speed_mps = 100.0", "speed_mps = -100.0", ("ownship.speed_mps", "positive")),
        ("speed_mps = 50.0", "speed_mps = -5.0", ("intruder[0].speed_mps", ">= 0")),
        ("speed_mps = 100.0", "speed_mps = nan", ("ownship.speed_mps", "finite")),
        ("speed_mps = 100.0", "speed_mps = inf", ("ownship.speed_mps", "finite")),
        ("duration_s = 400.0", "duration_s = -1.0", ("simulation.duration_s", "positive")),
        ("dt_s = 0.01", "dt_s = 0.0", ("simulation.dt_s", "positive")),
        ("rate_hz = 20.0", "rate_hz = 30.0", ("guidance.rate_hz", "whole number")),
        ('law = "2d"', 'law = "4d"', ("guidance.law", "'2d'")),
        ('law = "2d"', 'law = "3d"', ("guidance.altitude_min_m",)),
        (
            "position_m = [5000.0, 10000.0, 5490.0]",
            "position_m = [500.0, 300.0, 5490.0]",
            ("intruder[0].position_m", "outside"),
        ),
        ("position_m = [5000.0, 10000.0, 5490.0]", "position_m = [1.0, 2.0]", ("intruder[0].position_m", "3")),
        ("goal_m = [0.0, 20000.0, 5490.0]", "goal_m = [0.0, nan, 5490.0]", ("ownship.goal_m", "finite")),
        ("origin_lat_deg = 36.0", "origin_lat_deg = 100.0", ("origin_lat_deg", "latitude")),
        ("[simulation]", "[simulatio]", ("key 'simulatio': unknown key",)),
        ("[simulation]\nduration_s = 400.0\ndt_s = 0.01", "", ("missing table '[simulation]'",)),
        ("heading_deg = 0.0", "heading_deg = true", ("ownship.heading_deg", "number")),
        ("origin_lat_deg = 36.0", "origin_lat_deg = 89.5", ("origin_lat_deg", "[-89, 89]")),
        ("speed_mps = 100.0", "speed_mps = 1e300", ("ownship.speed_mps", "magnitude at most 1e+09")),
        ("dt_s = 0.01", "dt_s = 1e-310", ("simulation.dt_s", "at most 1e+08 steps")),
        ("dt_s = 0.01", "dt_s = 500.0", ("simulation.dt_s", "no longer than simulation.duration_s")),
        ("rate_hz = 20.0", "rate_hz = 1e-300", ("guidance.rate_hz", "whole number")),
        ("dt_s = 0.01", "dt_s = 0.01\njsbsim_rate_hz = 10.0", ("simulation.jsbsim_rate_hz", "20 to 10000 Hz")),
        ("dt_s = 0.01", "dt_s = 0.01\njsbsim_rate_hz = 1e5", ("simulation.jsbsim_rate_hz", "20 to 10000 Hz")),
        ("goal_m = [0.0, 20000.0, 5490.0]", "goal_m = [0.0, 50.0, 5490.0]", ("ownship.goal_m", "goal_radius_m")),
    ],
)
def test_bad_values(tmp_path, old, new, fragments):
    assert old in BASE
    _expect(tmp_path, BASE.replace(old, new, 1), *fragments)


def test_bad_files(tmp_path):
    _expect(tmp_path, "", "empty")
    _expect(tmp_path, "name = [", "not valid TOML")
    p = tmp_path / "bin.toml"
    p.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(ScenarioError, match="cannot read"):
        load_scenario(p)
    with pytest.raises(ScenarioError, match="unknown scenario"):
        load_scenario("no-such-scenario")
    with pytest.raises(ScenarioError, match="not a regular file"):
        load_scenario(tmp_path)
    bom = tmp_path / "bom.toml"
    bom.write_bytes(b"\xef\xbb\xbf" + BASE.encode())  # saved by an editor with a byte-order mark
    assert load_scenario(bom).name == "paper-2d-case1"


def test_readme_documents_every_key():
    """The README's table of scenario keys (written by scripts/readme_tables.py) lists exactly the loader's
    keys, with their types and defaults."""
    text = (ROOT / "README.md").read_text()
    rows = dict(
        (m.group(1), (m.group(2), m.group(3)))
        for m in re.finditer(r"^\| `([a-z0-9_\[\].]+)` \| (\w+)[^|]* \| ([^|]+) \|", text, flags=re.M)
        if not m.group(1).startswith(("sensors.", "tracker.", "campaign.", "encounters."))
    )
    expected = {
        (k.dotted if k.section != "intruder" else f"intruder[].{k.name}"): (k.kind, default_cell(k)) for k in KEYS
    }
    assert {k: (t, d.strip()) for k, (t, d) in rows.items()} == expected


def test_readme_documents_every_sensor_and_tracker_key():
    from pncag_fdm.sensors import SENSOR_KEYS
    from pncag_fdm.tracking import TRACKER_KEYS

    text = (ROOT / "README.md").read_text()
    rows = set(re.findall(r"^\| `((?:sensors|tracker)\.[a-z0-9_.]+)` \|", text, flags=re.M))
    assert rows == {k.dotted for k in SENSOR_KEYS + TRACKER_KEYS}


def test_bad_sensor_parameters_in_a_scenario(tmp_path):
    base = BASE + '\n[sensors]\nsource = "radar"\n\n[sensors.radar]\n'
    _expect(tmp_path, base + "range_sigma_m = -1.0\n", "sensors.radar.range_sigma_m", "positive")
    _expect(tmp_path, base + "detection_probability = 1.5\n", "sensors.radar.detection_probability")
    _expect(tmp_path, base + "update_rate_hz = 0.0\n", "sensors.radar.update_rate_hz")
    _expect(tmp_path, BASE + '\n[tracker]\nfilter = "pf"\n', "tracker.filter")
    _expect(tmp_path, BASE + "\n[tracker]\ngate_probability = 2\n", "tracker.gate_probability", "(0, 1)")
    _expect(tmp_path, BASE + "\n[tracker]\nprocess_noise_psd_m2ps3 = 1e300\n", "tracker.process_noise_psd_m2ps3")
    _expect(tmp_path, base + "range_sigma_m = 1e300\n", "sensors.radar.range_sigma_m", "magnitude")
    _expect(tmp_path, base + "false_alarm_rate = 1e4\n", "sensors.radar.false_alarm_rate", "at most 50")
    _expect(tmp_path, base + "enabled = false\n", "sensors.source", "sensors.radar.enabled = true")
    both = BASE + '\n[sensors]\nsource = "radar+adsb"\n'
    both += "[sensors.radar]\nenabled = false\n[sensors.adsb]\nenabled = false\n"
    _expect(tmp_path, both, "sensors.source", "sensors.radar.enabled and sensors.adsb.enabled = true")
    sc = load_scenario(_write(tmp_path, base + "range_sigma_m = 30.0\n", "ok.toml"))
    assert sc.sensors.source == "radar" and sc.sensors.radar.range_sigma_m == 30.0
