"""The uncertainty-aware law (pncag_fdm.guidance.uncertainty): each gate by a constructed geometry that the
paper's law, flying the same track as if it were the truth (``mode = "off"``), gets wrong.

Geometry: the ownship at the origin flying north at 150 m/s, intruders ahead flying south at 100 m/s, the
paper's region (R_p = 1000 m), so that each number below follows from the closest approach by hand.
"""

import dataclasses
import math

import numpy as np
import pytest

from pncag_fdm.core.state import AircraftState
from pncag_fdm.guidance import pncag2d
from pncag_fdm.guidance import uncertainty as unc
from pncag_fdm.guidance.law import PNCAG, GuidanceMemory, PNCAGParams
from pncag_fdm.guidance.mvp import MVP, MVPParams
from pncag_fdm.guidance.types import Mode, ThreatEstimate, coasted, constant_velocity_covariance

GOAL = (0.0, 40000.0, 5000.0)
OWN = AircraftState((0.0, 0.0, 5000.0), (0.0, 150.0, 0.0))
AWARE = unc.UncertaintyParams()
OFF = unc.UncertaintyParams(mode="off")


def _cov(sp=50.0, sv=2.0):
    """A diagonal covariance: horizontal position sigma ``sp`` m, velocity sigma ``sv`` m/s (vertical zero)."""
    d = (sp * sp, sp * sp, 0.0, sv * sv, sv * sv, 0.0)
    return tuple(tuple(d[i] if i == j else 0.0 for j in range(6)) for i in range(6))


def _track(x, y, vy=-100.0, vx=0.0, updates=20, cov=None):
    return ThreatEstimate((x, y, 5000.0), (vx, vy, 0.0), _cov() if cov is None else cov, updates, updates * 1.0)


def _law(u=AWARE, **kw):
    return PNCAG(PNCAGParams(uncertainty=u, **kw), GOAL)


def test_the_radius_grows_by_the_z_scored_miss_error_by_hand():
    """Head-on 12.5 km ahead, closing at 250 m/s: t_cpa = 50 s, the lever arm capped at inflation_horizon_s
    (30 s). Across the relative motion (east-west) sigma_p = 50 m, sigma_v = 2 m/s; z_v at 12.5 km (beyond
    5 nmi) is 1.0: growth = 1.5 * 50 + 1.0 * 2 * 30 = 135 m."""
    tr = _track(0.0, 12500.0)
    assert unc.lever_arm_s(AWARE, OWN, tr) == pytest.approx(30.0, rel=1e-12)
    assert unc.radius_inflation_m(AWARE, OWN, tr) == pytest.approx(135.0, rel=1e-12)
    assert unc.lever_arm_s(dataclasses.replace(AWARE, inflation_horizon_s=60.0), OWN, tr) == pytest.approx(50.0)
    # at 4630 m (2.5 nmi) z_v is halfway, 0.75; t_cpa = 18.52 s
    near = _track(0.0, 4630.0)
    assert unc.radius_inflation_m(AWARE, OWN, near) == pytest.approx(75.0 + 0.75 * 2.0 * 4630.0 / 250.0, rel=1e-9)
    # the truth, and a track with the law told to ignore its error, grow nothing
    assert unc.radius_inflation_m(AWARE, OWN, AircraftState(tr.position_m, tr.velocity_mps)) == 0.0
    assert unc.radius_inflation_m(OFF, OWN, tr) == 0.0
    # the cap
    big = _track(0.0, 12500.0, cov=_cov(2000.0, 50.0))
    assert unc.radius_inflation_m(AWARE, OWN, big) == AWARE.max_inflation_m


