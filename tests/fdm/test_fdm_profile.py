"""Airframe profile loading and validation."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import pytest

from pncag_fdm.core.errors import ProfileError
from pncag_fdm.fdm.profile import default_search_dirs, load_profile

AIRCRAFT_DIR = Path(__file__).resolve().parents[2] / "aircraft"
PAPER_CASES = ((100.0, 5490.0), (150.0, 5490.0), (200.0, 5490.0), (102.7, 5490.0), (102.7, 4310.0))


@pytest.mark.parametrize("name", ["f16", "A4"])
def test_shipped_profiles_load_and_contain_the_paper_cases(name):
    p = load_profile(name)
    assert p.name == name and p.jsbsim_model == name
    env = p.trim_envelope
    for v, h in PAPER_CASES:  # every paper case at least 5 m/s inside the trim envelope
        assert env.speed_min_mps + 5.0 <= v <= env.speed_max_mps - 5.0
        assert env.altitude_min_m <= h <= env.altitude_max_m
    assert p.limits.bank_max_rad == pytest.approx(math.radians(45.0))
    if p.throttle.afterburner_above is not None and not p.throttle.allow_afterburner:
        assert p.throttle.cmd_max <= p.throttle.afterburner_above


def test_mq9_profile_contains_the_paper_cases_at_its_speeds_only():
    """The MALE UAV's envelope (60-120 m/s at 3000-7000 m, aircraft/mq9.toml) holds the paper's 3D cases
    (102.7 m/s, 5490 to 4310 m) and 2D case I (100 m/s), not 2D cases II-III (150, 200 m/s)."""
    p = load_profile("mq9")
    assert p.name == "mq9" and p.jsbsim_model == "mq9"
    env = p.trim_envelope
    for v, h in ((100.0, 5490.0), (102.7, 5490.0), (102.7, 4310.0)):
        assert env.speed_min_mps + 5.0 <= v <= env.speed_max_mps - 5.0
        assert env.altitude_min_m <= h <= env.altitude_max_m
    assert not env.contains(150.0, 5490.0) and not env.contains(200.0, 5490.0)
    assert p.limits.bank_max_rad == pytest.approx(math.radians(30.0))
    assert (p.throttle.cmd_max, p.throttle.afterburner_above) == (1.0, None)


def test_every_aircraft_file_is_installed_with_its_folder():
    """pyproject's data-files install every file under aircraft/ (the profiles, the autopilot and the
    project's own JSBSim models with their Engines/) into share/pncag_fdm/ at the same relative path."""
    root = AIRCRAFT_DIR.parent
    data_files = tomllib.loads((root / "pyproject.toml").read_text())["tool"]["setuptools"]["data-files"]
    installed = {}
    for target, patterns in data_files.items():
        for pattern in patterns:
            for path in root.glob(pattern):
                installed[path.relative_to(root).as_posix()] = f"{target}/{path.name}"
    shipped = [p for p in AIRCRAFT_DIR.rglob("*") if p.is_file() and p.suffix in (".toml", ".xml")]
    assert any(p.parent != AIRCRAFT_DIR for p in shipped)  # the mq9 model's folder is there
    for path in shipped:
        rel = path.relative_to(root).as_posix()
        assert installed.get(rel) == f"share/pncag_fdm/{rel}", rel


def test_mq9_propeller_tables_match_their_generator():
    """The mq9's C_THRUST, C_POWER (Engines/mq9_propeller.xml) and governor schedule (mq9.xml) are what
    scripts/mq9_propeller_tables.py computes (blade-element momentum theory), number for number."""
    import re
    import subprocess
    import sys
    import xml.etree.ElementTree as ET

    out = subprocess.run(
        [sys.executable, str(AIRCRAFT_DIR.parent / "scripts" / "mq9_propeller_tables.py")],
        capture_output=True,
        text=True,
        check=True,
    ).stdout

    def numbers(text):
        return re.findall(r"-?\d+\.\d+", text)

    prop = ET.parse(AIRCRAFT_DIR / "mq9" / "Engines" / "mq9_propeller.xml").getroot()
    for name in ("C_THRUST", "C_POWER"):
        shipped = prop.find(f"table[@name='{name}']/tableData").text
        printed = re.search(rf'<table name="{name}".*?<tableData>(.*?)</tableData>', out, flags=re.S).group(1)
        assert len(numbers(shipped)) == 17 * 12 and numbers(shipped) == numbers(printed), name
    model = ET.parse(AIRCRAFT_DIR / "mq9" / "mq9.xml").getroot()
    schedule = model.find(".//fcs_function[@name='fcs/prop-blade-angle-deg']/function/table/tableData").text
    printed = re.search(r"governor schedule.*?-->\n(.*?)<!-- largest", out, flags=re.S).group(1)
    assert len(numbers(schedule)) == 13 + 17 * 14 and numbers(schedule) == numbers(printed)


