"""The MVP baseline law: its velocity change on conflicts computed by hand, its logic, its scenario keys.

The closed forms are those of REFERENCE.md section 3 (Eby 1994; Hoekstra et al. 2002):
``t_cpa = -(d . v) / |v|^2``, ``d_cpa = d + v t_cpa``, ``dv = (f R_p - |d_cpa|) / t_cpa * d_cpa / |d_cpa|``.
"""

import math

import numpy as np
import pytest

from pncag_fdm.core.errors import ScenarioError
from pncag_fdm.evaluation.metrics import summarize
from pncag_fdm.guidance.mvp import MVP, MVPParams, predict, velocity_change
from pncag_fdm.guidance.types import AircraftState, Mode, Plane
from pncag_fdm.guidance.unequipped import Unequipped
from pncag_fdm.scenarios.loader import from_mapping
from pncag_fdm.sim.loop import run

H = 1500.0
GOAL = (1e6, 0.0, H)


def _own(vx=100.0, vy=0.0, vz=0.0, x=0.0, y=0.0, z=H):
    return AircraftState((x, y, z), (vx, vy, vz))


def test_head_on_velocity_change_by_hand():
    """Head-on at 100 m/s each from 10 km: t_cpa = 10000 / 200 = 50 s, d_cpa = 0 (a tie: to the right of the
    relative motion, south for an eastbound ownship), |dv| = f R_p / t_cpa = 1.05 * 1000 / 50 = 21 m/s."""
    p = MVPParams(safety_radius_m=1000.0, margin=1.05, time_constant_s=3.0)
    own, intr = _own(), AircraftState((10000.0, 0.0, H), (-100.0, 0.0, 0.0))
    pred = predict(own, intr)
    assert pred.t_cpa_s == 50.0 and pred.d_cpa_m == (0.0, 0.0, 0.0)
    assert velocity_change(own, intr, pred, Plane.HORIZONTAL, p) == pytest.approx((0.0, -21.0, 0.0), abs=1e-12)
    # the command closes the heading and speed errors of v + dv = (100, -21) with tau = 3 s
    cmd, mem = MVP(p, GOAL).step(own, [intr], MVP(p, GOAL).initial_memory(), 0.0)
    assert cmd.mode == Mode.AVOIDANCE and cmd.threat == 0 and cmd.plane == Plane.HORIZONTAL
    assert cmd.a_h_mps2 == pytest.approx(100.0 * -math.atan2(21.0, 100.0) / 3.0, rel=1e-12)
    assert cmd.a_along_mps2 == pytest.approx((math.hypot(100.0, 21.0) - 100.0) / 3.0, rel=1e-12)
    assert cmd.a_v_mps2 == 0.0
    assert [c.slot for c in mem.active] == [0]
    # dv moves the predicted CPA (nearly) to f R_p: |d x v'| / |v'| = 10000 * 21 / hypot(200, 21)
    assert 10000.0 * 21.0 / math.hypot(200.0, 21.0) == pytest.approx(1050.0, rel=0.006)


def test_crossing_velocity_change_by_hand():
    """Ownship east at 100 m/s from the origin, intruder north at 100 m/s from (5000, -5500):
    d = (-5000, 5500), v = (100, -100), t_cpa = 1.05e6 / 2e4 = 52.5 s, d_cpa = (250, 250), |d_cpa| = 353.553 m,
    dv = (1050 - 353.553) / 52.5 / sqrt(2) * (1, 1) = (9.38024, 9.38024) m/s."""
    p = MVPParams(safety_radius_m=1000.0, margin=1.05)
    own, intr = _own(), AircraftState((5000.0, -5500.0, H), (0.0, 100.0, 0.0))
    pred = predict(own, intr)
    assert pred.t_cpa_s == pytest.approx(52.5, rel=1e-15)
    assert pred.d_cpa_m[:2] == pytest.approx((250.0, 250.0), rel=1e-12)
    dv = velocity_change(own, intr, pred, Plane.HORIZONTAL, p)
    k = (1050.0 - math.hypot(250.0, 250.0)) / 52.5 / math.sqrt(2.0)
    assert k == pytest.approx(9.38024, rel=1e-5)
    assert dv == pytest.approx((k, k, 0.0), rel=1e-12)
    # heading only (speed off): the ownship turns to the heading of v + dv and keeps its speed
    cmd, _ = MVP(MVPParams(safety_radius_m=1000.0, speed=False), GOAL).step(own, [intr], MVP(p, GOAL).initial_memory())
    assert cmd.a_along_mps2 == 0.0
    assert cmd.a_h_mps2 == pytest.approx(100.0 * math.atan2(k, 100.0 + k) / 3.0, rel=1e-12)


