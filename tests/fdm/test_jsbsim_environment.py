"""Envelope exits, wind and turbulence in closed-loop encounters."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from pncag_fdm.evaluation.metrics import summarize
from pncag_fdm.scenarios.loader import load_scenario
from pncag_fdm.sim.loop import run

ROOT = Path(__file__).resolve().parents[2]


def _profile_with(tmp_path, monkeypatch, name, *changes):
    """A copy of aircraft/f16.toml with limits changed, found through $PNCAG_AIRCRAFT_PATH."""
    text = (ROOT / "aircraft" / "f16.toml").read_text()
    for old, new in changes:
        assert old in text
        text = text.replace(old, new, 1)
    text = text.replace('name = "f16"', f'name = "{name}"', 1)
    (tmp_path / f"{name}.toml").write_text(text)
    (tmp_path / "pncag_autopilot.xml").write_text((ROOT / "aircraft" / "pncag_autopilot.xml").read_text())
    monkeypatch.setenv("PNCAG_AIRCRAFT_PATH", str(tmp_path))


def test_overspeed_ends_the_run_with_its_reason(tmp_path, monkeypatch):
    """A profile whose overspeed limit lies below the case's 150 m/s: the run ends at once, no NaN."""
    _profile_with(
        tmp_path,
        monkeypatch,
        "f16slow",
        ("overspeed_mps = 260.0", "overspeed_mps = 140.0"),
        ("speed_ref_max_mps = 250.0", "speed_ref_max_mps = 130.0"),
        ("speed_max_mps = 250.0", "speed_max_mps = 130.0"),
    )
    result = run(load_scenario("paper-2d-case2"), model="jsbsim", airframe="f16slow")
    s = summarize(result)
    assert s["end_reason"] == "overspeed" and not s["reached_goal"]
    assert all(np.all(np.isfinite(v)) for v in result.columns.values())


def test_stall_ends_the_run_with_its_reason(tmp_path, monkeypatch):
    """A stall limit just above the trim alpha (12.7 deg at 100 m/s, REFERENCE.md s.5) and a pull:
    the vertical avoidance of a cylinder case at 100 m/s raises alpha past it."""
    _profile_with(tmp_path, monkeypatch, "f16stall", ("alpha_stall_deg = 25.0", "alpha_stall_deg = 13.0"))
    sc = load_scenario("climbing-intruder-3d")
    own = dataclasses.replace(sc.ownship, speed_mps=100.0)
    result = run(dataclasses.replace(sc, ownship=own), model="jsbsim", airframe="f16stall")
    s = summarize(result)
    assert s["end_reason"] == "stall"
    assert np.degrees(result.columns["alpha_rad"]).max() > 12.7


@pytest.mark.slow
def test_wind_on_both_models():
    """A 15 m/s crosswind: both models fly in the air mass and still avoid; their ground tracks
    drift alike (the point-mass model adds the wind to its air velocity, JSBSim flies in it)."""
    sc = dataclasses.replace(load_scenario("paper-2d-case2"), wind_mps=(15.0, 0.0, 0.0))
    pm, js = run(sc, model="point-mass"), run(sc, model="jsbsim")
    for r in (pm, js):
        s = summarize(r)
        assert s["reached_goal"] and s["min_normalized_separation"] >= 0.95
    # at the start both drift east at the wind speed (the avoidance adds < 0.7 m/s^2 x 1 s)
    for r in (pm, js):
        k = np.searchsorted(r.t, 1.0)
        assert r.columns["own_vx_mps"][k] == pytest.approx(15.0, abs=1.5)
    # the wind makes the head-on geometry no tie: v_rel = (15, 250) points right of the line of sight
    # (psi_rel = 86.6 deg < phi = 90 deg), so both models avoid to the right (east), as in still air
    for r in (pm, js):
        assert r.columns["side"][0] == -1 and r.columns["own_x_m"].max() > 500.0


@pytest.mark.slow
def test_moderate_turbulence_still_avoids():
    sc = dataclasses.replace(load_scenario("paper-2d-case3"), turbulence_severity=3, turbulence_seed=7)
    s = summarize(run(sc, model="jsbsim"))
    assert s["reached_goal"] and s["min_normalized_separation"] >= 0.95
    calm = summarize(run(load_scenario("paper-2d-case3"), model="jsbsim"))
    assert not math.isclose(s["min_range_m"], calm["min_range_m"], rel_tol=0, abs_tol=1e-9)


