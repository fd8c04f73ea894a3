"""The Newton trim: where JSBSim's trim fails inside the envelope, and where both trim."""

from __future__ import annotations

import math

import pytest

from pncag_fdm.core.errors import TrimError
from pncag_fdm.core.geodesy import LocalFrame
from pncag_fdm.core.units import FT
from pncag_fdm.fdm.aircraft import JSBSimAircraft
from pncag_fdm.fdm.profile import load_profile
from pncag_fdm.fdm.trim import ACCEPT, STATES, newton_trim

FRAME = LocalFrame(37.0, 127.0)
#: f16.xml fcs/lef-pos-rad: the leading-edge flap steps from 0 to 0.262 rad above this alpha
LEF_ALPHA_RAD = 0.0873


def _make(name="f16", **kw):
    return JSBSimAircraft(load_profile(name), frame=FRAME, **kw)


def _reset(ac, speed, alt=5490.0, psi=math.pi / 2):
    return ac.reset(position_m=(0.0, 0.0, alt), speed_mps=speed, psi_rad=psi, gamma_rad=0.0)


def _accelerations(ac):
    return tuple(ac._fdm[name] for name, _ in STATES)


def test_the_f16_hole_at_149_mps_is_the_leading_edge_flap_step_and_the_newton_trim_fills_it():
    """At 149.0 m/s, 5490 m the trim alpha falls on the flap step (scripts/trim_sweep.py found it)."""
    with pytest.raises(TrimError, match="JSBSim cannot trim f16"):
        _reset(_make(trim_fallback=False), 149.0)
    ac = _make()
    _reset(ac, 149.0)
    assert ac.trim_method == "newton"
    alpha = ac._fdm["aero/alpha-rad"]
    # the equilibrium lies in the step: the trim sits at its edge (within 0.01 deg)
    assert alpha == pytest.approx(LEF_ALPHA_RAD, abs=math.radians(0.01))
    assert all(abs(r) <= a for r, a in zip(ac.trim_residuals, ACCEPT, strict=True))
    assert all(abs(r) <= a for r, a in zip(_accelerations(ac), ACCEPT, strict=True))
    assert ac._fdm["fcs/throttle-cmd-norm[0]"] <= 0.5  # no afterburner
    # the speed and heading asked for
    assert ac._fdm["velocities/vtrue-fps"] * FT == pytest.approx(149.0, abs=1e-6)
    # the autopilot holds it: 20 s level with no command, the flap stepping at its edge
    h0 = ac.state().position_m[2]
    ac.set_command(accel_enu_mps2=(0.0, 0.0, 0.0))
    for _ in range(20):
        ac.run(120)
        s = ac.state()
        assert abs(s.position_m[2] - h0) < 2.0  # the altitude hold's tolerance in test_fdm_aircraft
        assert abs(math.hypot(*s.velocity_mps[:2]) - 149.0) < 1.0


@pytest.mark.parametrize(("name", "speed"), [("f16", 148.5), ("A4", 150.0), ("mq9", 100.0)])
def test_newton_trim_finds_jsbsims_trim_where_both_trim(name, speed):
    """Same six equations, same tolerances: the same trim, roll and lateral controls included.

    The trims can differ by what the tolerances leave: wdot 1e-3 ft/s^2 over dwdot/dalpha
    (about 300 ft/s^2/rad at these speeds) is 3e-6 rad; the bounds allow 30 times that.
    """
    ac = _make(name)
    _reset(ac, speed)
    f = ac._fdm
    ref = {
        p: f[p]
        for p in (
            "aero/alpha-rad",
            "fcs/throttle-cmd-norm[0]",
            "fcs/pitch-trim-cmd-norm",
            "attitude/phi-rad",
            "fcs/aileron-cmd-norm",
            "fcs/rudder-cmd-norm",
        )
    }
    f["pncag/engaged"] = 0.0
    th = ac.profile.throttle
    result = newton_trim(f, engines=th.engines, throttle_range=(th.cmd_min, th.cmd_max))
    assert result.converged and result.worst <= 1.0
    assert result.alpha_rad == pytest.approx(ref["aero/alpha-rad"], abs=1e-4)
    assert result.throttle == pytest.approx(ref["fcs/throttle-cmd-norm[0]"], abs=1e-3)
    assert result.pitch_trim == pytest.approx(ref["fcs/pitch-trim-cmd-norm"], abs=1e-3)
    assert result.phi_rad == pytest.approx(ref["attitude/phi-rad"], abs=1e-4)
    assert result.aileron == pytest.approx(ref["fcs/aileron-cmd-norm"], abs=1e-3)
    assert result.rudder == pytest.approx(ref["fcs/rudder-cmd-norm"], abs=1e-3)
    # the FDM is left in the trim found
    assert f["aero/alpha-rad"] == pytest.approx(result.alpha_rad, abs=1e-6)


def test_a_reused_fdm_trims_like_a_fresh_one_after_a_newton_trim():
    fresh = _make()
    _reset(fresh, 140.0)
    reused = _make()
    _reset(reused, 149.0)
    assert reused.trim_method == "newton"
    _reset(reused, 140.0)
    assert reused.trim_method == fresh.trim_method == "jsbsim"
    for prop in ("aero/alpha-rad", "fcs/throttle-cmd-norm[0]", "fcs/pitch-trim-cmd-norm", "attitude/phi-rad"):
        assert reused._fdm[prop] == fresh._fdm[prop]


def test_no_trim_below_the_stall_speed_names_both_trims():
    ac = _make()
    with pytest.raises(TrimError, match="JSBSim cannot trim f16 .*, nor can the Newton trim") as info:
        _reset(ac, 40.0)
    assert "40.0 m/s" in str(info.value) and "85-250 m/s" in str(info.value)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["f16", "A4", "mq9"])
def test_every_profile_trims_everywhere_inside_its_stated_envelope(name):
    """200 random points (fixed seed) inside each profile's [trim_envelope], and the f16's holes.

    Level flight at any heading and at two origins, as scripts/trim_sweep.py flies the full grid
    (which takes minutes per profile and counts 83 holes of JSBSim's trim on the f16, none after).
    """
    import numpy as np

    profile = load_profile(name)
    env = profile.trim_envelope
    rng = np.random.default_rng(20261217)
    points = [
        (rng.uniform(env.speed_min_mps, env.speed_max_mps), rng.uniform(env.altitude_min_m, env.altitude_max_m),
         rng.uniform(0.0, 2.0 * math.pi), (37.0, 127.0) if rng.random() < 0.5 else (13.5, 2.0))
        for _ in range(200)
    ]  # fmt: skip
    if name == "f16":  # holes of JSBSim's trim found by scripts/trim_sweep.py (the flap steps at 5 and 15 deg)
        points += [(149.0, 5490.0, math.pi / 2, (37.0, 127.0)), (130.5, 3000.0, 0.0, (37.0, 127.0)),
                   (87.5, 4500.0, 0.0, (13.5, 2.0)), (149.0, 5500.0, math.pi, (13.5, 2.0))]  # fmt: skip
    aircraft = {o: JSBSimAircraft(profile, frame=LocalFrame(*o)) for o in ((37.0, 127.0), (13.5, 2.0))}
    failed = []
    for v, h, psi, origin in points:
        try:
            aircraft[origin].reset(position_m=(0.0, 0.0, h), speed_mps=v, psi_rad=psi, gamma_rad=0.0)
        except TrimError as exc:
            failed.append(str(exc))
    assert failed == []
    if name == "f16":
        assert aircraft[(13.5, 2.0)].trim_method == "newton"  # the last hole needed the Newton trim