def test_the_grown_region_is_latched_for_the_avoidance():
    """The radius is taken with the threat; a worse track later does not grow it, a better one shrinks it."""
    law = _law()
    tr = _track(0.0, 12500.0, cov=_cov(200.0, 5.0))
    _, mem = law.step(OWN, [tr], GuidanceMemory(), t_s=0.0)
    _, mem = law.step(OWN, [tr], mem, t_s=3.0)  # persistent for 3 s: taken
    assert mem.mode == Mode.AVOIDANCE
    grown = 1000.0 + 1.5 * 200.0 + 1.0 * 5.0 * 30.0
    assert mem.radius_m == pytest.approx(grown, rel=1e-12)
    worse = dataclasses.replace(tr, covariance=_cov(400.0, 8.0))
    _, mem2 = law.step(OWN, [worse], mem, t_s=3.05)
    assert mem2.radius_m == mem.radius_m
    better = dataclasses.replace(tr, covariance=_cov(10.0, 0.1))
    _, mem3 = law.step(OWN, [better], mem2, t_s=3.1)
    assert mem3.radius_m == pytest.approx(1000.0 + unc.radius_inflation_m(AWARE, OWN, better), rel=1e-12)
    _, mem4 = law.step(OWN, [tr], mem3, t_s=3.15)
    assert mem4.radius_m == mem3.radius_m


def test_a_conflict_seen_once_is_not_taken_until_it_persists():
    """One update puts the track's relative velocity in the cone (miss 400 m), the next out of it (miss 1400 m):
    the paper's law enters avoidance on the first and stays until the intruder is past; the aware law waits
    persistence_s (2 s) and never enters."""
    noisy = _track(400.0, 12500.0)
    clear = _track(1400.0 + 400.0, 12500.0)
    cmd_off, mem_off = _law(OFF).step(OWN, [noisy], GuidanceMemory(), t_s=0.0)
    assert cmd_off.mode == Mode.AVOIDANCE
    assert _law(OFF).step(OWN, [clear], mem_off, t_s=0.05)[0].mode == Mode.AVOIDANCE  # kept: not past
    law = _law()
    cmd, mem = law.step(OWN, [noisy], GuidanceMemory(), t_s=0.0)
    assert cmd.mode == Mode.NAVIGATION and mem.pending == ((0, 0.0),)
    cmd, mem = law.step(OWN, [clear], mem, t_s=0.05)
    assert cmd.mode == Mode.NAVIGATION and mem.pending == ()
    # held from 0 s: taken at 2 s, not before
    _, m1 = law.step(OWN, [noisy], GuidanceMemory(), t_s=0.0)
    assert law.step(OWN, [noisy], m1, t_s=1.9)[0].mode == Mode.NAVIGATION
    assert law.step(OWN, [noisy], m1, t_s=2.0)[0].mode == Mode.AVOIDANCE


def test_a_young_track_is_not_taken_unless_the_conflict_is_urgent():
    """A track of 2 updates (two-point initiation) on a head-on at 50 s is not taken however long it persists;
    at 5 updates it is; at 20 s to go (under urgent_time_s, 25 s) it is taken at once, young or not."""
    law = _law()
    young = _track(0.0, 12500.0, updates=2)
    _, mem = law.step(OWN, [young], GuidanceMemory(), t_s=0.0)
    assert law.step(OWN, [young], mem, t_s=10.0)[0].mode == Mode.NAVIGATION
    assert law.step(OWN, [dataclasses.replace(young, updates=5)], mem, t_s=10.0)[0].mode == Mode.AVOIDANCE
    urgent = _track(0.0, 5000.0, updates=2)  # 20 s
    assert law.step(OWN, [urgent], GuidanceMemory(), t_s=0.0)[0].mode == Mode.AVOIDANCE
    # the truth knows no gate: taken at once (as the paper's law does)
    truth = AircraftState(young.position_m, young.velocity_mps)
    assert law.step(OWN, [truth], GuidanceMemory(), t_s=0.0)[0].mode == Mode.AVOIDANCE


