"""JSBSimAircraft: start-up checks, trim errors, determinism, silence, envelope, altitude hold."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from pncag_fdm.core.errors import EnvelopeExit, TrimError
from pncag_fdm.core.geodesy import LocalFrame
from pncag_fdm.fdm.aircraft import JSBSimAircraft, MissingPropertyError
from pncag_fdm.fdm.profile import load_profile

FRAME = LocalFrame(37.0, 127.0)
ALT_M = 5490.0


def _make(name="f16", **kw):
    return JSBSimAircraft(load_profile(name), frame=FRAME, **kw)


def _reset(ac, speed=150.0, alt=ALT_M, **kw):
    return ac.reset(position_m=(0.0, 0.0, alt), speed_mps=speed, psi_rad=math.pi / 2, gamma_rad=0.0, **kw)


def test_typo_in_a_property_name_fails_loudly():
    with pytest.raises(MissingPropertyError, match="velocities/vtrue-fsp"):
        _make(extra_telemetry=("velocities/vtrue-fsp",))


def test_extra_telemetry_property_is_reported():
    ac = _make(extra_telemetry=("velocities/mach",))
    _reset(ac)
    assert 0.4 < ac.telemetry()["velocities/mach"] < 0.6


def test_trim_failure_names_airframe_condition_and_envelope():
    ac = _make()
    with pytest.raises(TrimError) as info:
        _reset(ac, speed=40.0)
    msg = str(info.value)
    assert "f16" in msg and "40.0 m/s" in msg and "5490 m" in msg and "85-250 m/s" in msg
    # the object stays usable: the next reset trims
    state = _reset(ac, speed=150.0)
    assert state.velocity_mps[1] == pytest.approx(150.0, abs=0.1)


def _fly(ac, seconds=8.0):
    """A short manoeuvre: a turn, then a climb command, recorded at 10 Hz."""
    out = []
    for k in range(int(seconds * 10)):
        ac.set_command(accel_enu_mps2=(-1.0, 0.0, 0.0) if k < 40 else (0.0, 0.0, 0.2))
        ac.run(12)
        s = ac.state()
        out.append((*s.position_m, *s.velocity_mps))
    return np.array(out)


def test_reused_fdm_repeats_a_fresh_one_bit_for_bit():
    fresh = _make()
    _reset(fresh, speed=120.0)
    ref = _fly(fresh)
    reused = _make()
    _reset(reused, speed=180.0, alt=4800.0)
    _fly(reused, 3.0)
    _reset(reused, speed=120.0)
    again = _fly(reused)
    assert np.array_equal(ref, again)
    assert reused.time_s == pytest.approx(8.0)


def test_nothing_printed_and_no_file_written(tmp_path, monkeypatch, capfd):
    monkeypatch.chdir(tmp_path)
    for name, speed in (("f16", 150.0), ("A4", 150.0), ("mq9", 100.0)):  # the mq9 trims to 120 m/s
        ac = _make(name)
        _reset(ac, speed=speed)
        ac.set_command(accel_enu_mps2=(0.5, 0.0, 0.0))
        ac.run(240)
        ac.telemetry()
        with pytest.raises(TrimError):
            _reset(ac, speed=40.0)
    captured = capfd.readouterr()
    assert captured.out == "" and captured.err == ""
    assert os.listdir(tmp_path) == []


def test_ground_contact_raises_envelope_exit():
    ac = _make()
    _reset(ac, speed=150.0, alt=300.0)
    ac.set_command(accel_enu_mps2=(0.0, 0.0, -20.0))
    with pytest.raises(EnvelopeExit) as info:
        ac.run(120 * 60)
    assert info.value.reason == "ground"
    assert "f16" in str(info.value)


def test_a_reused_fdm_flies_like_a_fresh_one_after_a_turbulent_run():
    """JSBSim's reset with turbulence still on left NaN in the f16's control filters: no trim after it.

    A fresh FDM and one that first flew 20 s in severity-4 turbulence fly the same 20 s afterwards;
    their states agree to 1e-6 (the no-turbulence reuse tests' tolerance; measured 2e-7 m/s at most).
    """

    def fly(ac):
        _reset(ac)
        ac.set_command(accel_enu_mps2=(-5.0, 0.0, 1.0))
        out = []
        for _ in range(100):
            ac.run(24)
            st = ac.state()
            out.append((*st.position_m, *st.velocity_mps))
        return np.array(out)

    fresh = fly(_make())
    ac = _make()
    ac.reset(position_m=(0.0, 0.0, 4500.0), speed_mps=170.0, psi_rad=0.3, gamma_rad=0.0, turbulence_severity=4,
             turbulence_seed=11)  # fmt: skip
    ac.set_command()
    ac.run(2400)
    assert np.abs(fly(ac) - fresh).max() < 1e-6


def test_a_shallow_descent_to_the_ground_ends_the_run():
    """The 2D law holds no altitude: from 800 m at -0.06 rad the f16 reaches the ground at about 133 s.

    With the gear holding the reference point about 0.4 m up, a margin of 0 never fired: the aircraft
    rolled along the ground until the run's duration. The profile's 5 m margin ends it.
    """
    import dataclasses

    from pncag_fdm.scenarios.loader import load_scenario
    from pncag_fdm.sim.loop import run

    sc = load_scenario("paper-2d-case1")
    own = dataclasses.replace(sc.ownship, position_m=(0.0, 0.0, 800.0), goal_m=(0.0, 20000.0, 800.0), gamma_rad=-0.06)
    r = run(dataclasses.replace(sc, ownship=own, intruders=()), model="jsbsim")
    assert r.end_reason == "ground"
    assert 100.0 < r.t[-1] < 160.0 and r.columns["own_z_m"][-1] < 5.5


def test_zero_command_holds_speed_and_autothrottle_follows_along_track():
    ac = _make(along_track="autothrottle")
    s = _reset(ac, speed=150.0)
    ac.set_command(accel_enu_mps2=(0.0, 0.5, 0.0))  # along the northbound velocity
    ac.run(120 * 10)
    tel = ac.telemetry()
    assert tel["speed_ref_mps"] == pytest.approx(155.0, abs=0.1)
    assert tel["airspeed_mps"] > 152.0
    assert ac.state().velocity_mps[1] > s.velocity_mps[1] + 2.0


#: (profile, speed m/s) at ALT_M: the paper's 2D speeds for the f16 and A4, the mq9 across its band (60-120 m/s)
UPSET_SPEEDS = {"f16": (100.0, 150.0, 200.0), "A4": (100.0, 150.0, 200.0), "mq9": (70.0, 100.0, 115.0)}
UPSET_CASES = [(name, v) for name, speeds in UPSET_SPEEDS.items() for v in speeds]


def test_a_relative_aircraft_path_loads(tmp_path, monkeypatch):
    """JSBSim reads the autopilot and the model from its own folder: a relative $PNCAG_AIRCRAFT_PATH entry
    is taken from the working directory (a copy of the autopilot there is the one loaded)."""
    import shutil

    from pncag_fdm.fdm.profile import find_aircraft_file

    (tmp_path / "mine").mkdir()
    shutil.copy(find_aircraft_file("pncag_autopilot.xml"), tmp_path / "mine" / "pncag_autopilot.xml")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("PNCAG_AIRCRAFT_PATH", "mine")
    assert find_aircraft_file("pncag_autopilot.xml") == tmp_path / "mine" / "pncag_autopilot.xml"
    state = _reset(_make("mq9"), speed=100.0)
    assert state.velocity_mps[1] == pytest.approx(100.0, abs=0.1)


@pytest.mark.parametrize("rate_hz", [120.0, 60.0])
def test_the_autopilot_integrates_at_the_frame_rate_it_flies(rate_hz):
    """The along-track integrator (``ki`` = 1, JSBSim's second-order Adams-Bashforth) holds (m + 1/2) dt_l
    after m runs of the loops of step dt_l under a 1 m/s^2 along-track command, at any JSBSim rate: the
    first run adds 1.5 dt_l, each next one dt_l; the loops run every ``autopilot_execrate`` frames, the
    first time at that frame. JSBSim's components take their step from the executive when they are built,
    so a model loaded at the default 1/120 s and flown at 1/60 s would integrate at half the rate. The
    tolerance, 1e-6 relative, covers the along-track share of a northward command while the heading stays
    within 1e-3 rad.
    """
    ac = _make(dt_s=1.0 / rate_hz, along_track="autothrottle")
    _reset(ac)
    ac.set_command(accel_enu_mps2=(0.0, 1.0, 0.0))
    frames = int(round(2.0 * rate_hz))
    ac.run(frames)
    runs = frames // ac.autopilot_execrate
    expected = (runs + 0.5) * ac.autopilot_execrate / rate_hz
    assert ac._fdm.get_property_value("pncag/speed/along-int") == pytest.approx(expected, rel=1e-6)


@pytest.mark.parametrize(("name", "speed"), UPSET_CASES, ids=[f"{n}-{v:g}" for n, v in UPSET_CASES])
def test_altitude_held_after_upsets(name, speed):
    """Within 5 m after a 2 deg pitch kick and after a 5 m/s vertical gust, back within 1 m."""
    ac = _make(name)
    _reset(ac, speed=speed)
    ac.set_command()
    theta0 = ac.telemetry()["theta_rad"]
    # pitch kick: a nose-up elevator pulse until the pitch attitude is 2 deg above trim
    ac.set_elevator_disturbance(-0.3)
    kicked = False
    for _ in range(240):
        ac.step()
        if ac.telemetry()["theta_rad"] - theta0 >= math.radians(2.0):
            kicked = True
            break
    ac.set_elevator_disturbance(0.0)
    assert kicked
    dev = []
    for _ in range(150):  # 15 s at 10 Hz
        ac.run(12)
        dev.append(ac.state().position_m[2] - ALT_M)
    # a 5 m/s updraft for 2 s, then calm air
    ac.set_wind((0.0, 0.0, 5.0))
    for k in range(200):
        if k == 20:
            ac.set_wind((0.0, 0.0, 0.0))
        ac.run(12)
        dev.append(ac.state().position_m[2] - ALT_M)
    dev = np.abs(np.array(dev))
    print(f"{name} {speed:.0f} m/s: max altitude deviation {dev.max():.2f} m")
    assert dev.max() <= 5.0
    assert dev[-1] <= 1.0


@pytest.mark.slow
def test_straight_level_74km_holds_altitude():
    """The 3D cases' 74 km leg flown level at 102.7 m/s on the aeqd frame: z within 3 m.

    A tangent-plane frame would drop ~430 m over this leg (REFERENCE.md section 2).
    """
    ac = _make()
    ac.reset(position_m=(0.0, 0.0, ALT_M), speed_mps=102.7, psi_rad=math.pi / 2, gamma_rad=0.0)
    ac.set_command()
    z = []
    while ac.state().position_m[1] < 74030.0:
        ac.run(120)
        z.append(ac.state().position_m[2])
    s = ac.state()
    assert np.max(np.abs(np.array(z) - ALT_M)) < 3.0
    assert abs(s.position_m[0]) < 500.0