def test_impulsive_vertical_command_does_not_wind_up_the_reference():
    """One 0.05 s update of a -170 m/s^2 vertical command (what the law's singularity at the safety
    boundary gave on noisy tracks), then zero. A vertical acceleration changes the flight path, which
    a zero command then keeps (as on the point-mass model); the reference turns no faster than the
    load-factor band allows, so the impulse acts like one at the band's edge, (n_min - 1) g = -1 g."""
    from pncag_fdm.core.geodesy import LocalFrame
    from pncag_fdm.fdm.aircraft import JSBSimAircraft
    from pncag_fdm.fdm.profile import load_profile

    ac = JSBSimAircraft(load_profile("f16"), frame=LocalFrame(36.0, 127.0))

    def fly(a_up):
        ac.reset(position_m=(0.0, 0.0, 4900.0), speed_mps=102.7, psi_rad=math.pi / 2, gamma_rad=0.0)
        ac.set_command(accel_enu_mps2=(0.0, 0.0, a_up))
        ac.run(6)
        ac.set_command(accel_enu_mps2=(0.0, 0.0, 0.0))
        z = []
        for _ in range(60 * 20):
            ac.run(6)
            z.append(ac.state().position_m[2])
        return np.array(z)

    huge, edge = fly(-170.0), fly(-9.80665)
    assert np.abs(huge - edge).max() < 1.0
    # the flight path turned by g / V x 0.05 s = 0.0048 rad: 60 s later about V x 0.0048 x 60 = 29 m lower
    v = 102.7
    expected = v * (9.80665 / v * 0.05) * 60.0
    assert 4900.0 - huge[-1] == pytest.approx(expected, rel=0.15)


def test_command_bounded_at_the_seam():
    """The law's command is bounded to the airframe: bank limit horizontally, load-factor band
    vertically, the horizontal along-track part kept; a horizontal command stays horizontal."""
    from pncag_fdm.core.geodesy import LocalFrame
    from pncag_fdm.fdm.ownship import JSBSimOwnship
    from pncag_fdm.fdm.profile import load_profile

    prof = load_profile("f16")
    own = JSBSimOwnship(prof, frame=LocalFrame(36.0, 127.0))
    v = (0.0, 100.0, -2.0)
    a, sat = own.bounded((-55.0, 30.0, 0.0), v)
    g_tan = 9.80665 * math.tan(prof.limits.bank_max_rad)
    assert sat and a[0] == pytest.approx(-g_tan) and a[1] == pytest.approx(30.0) and a[2] == 0.0
    a, sat = own.bounded((0.0, 0.0, -170.0), v)
    assert sat and a[2] == pytest.approx((prof.limits.load_factor_min - 1.0) * 9.80665)
    a, sat = own.bounded((1.0, 0.5, 0.2), v)
    assert not sat and a == (1.0, 0.5, 0.2)


@pytest.mark.slow
def test_noisy_tracks_near_the_boundary_keep_the_altitude():
    """On radar tracks the paper's law (``uncertainty.mode = "off"``) spikes where the ownship meets the safety
    circle (tan(lambda) of Eq. 2); bounded at the seam and with a horizontal command flown as horizontal,
    the 2D encounter keeps its altitude and reaches the goal (seed 2 spiked to 56 m/s^2). The
    uncertainty-aware law (the default) bounds its own command on a track (g sqrt(3)): the same flight
    keeps its altitude and reaches the goal too, its avoidance command within that bound."""
    from pncag_fdm.guidance.uncertainty import DEFAULT_MAX_ACCEL_MPS2, UncertaintyParams

    sc = load_scenario("paper-2d-case1")
    off = dataclasses.replace(sc, guidance=dataclasses.replace(sc.guidance, uncertainty=UncertaintyParams(mode="off")))
    r = run(off, model="jsbsim", sensor="radar", seed=2)
    s = summarize(r)
    assert s["reached_goal"] and s["max_vertical_deviation_m"] < 50.0
    assert r.columns["sat_command"].sum() > 0
    aware = summarize(run(sc, model="jsbsim", sensor="radar", seed=2))
    assert aware["reached_goal"] and aware["max_vertical_deviation_m"] < 50.0
    assert aware["max_accel_cmd_avoidance_mps2"] <= DEFAULT_MAX_ACCEL_MPS2 * (1.0 + 1e-9)