def test_a_tracked_conflict_beyond_the_look_ahead_does_not_count():
    """Head-on at 20 km, closing at 250 m/s: 80 s to the closest approach, beyond the tracks' look-ahead (60
    s). The aware law neither takes it nor starts its persistence however long it holds; 15 km ahead (60 s)
    it counts, and is taken 2 s later. The paper's law on the same track, and the aware law on the truth,
    take it at once; a look-ahead of 100 s takes it after its persistence."""
    law = _law()
    far = _track(0.0, 20000.0)
    cmd, mem = law.step(OWN, [far], GuidanceMemory(), t_s=0.0)
    assert cmd.mode == Mode.NAVIGATION and mem.pending == ()
    cmd, mem = law.step(OWN, [far], mem, t_s=10.0)
    assert cmd.mode == Mode.NAVIGATION and mem.pending == ()
    at = _track(0.0, 15000.0)
    cmd, mem = law.step(OWN, [at], mem, t_s=11.0)
    assert cmd.mode == Mode.NAVIGATION and mem.pending == ((0, 11.0),)
    assert law.step(OWN, [at], mem, t_s=13.0)[0].mode == Mode.AVOIDANCE
    assert _law(OFF).step(OWN, [far], GuidanceMemory(), t_s=0.0)[0].mode == Mode.AVOIDANCE
    truth = AircraftState(far.position_m, far.velocity_mps)
    assert law.step(OWN, [truth], GuidanceMemory(), t_s=0.0)[0].mode == Mode.AVOIDANCE
    wide = _law(dataclasses.replace(AWARE, lookahead_s=100.0))
    _, m = wide.step(OWN, [far], GuidanceMemory(), t_s=0.0)
    assert m.pending == ((0, 0.0),) and wide.step(OWN, [far], m, t_s=2.0)[0].mode == Mode.AVOIDANCE


def test_a_far_tracked_conflict_counts_only_on_the_estimate_alone():
    """``far_lookahead_s`` 100 s: the head-on above, 20 km ahead (80 s, beyond the 60 s look-ahead), counts
    when the estimate itself is in conflict (a miss of 0) and is taken after its persistence. A miss of 1100 m
    is inside the grown radius (1000 + 1.5 * 50 + 1.0 * 2 * 30 = 1135 m) but outside the paper's 1000 m: it
    does not count that far out (a look-ahead of 100 s counts it), and counts at 60 s (15 km) as before. A far
    look-ahead of 70 s (< 80 s) counts nothing at 20 km."""
    far = dataclasses.replace(AWARE, far_lookahead_s=100.0)
    law = _law(far)
    _, mem = law.step(OWN, [_track(0.0, 20000.0)], GuidanceMemory(), t_s=0.0)
    assert mem.pending == ((0, 0.0),)
    assert law.step(OWN, [_track(0.0, 20000.0)], mem, t_s=2.0)[0].mode == Mode.AVOIDANCE
    grown_only = _track(1100.0, 20000.0)
    assert unc.radius_inflation_m(AWARE, OWN, grown_only) == pytest.approx(135.0, rel=1e-9)
    assert law.step(OWN, [grown_only], GuidanceMemory(), t_s=0.0)[1].pending == ()
    wide = _law(dataclasses.replace(AWARE, lookahead_s=100.0))
    assert wide.step(OWN, [grown_only], GuidanceMemory(), t_s=0.0)[1].pending == ((0, 0.0),)
    assert law.step(OWN, [_track(1100.0, 15000.0)], GuidanceMemory(), t_s=0.0)[1].pending == ((0, 0.0),)
    short = _law(dataclasses.replace(AWARE, far_lookahead_s=70.0))
    assert short.step(OWN, [_track(0.0, 20000.0)], GuidanceMemory(), t_s=0.0)[1].pending == ()


def test_a_tracked_threat_is_released_after_the_hysteresis_with_no_command_meanwhile():
    """Past (opening, outside the radius): the paper's law releases at once; the aware law holds the threat for
    release_s (5 s) flying straight (no avoidance command), releases it then, and a threat that closes again
    inside the hold is kept with its hold reset."""
    law = _law()
    tr = _track(0.0, 5000.0)
    _, mem = law.step(OWN, [tr], GuidanceMemory(), t_s=0.0)
    assert mem.mode == Mode.AVOIDANCE
    past_own = AircraftState((1500.0, 6000.0, 5000.0), (0.0, 150.0, 0.0))
    past = _track(0.0, 5500.0)
    assert _law(OFF).step(past_own, [past], dataclasses.replace(mem), t_s=10.0)[0].mode == Mode.NAVIGATION
    cmd, m2 = law.step(past_own, [past], mem, t_s=10.0)
    assert cmd.mode == Mode.AVOIDANCE and cmd.a_h_mps2 == 0.0 and cmd.a_v_mps2 == 0.0 and m2.past_since_s == 10.0
    cmd, m3 = law.step(past_own, [past], m2, t_s=14.9)
    assert cmd.mode == Mode.AVOIDANCE and m3.past_since_s == 10.0
    cmd, m4 = law.step(past_own, [past], m3, t_s=15.0)
    assert cmd.mode == Mode.NAVIGATION and m4.threat is None
    closing = _track(1500.0, 9000.0)  # ahead again, closing
    _, m5 = law.step(past_own, [closing], m3, t_s=14.9)
    assert m5.threat == 0 and math.isnan(m5.past_since_s)


