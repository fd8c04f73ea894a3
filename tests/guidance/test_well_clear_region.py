"""The PNCAG law's well-clear regions (guidance.region = "do365", "f3442"): their derivation and boundaries.

The derivation (:func:`pncag_fdm.guidance.pncag2d.well_clear_gain`): Eq. (1) times ``t_go / (t_go - T)``
drives the angle ``eps`` of the relative velocity from the collision avoidance vector as
``eps_0 (t_go0 / t_go) ((t_go - T) / (t_go0 - T))^N``, which is the paper's ``eps_0 (t_go / t_go0)^(N-1)``
at ``T = 0``. The region's boundary is DO-365's horizontal well clear (with HMD* = DMOD) as the metrics
test it (:func:`pncag_fdm.evaluation.metrics.loss_of_well_clear`).
"""

import math

import numpy as np
import pytest

from pncag_fdm.core.errors import ScenarioError
from pncag_fdm.core.standards import DO365, F3442
from pncag_fdm.evaluation.metrics import loss_of_well_clear, summarize
from pncag_fdm.guidance import pncag2d
from pncag_fdm.guidance.law import PNCAGParams
from pncag_fdm.guidance.types import AircraftState
from pncag_fdm.scenarios.loader import from_mapping
from pncag_fdm.sim.loop import run

R_W = 1.1 * DO365.hmd_star_m  # the region's radius at the default margin, m


def _scenario(region, intruder, *, duration_s=90.0, law="2d", **guidance):
    return from_mapping(
        {
            "name": "wc", "source": "test", "origin_lat_deg": 40.0, "origin_lon_deg": -75.0,
            "ownship": {"position_m": [0.0, 0.0, 1500.0], "speed_mps": 100.0, "heading_deg": 90.0,
                        "goal_m": [40000.0, 0.0, 1500.0]},
            "intruder": [{"name": "a", **intruder}],
            "guidance": {"law": law, "safety_radius_m": R_W, "rate_hz": 20.0, "region": region, **guidance},
            "simulation": {"dt_s": 0.01, "duration_s": duration_s},
        },
        where="test",
    )  # fmt: skip


@pytest.mark.parametrize(("region", "horizon_s"), [("paper", 0.0), ("do365", DO365.taumod_s + 5.0)])
def test_the_angle_to_the_avoidance_vector_follows_the_linear_solution(region, horizon_s):
    """A stationary intruder (|v_rel| constant, the linearization's assumption), eps_0 = 0.03 rad: the flown
    angle follows the solution to 1 % until 10 s before the horizon (the linearization's own error is of order
    eps_0 = 3 % at most, 0.4 % measured; nearer the horizon the angle is under 1e-4 rad and the 20 Hz update's
    lag, not the law, sets its last digits), and with the region it is under 1e-4 rad 5 s before the horizon."""
    y = -10000.0 * math.tan(math.asin(R_W / 10000.0) - 0.03)
    result = run(_scenario(region, {"position_m": [10000.0, y, 1500.0], "speed_mps": 0.0, "heading_deg": 0.0}),
                 model="point-mass", avoidance="pncag")  # fmt: skip
    c = result.columns
    rx, ry = c["int0_x_m"] - c["own_x_m"], c["int0_y_m"] - c["own_y_m"]
    r, v = np.hypot(rx, ry), np.hypot(c["own_vx_mps"], c["own_vy_mps"])
    eps = np.arctan2(c["own_vy_mps"], c["own_vx_mps"]) - (np.arctan2(ry, rx) + np.arcsin(R_W / r))
    t_go = np.sqrt(r * r - R_W * R_W) / v
    n = 3.0
    predicted = eps[0] * (t_go[0] / t_go) * ((t_go - horizon_s) / (t_go[0] - horizon_s)) ** n
    big = t_go > horizon_s + 10.0
    assert big.sum() > 1000
    assert np.max(np.abs(eps[big] / predicted[big] - 1.0)) < 0.01
    if horizon_s > 0.0:
        at_horizon = np.argmin(np.abs(t_go - (horizon_s + 5.0)))
        assert abs(eps[at_horizon]) < 1e-4 < abs(eps[0]) / 100.0
    else:  # the paper's law still has (45 / t_go0)^2 of the angle left there
        at = np.argmin(np.abs(t_go - 45.0))
        assert abs(eps[at]) == pytest.approx(abs(eps[0]) * (45.0 / t_go[0]) ** 2, rel=0.01)