def test_vertical_and_both_resolutions_by_hand():
    """The cylinder (R_p 1000 m, R_h 150 m): a co-altitude head-on at 200 m/s closing enters the circle at
    t_in = 50 - 1000 / 200 = 45 s; resolved vertically it climbs by f R_h / t_in = 157.5 / 45 = 3.5 m/s.
    With ``both``, 140 m below the intruder asks (157.5 - 140) / 45 = 0.389 m/s vertically against
    1050 / 50 = 21 m/s horizontally: the vertical, smaller change is chosen."""
    p = MVPParams(safety_radius_m=1000.0, safety_half_height_m=150.0, cylinder=True, directions="vertical")
    own, intr = _own(), AircraftState((10000.0, 0.0, H), (-100.0, 0.0, 0.0))
    pred = predict(own, intr)
    assert velocity_change(own, intr, pred, Plane.VERTICAL, p) == pytest.approx((0.0, 0.0, 3.5), rel=1e-12)
    cmd, mem = MVP(p, GOAL).step(own, [intr], MVP(p, GOAL).initial_memory(), 0.0)
    assert cmd.plane == Plane.VERTICAL and cmd.a_h_mps2 == 0.0 and cmd.a_along_mps2 == 0.0
    assert cmd.a_v_mps2 == pytest.approx(100.0 * math.atan2(3.5, 100.0) / 3.0, rel=1e-12)
    both = MVPParams(safety_radius_m=1000.0, safety_half_height_m=150.0, cylinder=True, directions="both")
    low = AircraftState((10000.0, 0.0, H + 140.0), (-100.0, 0.0, 0.0))
    cmd, _ = MVP(both, GOAL).step(own, [low], MVP(both, GOAL).initial_memory(), 0.0)
    assert cmd.plane == Plane.VERTICAL
    assert cmd.a_v_mps2 == pytest.approx(100.0 * -math.atan2((157.5 - 140.0) / 45.0, 100.0) / 3.0, rel=1e-12)
    # co-altitude, the CPA 990 m to the side: (1050 - 990) / 50 = 1.2 m/s horizontally against
    # 157.5 / (50 - sqrt(1000^2 - 990^2) / 200) = 3.195 m/s vertically: horizontal
    off = AircraftState((10000.0, 990.0, H), (-100.0, 0.0, 0.0))
    cmd, _ = MVP(both, GOAL).step(own, [off], MVP(both, GOAL).initial_memory(), 0.0)
    assert cmd.plane == Plane.HORIZONTAL


def test_no_conflict_flies_the_unequipped_navigation():
    """Beyond the look-ahead (the circle entered in 65 s), or a CPA outside R_p: navigation, the same command
    as unequipped."""
    p = MVPParams(safety_radius_m=1000.0, lookahead_s=60.0)
    own = _own(vy=5.0)
    for intr in (AircraftState((14000.0, 0.0, H), (-100.0, 0.0, 0.0)),  # t_in = 70 - 5 = 65 s
                 AircraftState((10000.0, 1500.0, H), (-100.0, 0.0, 0.0))):  # fmt: skip
        cmd, mem = MVP(p, GOAL).step(own, [intr], MVP(p, GOAL).initial_memory(), 0.0)
        ref, _ = Unequipped(GOAL, 3.0, vertical=False).step(own, [intr], None)
        assert cmd.mode == Mode.NAVIGATION and mem.active == ()
        assert (cmd.a_h_mps2, cmd.a_v_mps2, cmd.a_along_mps2) == (ref.a_h_mps2, ref.a_v_mps2, 0.0)