def test_the_command_never_turns_the_relative_velocity_back_toward_the_intruder():
    """The threat taken on the right; the relative velocity then lies 0.3 rad right of the line of sight, outside
    the cone (lambda = asin(1135/10000) = 0.114 rad). The paper's law turns it back toward the cone's edge, that
    is toward the intruder (a positive, counter-clockwise command for a right-side avoidance); the aware law
    commands nothing."""
    law = _law()
    tr = _track(0.0, 12500.0)
    _, mem = law.step(OWN, [tr], GuidanceMemory(), t_s=0.0)
    _, mem = law.step(OWN, [tr], mem, t_s=2.0)
    assert mem.side == -1 and mem.mode == Mode.AVOIDANCE
    # the relative velocity 0.3 rad right of the LOS (north): ownship velocity (v_rel - v_T)
    vrel = 250.0
    own = AircraftState((0.0, 2500.0, 5000.0), (vrel * math.sin(0.3), vrel * math.cos(0.3) - 100.0, 0.0))
    cmd_off, _ = PNCAG(dataclasses.replace(law.params, uncertainty=OFF), GOAL).step(own, [tr], mem, t_s=2.05)
    assert cmd_off.a_h_mps2 > 0.0
    g = pncag2d.geometry_2d(own, tr)
    assert -g.relative_bearing_rad > g.cone_half_angle(mem.radius_m)
    cmd, _ = law.step(own, [tr], mem, t_s=2.05)
    assert cmd.mode == Mode.AVOIDANCE and cmd.a_h_mps2 == 0.0


def test_the_command_on_a_track_is_bounded_by_the_airframe():
    """Late, 1.6 km from a 1000 m region closing at 250 m/s: the paper's law (Eq. 1, its tan(lambda) gain) asks
    for more than three times the bound; on a track the aware law's command is bounded by g sqrt(3) =
    16.99 m/s^2, the direction kept."""
    tr = _track(150.0, 1600.0, updates=20, cov=_cov(1.0, 0.01))
    own = OWN
    cmd_off, _ = _law(OFF).step(own, [tr], GuidanceMemory(), t_s=0.0)
    assert abs(cmd_off.a_h_mps2) > 3.0 * unc.DEFAULT_MAX_ACCEL_MPS2
    cmd, _ = _law().step(own, [tr], GuidanceMemory(), t_s=0.0)
    assert abs(cmd.a_h_mps2) == pytest.approx(unc.DEFAULT_MAX_ACCEL_MPS2, rel=1e-12)
    assert math.copysign(1.0, cmd.a_h_mps2) == math.copysign(1.0, cmd_off.a_h_mps2)
    assert unc.DEFAULT_MAX_ACCEL_MPS2 == pytest.approx(9.80665 * math.sqrt(2.0**2 - 1.0), abs=0.005)