def test_head_on_the_paper_region_loses_do365_well_clear_and_the_well_clear_region_keeps_it():
    """Head-on at 200 m/s closing from 12 km (t_go0 about 60 s): the paper's law meets the cone's edge only at
    the circle and still has (40/60)^2 of the angle at the modified-tau horizon, a projected miss under HMD*;
    with the region the edge is met by the horizon."""
    intruder = {"position_m": [12000.0, 0.0, 1500.0], "speed_mps": 100.0, "heading_deg": 270.0}
    out = {}
    for region in ("paper", "do365"):
        s = summarize(run(_scenario(region, intruder), model="point-mass", avoidance="pncag"))
        out[region] = s
        assert s["hmd_m"] >= R_W * (1.0 - 1e-3)  # both pass the circle (the paper's law, at it)
    assert out["paper"]["lowc_do365"] and not out["do365"]["lowc_do365"]
    # the earlier manoeuvre is the larger one (3.4 m/s^2 against 1.1), and stays under half a g here
    assert out["paper"]["max_accel_cmd_avoidance_mps2"] < out["do365"]["max_accel_cmd_avoidance_mps2"] < 0.5 * 9.80665


def test_the_regions_boundary_is_do365_horizontal_well_clear_on_random_states():
    """With no margin the region's conflict test (the cone of the HMD* circle, closing) says exactly whether
    the straight relative motion loses DO-365 well clear (co-altitude), by the metrics' own test along it."""
    rng = np.random.default_rng(365)
    agree = checked = 0
    for _ in range(2000):
        r = rng.uniform(1.05, 8.0) * DO365.dmod_m
        phi = rng.uniform(-math.pi, math.pi)
        speed = rng.uniform(10.0, 300.0)
        psi = rng.uniform(-math.pi, math.pi)
        own = AircraftState((0.0, 0.0, 1000.0), (speed * math.cos(psi), speed * math.sin(psi), 0.0))
        intr = AircraftState((r * math.cos(phi), r * math.sin(phi), 1000.0), (0.0, 0.0, 0.0))
        g = pncag2d.geometry_2d(own, intr)
        hmd = abs(g.rx_m * g.vry_mps - g.ry_m * g.vrx_mps) / g.v_rel_mps
        if abs(hmd - DO365.hmd_star_m) < 1e-6 * DO365.hmd_star_m:
            continue  # on the boundary: the cone is open, the standard's test inclusive
        t_cpa = max(0.0, (g.rx_m * g.vrx_mps + g.ry_m * g.vry_mps) / g.v_rel_mps**2)
        t = np.concatenate((np.linspace(0.0, 2.0 * t_cpa + 1.0, 4001), [t_cpa]))
        sx, sy = g.rx_m - g.vrx_mps * t, g.ry_m - g.vry_mps * t  # intruder minus ownship along the motion
        lost = loss_of_well_clear(sx, sy, -g.vrx_mps + 0.0 * t, -g.vry_mps + 0.0 * t, 0.0 * t, DO365).any()
        checked += 1
        agree += pncag2d.in_obstacle_cone(g, DO365.hmd_star_m) == lost
    assert checked > 1900 and agree == checked


def test_the_region_is_refused_where_it_is_not_built():
    with pytest.raises(ValueError, match="region must be one of"):
        PNCAGParams(region="daa")
    with pytest.raises(ValueError, match="region_margin"):
        PNCAGParams(region="do365", region_margin=-0.1)
    with pytest.raises(ScenarioError, match="guidance.region"):
        _scenario("daa", {"position_m": [16000.0, 0.0, 1500.0], "speed_mps": 100.0, "heading_deg": 270.0})
    assert PNCAGParams().protected_radius_m == PNCAGParams().safety_radius_m and PNCAGParams().horizon_s == 0.0
    p = PNCAGParams(region="do365", region_margin=0.2, region_time_margin_s=3.0)
    assert p.protected_radius_m == pytest.approx(1.2 * 4000.0 * 0.3048) and p.horizon_s == 38.0
    # 3D: the cylinder of (1 + m) HMD* and (1 + m) ZTHR (450 ft), DO-365's table 2-20
    p3 = PNCAGParams(law="3d", region="do365", region_margin=0.1)
    assert p3.protected_half_height_m == pytest.approx(1.1 * 450.0 * 0.3048, rel=1e-12)
    assert PNCAGParams(law="3d").protected_half_height_m == PNCAGParams(law="3d").safety_half_height_m