def test_the_resolution_is_held_until_the_intruder_is_past_and_a_lost_track_is_coasted():
    p = MVPParams(safety_radius_m=1000.0, threat_coast_s=2.0)
    law = MVP(p, GOAL)
    own, intr = _own(), AircraftState((10000.0, 0.0, H), (-100.0, 0.0, 0.0))
    _, mem = law.step(own, [intr], law.initial_memory(), 0.0)
    # a CPA now at f R_p is no conflict by the test, but the conflict stays active: the velocity is held
    resolved = AircraftState((10000.0, 1050.0 + 1e-6, H), (-100.0, 0.0, 0.0))
    cmd, mem2 = law.step(own, [resolved], mem, 0.1)
    # (1e-6 m beyond f R_p: dv = -1e-6 / 50 m/s, a command of about 1e-6 / 50 / 3 = 7e-9 m/s^2, back toward it)
    assert cmd.mode == Mode.AVOIDANCE and 0.0 < cmd.a_h_mps2 < 1e-8
    # a missing entry is coasted on its last estimate for threat_coast_s, then released
    cmd, mem3 = law.step(own, [None], mem2, 1.0)
    assert cmd.mode == Mode.AVOIDANCE and mem3.active[0].last_seen_t_s == 0.1
    cmd, mem4 = law.step(own, [None], mem3, 2.2)
    assert cmd.mode == Mode.NAVIGATION and mem4.active == ()
    # past: opening and outside R_p; then the speed returns to the nominal one (the speed was changed)
    behind = AircraftState((-1500.0, 0.0, H), (-100.0, 0.0, 0.0))
    assert mem2.recovering_speed
    cmd, mem5 = law.step(_own(vx=110.0), [behind], mem2, 0.2)
    assert cmd.mode == Mode.NAVIGATION and mem5.active == ()
    assert cmd.a_along_mps2 == pytest.approx((100.0 - 110.0) / 3.0)
    cmd, mem6 = law.step(_own(vx=100.01), [behind], mem5, 0.3)
    assert cmd.a_along_mps2 == 0.0 and not mem6.recovering_speed


def test_the_look_ahead_counts_to_the_loss_of_separation():
    """A slow overtake (12 m/s closing from 1800 m, 256 m miss): the CPA is 150 s away, beyond a 60 s
    look-ahead, but the circle of 1000 m is entered after (1800 - sqrt(1000^2 - 256^2)) / 12 = 69.4 s, so
    the conflict is caught at a 70 s look-ahead and not at 60 s."""
    own = _own(vx=116.0)
    intr = AircraftState((1800.0, 256.0, H), (104.0, 0.0, 0.0))
    for look, caught in ((60.0, False), (70.0, True)):
        p = MVPParams(safety_radius_m=1000.0, lookahead_s=look)
        cmd, _ = MVP(p, GOAL).step(own, [intr], MVP(p, GOAL).initial_memory(), 0.0)
        assert (cmd.mode == Mode.AVOIDANCE) == caught