def test_a_miss_within_the_tracks_error_is_a_tie_broken_to_the_right():
    """The intruder's track 30 m east of the ownship's path, 12.5 km ahead: the relative velocity passes 30 m to
    its left, so the paper's law (by the sign of the bearing) turns left, across the intruder's path if the
    truth is the other side. sigma_m = hypot(50, 2 * 30) = 78 m (the lever arm capped at 30 s), z_p sigma_m =
    117 m > 30 m (``side_z_score`` 1.5): a tie, right."""
    tr = _track(30.0, 12500.0)
    _, m_off = _law(OFF).step(OWN, [tr], GuidanceMemory(), t_s=0.0)
    assert m_off.side == +1
    law = _law()
    _, mem = law.step(OWN, [tr], GuidanceMemory(), t_s=0.0)
    _, mem = law.step(OWN, [tr], mem, t_s=2.0)
    assert mem.side == -1
    # a miss well beyond the error keeps its side
    wide = _track(400.0, 12500.0)
    _, mem = law.step(OWN, [wide], GuidanceMemory(), t_s=0.0)
    _, mem = law.step(OWN, [wide], mem, t_s=2.0)
    assert mem.side == +1
    # the tie's width is side_z_score: at 0.3 (0.3 * 78 = 23 m < 30 m) the 30 m miss keeps its side, at 0.5 not
    for z, side in ((0.3, +1), (0.5, -1)):
        law = _law(dataclasses.replace(AWARE, side_z_score=z))
        _, mem = law.step(OWN, [tr], GuidanceMemory(), t_s=0.0)
        assert law.step(OWN, [tr], mem, t_s=2.0)[1].side == side


def test_a_latched_side_is_reversed_only_by_a_miss_beyond_the_reversal_threshold():
    """The tie of the test above turns right (-1). The next update puts the track 400 m east: the miss is 400 m
    on the left, beyond ``reversal_z_score`` (2) times sigma_m (78 m, as above): with ``reversal`` the side is
    reversed to the left, without it the side stays latched; a miss 100 m on the left (under 2 * 78 = 156 m)
    reverses nothing, nor does a miss on the kept side."""
    for reversal, x, side in ((False, 400.0, -1), (True, 400.0, +1), (True, 100.0, -1), (True, -400.0, -1)):
        law = _law(dataclasses.replace(AWARE, reversal=reversal))
        _, mem = law.step(OWN, [_track(30.0, 12500.0)], GuidanceMemory(), t_s=0.0)
        _, mem = law.step(OWN, [_track(30.0, 12500.0)], mem, t_s=2.0)
        assert mem.side == -1
        cmd, mem = law.step(OWN, [_track(x, 12250.0)], mem, t_s=3.0)
        assert mem.threat == 0 and mem.side == side, (reversal, x)
        assert cmd.side == side and cmd.a_h_mps2 * side > 0.0  # turning to the side flown
    # the threshold is reversal_z_score: at 6 (6 * 78 = 468 m > 400 m) the 400 m miss reverses nothing
    law = _law(dataclasses.replace(AWARE, reversal=True, reversal_z_score=6.0))
    _, mem = law.step(OWN, [_track(30.0, 12500.0)], GuidanceMemory(), t_s=0.0)
    _, mem = law.step(OWN, [_track(30.0, 12500.0)], mem, t_s=2.0)
    assert law.step(OWN, [_track(400.0, 12250.0)], mem, t_s=3.0)[1].side == -1


def test_on_the_truth_the_aware_law_is_the_paper_law():
    """The aware law on plain states (perfect information) gives the paper's law's commands and memories, on
    random conflicts and through whole avoidances (the bit-identity of the paper cases rests on it)."""
    rng = np.random.default_rng(22)
    aware, off = _law(), _law(OFF)
    for _ in range(300):
        x, y = rng.uniform(-3000, 3000), rng.uniform(2000, 15000)
        vx, vy = rng.uniform(-60, 60), rng.uniform(-150, 0)
        intr = AircraftState((x, y, 5000.0), (vx, vy, 0.0))
        ma, mo = GuidanceMemory(), GuidanceMemory()
        for k in range(3):
            t = 0.5 * k
            ca, ma = aware.step(OWN, [intr], ma, t_s=t)
            co, mo = off.step(OWN, [intr], mo, t_s=t)
            assert ca == co and ma == mo


def test_a_coasted_track_keeps_its_covariance_carried_by_the_motion():
    """coasted() of a ThreatEstimate is a ThreatEstimate with F P F' (constant velocity) and its age grown."""
    rng = np.random.default_rng(3)
    a = rng.normal(size=(6, 6))
    p = a @ a.T
    tr = ThreatEstimate((0.0, 0.0, 0.0), (10.0, 0.0, 0.0), tuple(map(tuple, p)), 7, 3.0)
    c = coasted(tr, 1.0, 3.5)
    f = np.eye(6)
    f[:3, 3:] = 2.5 * np.eye(3)
    assert isinstance(c, ThreatEstimate) and c.updates == 7 and c.age_s == 5.5
    assert np.allclose(np.array(c.covariance), f @ p @ f.T, rtol=1e-12, atol=1e-12)
    assert c.position_m == (25.0, 0.0, 0.0)
    assert np.allclose(np.array(constant_velocity_covariance(tuple(map(tuple, p)), 0.0)), p, rtol=0, atol=0)