def _head_on_3d(region, dz_m, *, radius_m=1341.0, half_m=151.0):
    """Head-on at 100 m/s each from 16 km (CPA at 80 s), the intruder ``dz_m`` above: the campaign's cylinder."""
    return from_mapping(
        {
            "name": "wc3", "source": "test", "origin_lat_deg": 40.0, "origin_lon_deg": -75.0,
            "ownship": {"position_m": [0.0, 0.0, 1500.0], "speed_mps": 100.0, "heading_deg": 90.0,
                        "goal_m": [40000.0, 0.0, 1500.0]},
            "intruder": [{"name": "a", "position_m": [16000.0, 0.0, 1500.0 + dz_m], "speed_mps": 100.0,
                          "heading_deg": 270.0}],
            "guidance": {"law": "3d", "safety_radius_m": radius_m, "safety_half_height_m": half_m,
                         "altitude_min_m": 0.0, "altitude_max_m": 10000.0, "rate_hz": 20.0, "region": region},
            "simulation": {"dt_s": 0.01, "duration_s": 120.0},
        },
        where="test",
    )  # fmt: skip


@pytest.mark.parametrize("dz_m", [-60.0, 40.0])
def test_the_3d_law_reaches_the_height_before_the_modified_tau_horizon(dz_m):
    """Head-on with the intruder a little above or below. The paper's region (a 1341 m, 151 m cylinder, the
    campaign's) is reached at its front edge: the law passes over or under at about 151 m but loses DO-365 well
    clear (the vertical separation is still under ZTHR = 137 m when the modified tau falls under 35 s). With the
    well-clear region the cylinder of 1.1 HMD* and 1.1 ZTHR is swept TAUMOD + 5 s toward the ownship: the height
    is there before the horizontal test starts, and well clear is kept (the metrics' own DO-365 test)."""
    paper = summarize(run(_head_on_3d("paper", dz_m), model="point-mass", avoidance="pncag"))
    assert paper["lowc_do365"] and not paper["nmac"]
    wc = run(_head_on_3d("do365", dz_m), model="point-mass", avoidance="pncag")
    s = summarize(wc)
    assert not s["lowc_do365"] and not s["nmac"]
    c = wc.columns
    # the avoidance was vertical, over a head-on below and under one above, and its height reached: at the
    # closest approach the vertical separation is at least the cylinder's half height (to the hold's 1 %)
    dz = c["own_z_m"] - c["int0_z_m"]
    k = int(np.argmin(np.hypot(c["int0_x_m"] - c["own_x_m"], c["int0_y_m"] - c["own_y_m"])))
    assert math.copysign(1.0, dz[k]) == -math.copysign(1.0, dz_m)
    assert abs(dz[k]) >= 0.99 * 1.1 * DO365.zthr_m
    # it was there 35 s before the closest approach
    t = c["t_s"]
    k35 = int(np.argmin(np.abs(t - (t[k] - DO365.taumod_s))))
    assert abs(dz[k35]) >= 0.99 * 1.1 * DO365.zthr_m


def test_the_3d_swept_region_is_the_paper_law_without_a_horizon():
    """horizon_s = 0 flies the paper's 3D law: the commands of the lean and full evaluations, with and without
    the field, agree on random geometries (the rows of the paper cases rest on it)."""
    from pncag_fdm.guidance import pncag3d

    rng = np.random.default_rng(5)
    base = pncag3d.PNCAG3DParams(navigation_constant=3.0, safety_radius_m=1341.0, safety_half_height_m=151.0)
    swept = pncag3d.PNCAG3DParams(navigation_constant=3.0, safety_radius_m=1341.0, safety_half_height_m=151.0,
                                  horizon_s=40.0)  # fmt: skip
    differ = 0
    for _ in range(500):
        own = AircraftState((0.0, 0.0, 3000.0), (rng.uniform(-150, 150), rng.uniform(50, 150), rng.uniform(-5, 5)))
        intr = AircraftState((rng.uniform(-3000, 3000), rng.uniform(4000, 15000), 3000.0 + rng.uniform(-300, 300)),
                             (rng.uniform(-60, 60), rng.uniform(-150, 0), rng.uniform(-5, 5)))  # fmt: skip
        lean = pncag3d.avoidance_command_3d_lean(own, intr, base)
        full = pncag3d.avoidance_command_3d(own, intr, base)
        assert lean[:4] == full[:4]
        lean_s = pncag3d.avoidance_command_3d_lean(own, intr, swept)
        full_s = pncag3d.avoidance_command_3d(own, intr, swept)
        assert lean_s[:4] == full_s[:4]
        differ += lean_s[:2] != lean[:2]
    assert differ > 50  # the horizon changes the command where it acts (92 of these 500)