def test_command_bound_and_speed_band():
    p = MVPParams(safety_radius_m=1000.0, max_accel_mps2=2.0, max_speed_change_fraction=0.05)
    own, intr = _own(), AircraftState((10000.0, 0.0, H), (-100.0, 0.0, 0.0))
    cmd, _ = MVP(p, GOAL).step(own, [intr], MVP(p, GOAL).initial_memory(), 0.0)
    assert math.sqrt(cmd.a_h_mps2**2 + cmd.a_v_mps2**2 + cmd.a_along_mps2**2) == pytest.approx(2.0)
    # the head-on asks hypot(100, 21) = 102.18 m/s; a 1 % speed band clips it to 101 m/s
    q = MVPParams(safety_radius_m=1000.0, max_speed_change_fraction=0.01)
    cmd, _ = MVP(q, GOAL).step(own, [intr], MVP(q, GOAL).initial_memory(), 0.0)
    assert cmd.a_along_mps2 == pytest.approx((101.0 - 100.0) / 3.0, rel=1e-12)
    with pytest.raises(ValueError, match="margin must be"):
        MVPParams(margin=0.9)
    with pytest.raises(ValueError, match="directions must be one of horizontal, vertical, both"):
        MVPParams(directions="up")


def _head_on(**mvp):
    return from_mapping(
        {
            "name": "mvp-head-on",
            "source": "test",
            "origin_lat_deg": 40.0,
            "origin_lon_deg": -75.0,
            "guidance": {"law": "2d", "safety_radius_m": 1000.0, "avoidance": "mvp"},
            "mvp": mvp,
            "ownship": {"position_m": [0, 0, H], "speed_mps": 100.0, "heading_deg": 90.0, "goal_m": [20000, 0, H]},
            "intruder": [{"position_m": [10000, 0, H], "speed_mps": 100.0, "heading_deg": 270.0}],
            "simulation": {"duration_s": 260.0},
        },
        where="<test>",
    )


def test_a_head_on_flown_on_the_point_mass_passes_at_the_enlarged_radius():
    """The law re-predicts the CPA at every update and steers it to f R_p, so the flown miss distance ends at
    f R_p = 1050 m to within the lag of one first-order step (tau 3 s against 50 s to CPA: < 1 %); it passes
    right (south), changes its speed and returns to the nominal speed and to the goal."""
    s = summarize(r := run(_head_on(), model="point-mass"))
    assert s["avoidance"] == "mvp" and not s["nmac"]
    assert s["min_horizontal_range_m"] == pytest.approx(1050.0, rel=0.01)
    c = r.columns
    assert c["own_y_m"].min() < -900.0 and c["own_y_m"].max() < 1e-9  # to the right of an eastbound ownship
    speed = np.hypot(c["own_vx_mps"], c["own_vy_mps"])
    assert speed.max() > 101.0  # the along-track channel flew the speed change
    assert s["reached_goal"]
    # heading only: the speed stays 100 m/s (the point mass holds |v| exactly with no along-track command)
    r2 = run(_head_on(speed=False), model="point-mass")
    assert np.ptp(np.hypot(r2.columns["own_vx_mps"], r2.columns["own_vy_mps"])) < 1e-9
    assert summarize(r2)["min_horizontal_range_m"] == pytest.approx(1050.0, rel=0.01)


def test_route_resume_returns_to_the_start_goal_line():
    direct, route = (run(_head_on(resume=k), model="point-mass").columns for k in ("direct", "route"))
    # 3 km before the goal, back on the line y = 0 (route) against still converging on the goal (direct)
    i = int(np.argmin(np.abs(route["own_x_m"] - 17000.0)))
    j = int(np.argmin(np.abs(direct["own_x_m"] - 17000.0)))
    assert abs(route["own_y_m"][i]) < 50.0 < abs(direct["own_y_m"][j])


def test_mvp_keys_are_checked():
    for key, value, expected in (
        ("margin", 0.9, "a number >= 1"),
        ("directions", "up", "one of"),
        ("max_speed_change_fraction", 1.0, r"a number in \[0, 1\)"),
        ("lookahead_s", -1.0, "a positive number"),
        ("typo", 1.0, "unknown key"),
    ):
        with pytest.raises(ScenarioError, match=rf"<test>: key 'mvp.{key}'.*{expected}"):
            _head_on(**{key: value})
    assert _head_on().mvp.directions == "horizontal"