def test_mvp_grows_its_zone_by_the_same_error():
    """Head-on with the track's miss 1100 m east (outside f R_p = 1050 m): plain MVP sees no conflict; with the
    track's error (growth 135 m) the zone is 1135 m (x f), it resolves, and the conflict keeps its growth."""
    p = MVPParams(safety_radius_m=1000.0, margin=1.05, lookahead_s=120.0)
    tr = _track(1100.0, 12500.0)
    own = OWN
    plain = MVP(dataclasses.replace(p, uncertainty=OFF), GOAL)
    assert plain.step(own, [tr], plain.initial_memory(), 0.0)[0].mode == Mode.NAVIGATION
    law = MVP(p, GOAL)
    cmd, mem = law.step(own, [tr], law.initial_memory(), 0.0)
    assert cmd.mode == Mode.AVOIDANCE
    grown = unc.radius_inflation_m(AWARE, own, tr)
    assert mem.active[0].grown_m == (pytest.approx(grown, rel=1e-12), 0.0)
    assert grown == pytest.approx(1.5 * 50.0 + 1.0 * 2.0 * 30.0, rel=1e-9)
    # latched: a worse track does not grow it, a better one shrinks it
    worse = dataclasses.replace(tr, covariance=_cov(300.0, 10.0))
    _, mem2 = law.step(own, [worse], mem, 0.05)
    assert mem2.active[0].grown_m == mem.active[0].grown_m
    better = dataclasses.replace(tr, covariance=_cov(10.0, 0.5))
    _, mem3 = law.step(own, [better], mem2, 0.1)
    assert mem3.active[0].grown_m[0] == pytest.approx(1.5 * 10.0 + 1.0 * 0.5 * 30.0, rel=1e-9)


def test_the_keys_are_checked():
    with pytest.raises(ValueError, match="mode"):
        unc.UncertaintyParams(mode="maybe")
    with pytest.raises(ValueError, match="velocity_z_score_max"):
        unc.UncertaintyParams(velocity_z_score_min=1.0, velocity_z_score_max=0.5)
    with pytest.raises(ValueError, match="persistence_s"):
        unc.UncertaintyParams(persistence_s=-1.0)


def test_a_conflict_the_track_cannot_tell_from_a_wide_miss_waits_for_a_better_track():
    """A mature, persistent conflict whose track is too uncertain (growth 1.5 * 400 + 1.0 * 20 * 30 = 1200 m,
    above max_inflation_m = 1000 m; a young track's velocity far away) is not taken: the paper's law would
    turn for a miss it cannot know. With a better track (growth 135 m) it is; 20 s from the closest approach
    (under urgent_time_s) it is taken at once, its growth capped."""
    law = _law()
    vague = _track(2000.0, 12500.0, cov=_cov(400.0, 20.0))
    assert unc.radius_growth_m(AWARE, OWN, vague) == pytest.approx(1200.0, rel=1e-12)
    _, mem = law.step(OWN, [vague], GuidanceMemory(), t_s=0.0)
    assert law.step(OWN, [vague], mem, t_s=5.0)[0].mode == Mode.NAVIGATION
    assert _law(OFF).step(OWN, [_track(900.0, 12500.0)], GuidanceMemory(), t_s=0.0)[0].mode == Mode.AVOIDANCE
    sharp = _track(900.0, 12500.0)
    _, m2 = law.step(OWN, [sharp], GuidanceMemory(), t_s=0.0)
    assert law.step(OWN, [sharp], m2, t_s=2.0)[0].mode == Mode.AVOIDANCE
    urgent = _track(1500.0, 5000.0, cov=_cov(400.0, 40.0))
    cmd, m3 = law.step(OWN, [urgent], GuidanceMemory(), t_s=0.0)
    assert cmd.mode == Mode.AVOIDANCE and m3.radius_m == 1000.0 + AWARE.max_inflation_m


