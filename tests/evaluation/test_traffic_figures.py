"""Pair figures of a traffic run (pncag_fdm.evaluation.traffic) against the one-flight metrics, and the conflict
test on constructed geometries."""

import math

import pytest
from parametric_draws import parametric_scenarios

from pncag_fdm.evaluation.metrics import summarize
from pncag_fdm.evaluation.traffic import conflict_pairs, pair_figures, path_figures
from pncag_fdm.guidance.law import PNCAGParams
from pncag_fdm.sim.traffic import Flyer, Sky, simulate_scenario, simulate_traffic, sky_of_scenario

RANGES = {
    "hmd_m": [-2000.0, 2000.0], "vmd_m": [-40.0, 40.0], "t_cpa_s": 60.0, "own_speed_mps": [40.0, 90.0],
    "intruder_speed_mps": [20.0, 80.0], "relative_heading_deg": [0.0, 360.0], "intruder_vertical_rate_mps": 0.0,
    "own_altitude_m": 1500.0,
}  # fmt: skip
TEMPLATE = {
    "origin_lat_deg": 40.0, "origin_lon_deg": -75.0,
    "guidance": {"law": "3d", "safety_radius_m": 600.0, "safety_half_height_m": 150.0, "rate_hz": 10.0,
                 "altitude_min_m": 0.0, "altitude_max_m": 15000.0},
    "simulation": {"dt_s": 0.05},
}  # fmt: skip


def _encounters(count, seed):
    return parametric_scenarios(count, seed, RANGES, TEMPLATE)


def test_the_pair_figures_of_a_one_ownship_sky_are_the_flights_own():
    """Unequipped and equipped flights of random encounters: the pair's minimum range, loss of separation, NMAC
    and loss of DO-365 well clear are those summarize() gives the ownship's flight (the same samples, the same
    tests: the range to 1e-9 relative, the rest equal)."""
    seen = {"los": set(), "nmac": set(), "lowc": set()}
    for sc in _encounters(50, 5):
        for avoidance in ("none", "pncag"):
            r = simulate_traffic(sky_of_scenario(sc, avoidance))
            pf = pair_figures(r)
            s = summarize(simulate_scenario(sc, avoidance))
            assert pf["pairs"] == 1
            assert pf["min_pair_range_m"] == pytest.approx(s["min_range_m"], rel=1e-9)
            assert pf["min_normalized_separation"] == pytest.approx(s["min_normalized_separation"], rel=1e-9)
            assert bool(pf["nmac"][0, 1]) == s["nmac"]
            assert bool(pf["lowc"][0, 1]) == s["lowc_do365"]
            assert bool(pf["los"][0, 1]) == (s["min_normalized_separation"] < 1.0)
            for key, flag in (("los", pf["los"][0, 1]), ("nmac", pf["nmac"][0, 1]), ("lowc", pf["lowc"][0, 1])):
                seen[key].add(bool(flag))
    assert all(v == {True, False} for v in seen.values())  # the draw holds both outcomes of every test


def _head_on(gap_m, duration_s, dz_m=0.0, law="2d", offset_m=0.0):
    g = PNCAGParams(law=law, safety_radius_m=1000.0, safety_half_height_m=304.8)
    a = Flyer("a", (0.0, 0.0, 3000.0), 100.0, 0.0, (1e6, 0.0, 3000.0))
    b = Flyer("b", (gap_m, offset_m, 3000.0 + dz_m), 100.0, math.pi, (-1e6, offset_m, 3000.0 + dz_m))
    return simulate_traffic(Sky((a, b), g, duration_s=duration_s, rate_hz=10.0, dt_s=0.1))


def test_a_conflict_is_a_predicted_loss_within_the_look_ahead():
    """Head-on at 40 km closing at 200 m/s: the circle of 1 km is entered (40,000 - 1,000) / 200 = 195 s after
    the start; flown 10 s, the last update predicts it 185.1 s ahead (0.1 s per update before the end)."""
    r = _head_on(40_000.0, 10.0)
    assert conflict_pairs(r, 190.0)[0, 1]
    assert not conflict_pairs(r, 180.0)[0, 1]
    assert not conflict_pairs(_head_on(40_000.0, 10.0, offset_m=1500.0), 300.0)[0, 1]  # misses by 1.5 km
    # 3D: 400 m apart vertically, outside the half height of 304.8 m; 2D ignores the altitude
    assert not conflict_pairs(_head_on(40_000.0, 10.0, dz_m=400.0, law="3d"), 300.0)[0, 1]
    assert conflict_pairs(_head_on(40_000.0, 10.0, dz_m=200.0, law="3d"), 300.0)[0, 1]
    assert conflict_pairs(_head_on(40_000.0, 10.0, dz_m=400.0, law="2d"), 300.0)[0, 1]
    with pytest.raises(ValueError, match="lookahead_s"):
        conflict_pairs(r, 0.0)


def test_straight_flights_have_no_extra_path_or_time():
    """Two aircraft 3 km apart flying straight to goals 6 km ahead: each flies until it is within the goal radius
    (500 m), its path its straight progress and its time that at its speed, to rounding; an aircraft that does
    not reach its goal counts in neither."""
    g = PNCAGParams(law="2d", safety_radius_m=1000.0)
    a = Flyer("a", (0.0, 0.0, 3000.0), 100.0, 0.0, (6000.0, 0.0, 3000.0))
    b = Flyer("b", (0.0, 3000.0, 3000.0), 100.0, 0.0, (6000.0, 3000.0, 3000.0))
    c = Flyer("c", (0.0, 9000.0, 3000.0), 100.0, 0.0, (60_000.0, 9000.0, 3000.0))  # too far for the run
    r = simulate_traffic(Sky((a, b, c), g, duration_s=100.0, dt_s=0.1))
    p = path_figures(r)
    assert p["reached"] == [True, True, False]
    assert p["flown_m"][0] == pytest.approx(5500.0, abs=10.0)  # within one step of the goal radius
    assert abs(p["extra_path_fraction"]) < 1e-9 and abs(p["extra_time_fraction"]) < 1e-9
