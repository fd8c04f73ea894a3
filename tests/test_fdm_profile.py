"""Airframe profile loading and validation."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import pytest

from pncag_fdm.errors import ProfileError
from pncag_fdm.fdm.profile import default_search_dirs, load_profile

AIRCRAFT_DIR = Path(__file__).resolve().parents[1] / "aircraft"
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
    ],
    ids=["unknown", "missing", "type", "afterburner", "range"],
)
def test_bad_profile_names_file_key_and_expectation(tmp_path, edit, key, expected):
    path = _write(tmp_path, edit(_f16_text()))
    with pytest.raises(ProfileError) as info:
        load_profile(path)
    msg = str(info.value)
    assert str(path) in msg and f"'{key}'" in msg and expected in msg
    assert "\n" not in msg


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
        "import sys, pncag_fdm, pncag_fdm.fdm, pncag_fdm.fdm.profile, pncag_fdm.fdm.aircraft, pncag_fdm.geodesy;"
        "raise SystemExit('jsbsim' in sys.modules)"
    )
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0