def _first_loss_sampled(r, u, radius, half, horizon, dt, t_end):
    """The first sample of straight relative motion ``r - u t`` at which metrics' own modified-tau test holds
    with ``radius`` as DMOD (and no HMD test), ``horizon`` as TAUMOD and ``half`` as ZTHR (None: never)."""
    from pncag_fdm.evaluation.metrics import WellClear, loss_of_well_clear

    t = np.arange(0.0, t_end, dt)
    s = np.asarray(r)[:, None] - np.asarray(u)[:, None] * t
    sdot = -np.asarray(u)[:, None] * np.ones_like(t)
    lost = loss_of_well_clear(s[0], s[1], sdot[0], sdot[1], s[2], WellClear("probe", radius, half, 1e12, horizon))
    return float(t[np.argmax(lost)]) if lost.any() else None


@pytest.mark.parametrize("vertical", [False, True])
def test_the_time_to_loss_is_the_first_loss_of_the_modified_tau_test_on_random_straight_motion(vertical):
    """time_to_loss_s against metrics.loss_of_well_clear (the campaign's DO-365 test, here with the protected
    radius as DMOD, the horizon as TAUMOD, no HMD* test) sampled every 0.01 s along the straight motion, on
    400 random states (relative speeds of 20 to 300 m/s, closest approaches from 20 s past to 150 s ahead,
    misses to 3 km; 3D: vertical rates to 20 m/s, altitude differences at the closest approach to 400 m):
    the sampled first loss is the first sample at or after the computed time (so within 0.01 s), none is
    sampled where it says inf, and just after a finite time the test holds."""
    from pncag_fdm.evaluation.metrics import WellClear, loss_of_well_clear

    rng = np.random.default_rng(20261224)
    dt, t_end, finite = 0.01, 400.0, 0
    for _ in range(400):
        # a relative velocity, a time to the closest approach (negative: passed) and a miss across the motion
        speed, course, t_c = rng.uniform(20.0, 300.0), rng.uniform(-np.pi, np.pi), rng.uniform(-20.0, 150.0)
        miss = rng.uniform(-3000.0, 3000.0)
        uz = rng.uniform(-20.0, 20.0) if vertical else 0.0
        u = [speed * math.cos(course), speed * math.sin(course), uz]
        r = [u[0] * t_c - miss * math.sin(course), u[1] * t_c + miss * math.cos(course),
             (rng.uniform(-400.0, 400.0) + uz * t_c) if vertical else 0.0]  # fmt: skip
        radius, half, horizon = rng.uniform(500.0, 2500.0), rng.uniform(100.0, 300.0), rng.choice([0.0, 40.0])
        t = unc.time_to_loss_s(*r, *u, radius, half, horizon, vertical)
        sampled = _first_loss_sampled(r, u, radius, half if vertical else 1e12, horizon, dt, t_end)
        if math.isinf(t) or t >= t_end:
            assert sampled is None or t >= t_end
            continue
        finite += 1
        s = np.asarray(r) - np.asarray(u) * (t + 1e-6)
        assert loss_of_well_clear(s[0], s[1], -u[0], -u[1], s[2] if vertical else 0.0,
                                  WellClear("probe", radius, half, 1e12, horizon))  # fmt: skip
        if sampled is not None:  # an overlap shorter than a sample may fall between two
            assert t - 1e-9 <= sampled < t + dt + 1e-9
    assert finite > 50  # the draw holds losses to check, not only misses