@pytest.mark.slow
def test_a_head_on_flown_on_jsbsim_changes_heading_and_speed_and_keeps_clear():
    """On JSBSim the command goes through the heading loop and the autothrottle (along-track channel): the
    airspeed rises during the resolution and the f16 passes outside R_p (the autopilot's lag costs margin:
    f = 1.05 leaves 50 m for it)."""
    r = run(_head_on(), model="jsbsim")
    s = summarize(r)
    assert s["min_horizontal_range_m"] > 1000.0 and not s["nmac"]
    c = r.columns
    speed = np.sqrt(c["own_vx_mps"] ** 2 + c["own_vy_mps"] ** 2 + c["own_vz_mps"] ** 2)
    assert speed.max() > 101.0


def test_one_sided_never_pulls_a_miss_beyond_the_zone_back_to_it():
    """mvp.one_sided: a held conflict whose predicted miss is beyond f R. Head-on from 10 km (t_cpa 50 s) with
    the CPA 1500 m to the side, beyond f R_p = 1050 m: two-sided, dv = (1050 - 1500) / 50 = -9 m/s along the
    CPA's direction (toward the intruder's track); one-sided, zero. Vertically, 400 m above the intruder
    (t_in = 50 - sqrt(1000^2 - 0) / 200 = 45 s, the CPA on the track): two-sided (157.5 - 400) / 45 =
    -5.39 m/s (a descent toward it); one-sided, zero."""
    p = MVPParams(safety_radius_m=1000.0, safety_half_height_m=150.0, cylinder=True, margin=1.05)
    own = _own()
    wide = AircraftState((10000.0, -1500.0, H), (-100.0, 0.0, 0.0))
    pred = predict(own, wide)
    assert velocity_change(own, wide, pred, Plane.HORIZONTAL, p) == pytest.approx((0.0, -9.0, 0.0), abs=1e-12)
    assert velocity_change(own, wide, pred, Plane.HORIZONTAL, p, one_sided=True) == (0.0, 0.0, 0.0)
    below = AircraftState((10000.0, 0.0, H - 400.0), (-100.0, 0.0, 0.0))
    pred = predict(own, below)
    dz = velocity_change(own, below, pred, Plane.VERTICAL, p)[2]
    assert dz == pytest.approx((157.5 - 400.0) / 45.0, rel=1e-12)
    assert velocity_change(own, below, pred, Plane.VERTICAL, p, one_sided=True) == (0.0, 0.0, 0.0)
    # inside the edge both push out alike
    near = AircraftState((10000.0, -500.0, H), (-100.0, 0.0, 0.0))
    pred = predict(own, near)
    assert velocity_change(own, near, pred, Plane.HORIZONTAL, p, one_sided=True) == velocity_change(
        own, near, pred, Plane.HORIZONTAL, p
    )
    # the law: a conflict taken on a straight course (held active), then the intruder's CPA beyond f R_p: the
    # two-sided law turns back toward it, the one-sided one keeps its heading
    law2, law1 = MVP(p, GOAL), MVP(MVPParams(**{**_fields(p), "one_sided": True}), GOAL)
    close = AircraftState((10000.0, -200.0, H), (-100.0, 0.0, 0.0))
    for law in (law2, law1):
        _, mem = law.step(own, [close], law.initial_memory(), 0.0)
        assert [c.slot for c in mem.active] == [0]
        cmd, mem = law.step(own, [wide], mem, 0.05)
        assert cmd.mode == Mode.AVOIDANCE and [c.slot for c in mem.active] == [0]
        if law is law1:
            assert cmd.a_h_mps2 == 0.0 and cmd.a_v_mps2 == 0.0
        else:
            assert cmd.a_h_mps2 < 0.0  # toward the intruder's track, south of the ownship: a right turn


def _fields(p):
    import dataclasses

    return {f.name: getattr(p, f.name) for f in dataclasses.fields(p)}