def test_the_f3442_region_is_the_paper_region_of_f3442s_cylinder():
    """F3442's well clear is a cylinder (DMOD 2000 ft, ZTHR 250 ft) with no time test: the region is the paper's
    circle or cylinder of (1 + m) DMOD and (1 + m) ZTHR, reached at its edge (no horizon). A flight with it is
    the paper's region sized so, to the bit, in 2D and 3D."""
    p = PNCAGParams(law="3d", region="f3442", region_margin=0.2)
    assert p.protected_radius_m == 1.2 * 2000.0 * 0.3048 and p.protected_half_height_m == 1.2 * 250.0 * 0.3048
    assert p.horizon_s == 0.0
    intruder = {"position_m": [9000.0, 150.0, 1530.0], "speed_mps": 80.0, "heading_deg": 265.0}
    for law in ("2d", "3d"):
        extra = {"altitude_min_m": 0.0, "altitude_max_m": 10000.0} if law == "3d" else {}
        sized = {"safety_radius_m": p.protected_radius_m, "safety_half_height_m": p.protected_half_height_m}
        a = _scenario("f3442", intruder, law=law, region_margin=0.2, **extra)
        b = _scenario("paper", intruder, law=law, **{**extra, **sized})
        ra, rb = (run(sc, model="point-mass", avoidance="pncag") for sc in (a, b))
        assert np.array_equal(ra.columns["own_x_m"], rb.columns["own_x_m"])
        assert np.array_equal(ra.columns["own_z_m"], rb.columns["own_z_m"])
        assert summarize(ra)["time_in_avoidance_s"] > 0.0


def test_outside_the_f3442_region_f3442_well_clear_is_never_lost_on_random_states():
    """The region's boundary against the metrics' own F3442 test: a relative state outside the cylinder of
    (1 + m) DMOD and (1 + m) ZTHR (m = 0.1) is never a loss of F3442 well clear, whatever its velocity, and
    every loss is inside it (a volume test: F3442 has no time component)."""
    rng = np.random.default_rng(3442)
    p = PNCAGParams(law="3d", region="f3442", region_margin=0.1)
    n = 20000
    sx, sy = rng.uniform(-2.0, 2.0, (2, n)) * F3442.dmod_m
    dz = rng.uniform(-2.0, 2.0, n) * F3442.zthr_m
    vx, vy = rng.uniform(-300.0, 300.0, (2, n))
    lost = loss_of_well_clear(sx, sy, vx, vy, dz, F3442)
    inside = (np.hypot(sx, sy) < p.protected_radius_m) & (np.abs(dz) < p.protected_half_height_m)
    assert lost.sum() > 1000 and (~inside).sum() > 1000  # both kinds of state are drawn
    assert not (lost & ~inside).any()


def test_on_the_truth_the_well_clear_region_never_turns_the_relative_velocity_back_toward_the_intruder():
    """guidance.one_sided (on by default in the do365 region): the threat taken on the right (the intruder 80 m
    east of the ownship's path, 12.5 km ahead); the intruder then turns so that the relative velocity lies
    0.3 rad right of the line of sight, outside the cone (lambda = asin(1463/10000) = 0.147 rad). Eq. (1)
    turns it back toward the cone's edge, toward the intruder (a positive, counter-clockwise command for a
    right-side avoidance): so does the law with one_sided = false and the paper's region; with the rule the
    law commands nothing, in avoidance still."""
    from pncag_fdm.guidance.law import PNCAG, GuidanceMemory
    from pncag_fdm.guidance.types import Mode

    goal = (0.0, 40000.0, 5000.0)
    own0 = AircraftState((0.0, 0.0, 5000.0), (0.0, 150.0, 0.0))
    intr = AircraftState((-80.0, 12500.0, 5000.0), (0.0, -100.0, 0.0))
    laws = {name: PNCAG(PNCAGParams(region=region, region_margin=0.2, one_sided=flag), goal)
            for name, region, flag in (("default", "do365", None), ("two-sided", "do365", False),
                                       ("paper", "paper", None))}  # fmt: skip
    assert laws["default"].params.one_sided_untracked and not laws["paper"].params.one_sided_untracked
    vrel = 250.0
    turned = AircraftState((0.0, 2500.0, 5000.0), (0.0, -100.0, 0.0))  # the intruder: 10 km north, LOS north
    own = AircraftState((0.0, -7500.0, 5000.0), (vrel * math.sin(0.3), vrel * math.cos(0.3) - 100.0, 0.0))
    cmds = {}
    for name, law in laws.items():
        _, mem = law.step(own0, [intr], GuidanceMemory(), t_s=0.0)
        assert mem.mode == Mode.AVOIDANCE and mem.side == -1, name
        g = pncag2d.geometry_2d(own, turned)
        assert -g.relative_bearing_rad > g.cone_half_angle(law.params.protected_radius_m)
        cmds[name], _ = law.step(own, [turned], mem, t_s=0.05)
    assert cmds["two-sided"].a_h_mps2 > 0.0 and cmds["paper"].a_h_mps2 > 0.0
    assert cmds["default"].mode == Mode.AVOIDANCE and cmds["default"].a_h_mps2 == 0.0