def test_f16_has_no_afterburner_by_default():
    th = load_profile("f16").throttle
    assert (th.cmd_max, th.afterburner_above, th.allow_afterburner) == (0.5, 0.5, False)


def _write(tmp_path, text, name="bad.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def _f16_text():
    return (AIRCRAFT_DIR / "f16.toml").read_text()


@pytest.mark.parametrize(
    ("edit", "key", "expected"),
    [
        (lambda s: s.replace("k_phi = 3.0", "k_phi = 3.0\nk_typo = 1.0"), "gains.k_typo", "no such key"),
        (lambda s: s.replace("overspeed_mps = 260.0", ""), "limits.overspeed_mps", "missing"),
        (lambda s: s.replace("engines = 1", 'engines = "one"'), "throttle.engines", "integer"),
        (lambda s: s.replace("cmd_max = 0.5 ", "cmd_max = 0.8 "), "throttle.cmd_max", "afterburner"),
        (lambda s: s.replace("bank_max_deg = 45.0", "bank_max_deg = 95.0"), "limits.bank_max_deg", "deg"),
        (lambda s: s.replace("rate_hz = 60.0", "rate_hz = 0.0"), "autopilot.rate_hz", "a number in [1, 10000]"),
        (lambda s: s.replace("rate_hz = 60.0", 'rate_hz = "fast"'), "autopilot.rate_hz", "a finite number"),
        (lambda s: s.replace("rate_hz = 60.0", "rate = 60.0"), "autopilot.rate", "no such key"),
        (lambda s: s.replace("[autopilot]", "[autopilots]"), "autopilots", "no such key (allowed: airframe,"),
    ],
    ids=["unknown", "missing", "type", "afterburner", "range", "rate-range", "rate-type", "rate-key", "section"],
)
def test_bad_profile_names_file_key_and_expectation(tmp_path, edit, key, expected):
    path = _write(tmp_path, edit(_f16_text()))
    with pytest.raises(ProfileError) as info:
        load_profile(path)
    msg = str(info.value)
    assert str(path) in msg and f"'{key}'" in msg and expected in msg
    assert "\n" not in msg


def test_the_autopilot_table_is_optional_and_without_it_the_loops_run_every_frame(tmp_path):
    text = _f16_text()
    assert load_profile("f16").autopilot_rate_hz == 60.0
    path = _write(tmp_path, text[: text.index("[autopilot]")])
    assert load_profile(path).autopilot_rate_hz is None


def test_invalid_toml_and_missing_file(tmp_path):
    with pytest.raises(ProfileError, match="not valid TOML"):
        load_profile(_write(tmp_path, "[airframe\n"))
    with pytest.raises(ProfileError, match="not found"):
        load_profile("no_such_airframe")


def test_environment_path_is_searched_first(tmp_path, monkeypatch):
    data = tomllib.loads(_f16_text())
    assert data["airframe"]["name"] == "f16"
    _write(tmp_path, _f16_text().replace('name = "f16"', 'name = "f16-local"'), "f16.toml")
    monkeypatch.setenv("PNCAG_AIRCRAFT_PATH", str(tmp_path))
    assert default_search_dirs()[0] == tmp_path
    assert load_profile("f16").name == "f16-local"


def test_importing_the_package_and_profiles_does_not_load_jsbsim():
    import subprocess
    import sys

    code = (
        "import sys, pncag_fdm, pncag_fdm.fdm, pncag_fdm.fdm.profile, pncag_fdm.fdm.aircraft, pncag_fdm.core.geodesy;"
        "raise SystemExit('jsbsim' in sys.modules)"
    )
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0