def test_the_time_to_loss_by_hand():
    """Along a straight line closing at ``u`` the test ``s^2 - T u s <= R^2`` holds from the range
    ``s* = T u / 2 + sqrt((T u / 2)^2 + R^2)``: 5 km ahead closing at 50 m/s, ``R`` 1341.12 m, ``T`` 40 s,
    ``s*`` = 2672.9 m, 46.54 s; with ``T`` = 0 the circle's entry, (5000 - 1341.12) / 50 = 73.18 s. Above or
    below by more than the half height and closing vertically, the later of the two entries; apart, inf."""
    s_star = 1000.0 + math.sqrt(1000.0**2 + 1341.12**2)
    assert unc.time_to_loss_s(0.0, 5000.0, 0.0, 0.0, 50.0, 0.0, 1341.12, 150.0, 40.0, False) == pytest.approx(
        (5000.0 - s_star) / 50.0, rel=1e-12
    )
    assert unc.time_to_loss_s(0.0, 5000.0, 0.0, 0.0, 50.0, 0.0, 1341.12, 150.0, 0.0, False) == pytest.approx(
        (5000.0 - 1341.12) / 50.0, rel=1e-12
    )
    # 600 m above, closing vertically at 5 m/s: inside the half height (150 m) from 90 s, after the circle
    assert unc.time_to_loss_s(0.0, 5000.0, 600.0, 0.0, 50.0, 5.0, 1341.12, 150.0, 0.0, True) == pytest.approx(90.0)
    assert unc.time_to_loss_s(0.0, 5000.0, 600.0, 0.0, 50.0, -5.0, 1341.12, 150.0, 0.0, True) == math.inf
    # the vertical entry after the horizontal exit (the circle is crossed by 126.8 s): no loss
    assert unc.time_to_loss_s(0.0, 5000.0, 1500.0, 0.0, 50.0, 10.0, 1341.12, 150.0, 0.0, True) == math.inf
    assert unc.time_to_loss_s(0.0, -5000.0, 0.0, 0.0, 50.0, 0.0, 1341.12, 150.0, 40.0, False) == math.inf  # opening


def test_the_tracks_look_ahead_may_count_to_the_predicted_loss():
    """``lookahead_to = "loss"`` (look-ahead 20 s) in the ``do365`` region (R 1341.12 m, horizon 40 s): an
    intruder overtaken at 50 m/s 3.5 km ahead is 70 s from the closest approach, beyond a look-ahead of 60 s
    to it, but (3500 - 2672.9) / 50 = 16.5 s from the predicted loss: counted, and taken after its
    persistence. 5 km ahead (46.5 s to the loss) it does not count. A head-on at 250 m/s 15 km ahead is 60 s
    from the closest approach and (15000 - 10176.7) / 250 = 19.3 s from the loss: counted both ways. The
    urgency still counts to the closest approach: a young track (2 updates) 16.5 s from the loss is not taken
    at once, 1.2 km ahead (24 s from the closest approach) it is."""
    loss = dataclasses.replace(AWARE, lookahead_to="loss", lookahead_s=20.0)
    cpa = dataclasses.replace(AWARE, lookahead_s=60.0)
    kw = {"region": "do365", "region_margin": 0.1}

    def pending(u, tr):
        return _law(u, **kw).step(OWN, [tr], GuidanceMemory(), t_s=0.0)[1].pending

    slow = _track(0.0, 3500.0, vy=100.0, cov=_cov(5.0, 0.1))
    assert pending(loss, slow) == ((0, 0.0),) and pending(cpa, slow) == ()
    law = _law(loss, **kw)
    _, mem = law.step(OWN, [slow], GuidanceMemory(), t_s=0.0)
    assert law.step(OWN, [slow], mem, t_s=2.0)[0].mode == Mode.AVOIDANCE
    assert pending(loss, _track(0.0, 5000.0, vy=100.0, cov=_cov(5.0, 0.1))) == ()
    head_on = _track(0.0, 15000.0, cov=_cov(5.0, 0.1))
    assert pending(loss, head_on) == ((0, 0.0),) and pending(cpa, head_on) == ((0, 0.0),)
    young = _track(0.0, 3500.0, vy=100.0, cov=_cov(5.0, 0.1), updates=2)
    assert law.step(OWN, [young], GuidanceMemory(), t_s=0.0)[0].mode == Mode.NAVIGATION
    lost = dataclasses.replace(young, position_m=(0.0, 1200.0, 5000.0))
    assert law.step(OWN, [lost], GuidanceMemory(), t_s=0.0)[0].mode == Mode.AVOIDANCE
    with pytest.raises(ValueError, match="lookahead_to"):
        unc.UncertaintyParams(lookahead_to="tcpa")
