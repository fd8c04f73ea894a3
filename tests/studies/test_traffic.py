"""Dense traffic (pncag_fdm.studies.traffic): the super-conflict, random traffic, the domino effect, the command."""

import json
import math

import numpy as np
import pytest

from pncag_fdm.cli import main
from pncag_fdm.guidance.law import PNCAGParams
from pncag_fdm.sim.traffic import Flyer, Sky, simulate_traffic
from pncag_fdm.studies.traffic import (
    DENSITY_AREA_M2,
    fly_traffic,
    random_traffic,
    superconflict,
    traffic_laws,
    traffic_summary,
)

SUMMARY_KEYS = ("aircraft", "pairs", "los_pairs", "nmac_pairs", "lowc_do365_pairs", "min_pair_range_m",
                "conflict_pairs", "domino_pairs", "extra_path_fraction")  # fmt: skip


def test_the_superconflict_is_a_circle_of_aircraft_bound_through_its_centre():
    sky = superconflict(6, "none", radius_m=10_000.0)
    for k, a in enumerate(sky.flyers):
        th = 2.0 * math.pi * k / 6
        assert a.position_m[:2] == pytest.approx((10_000.0 * math.cos(th), 10_000.0 * math.sin(th)), abs=1e-9)
        assert a.goal_m[:2] == pytest.approx((-a.position_m[0], -a.position_m[1]), abs=1e-9)
        assert (math.cos(a.psi_rad), math.sin(a.psi_rad)) == pytest.approx((-math.cos(th), -math.sin(th)), abs=1e-12)
    # unequipped, every pair meets at the centre at once: every pair an NMAC, a loss and a conflict
    r = simulate_traffic(sky)
    s = traffic_summary(r, r)
    assert s["pairs"] == s["nmac_pairs"] == s["los_pairs"] == s["conflict_pairs"] == 15
    assert s["min_pair_range_m"] < 100.0  # they pass the centre within one step (15 m) of each other's
    assert s["domino_pairs"] == 0 and abs(s["extra_path_fraction"]) < 1e-9 and s["reached_goal"] == 6


def test_two_pncag_aircraft_head_on_both_turn_right_and_keep_the_circle():
    """The super-conflict of two: both see the other dead ahead, a tie, broken to the right (side -1) by each,
    so the turns add instead of mirroring; the pair ends at the circle's edge to the law's discretization."""
    r, bare = fly_traffic(superconflict(2, "pncag", radius_m=20_000.0), compiled=False)
    for i in range(2):
        c = r.commands[:, i]
        assert set(c[c[:, 0] > 0, 3].astype(int)) == {-1}
    s = traffic_summary(r, bare)
    assert s["min_normalized_separation"] >= 1.0 - 1e-4 and s["los_pairs"] == 0 and s["reached_goal"] == 2


def test_mvp_keeps_the_superconflict_of_eight_clear_by_its_margin():
    """MVP resolves every pair of the eight at once (its velocity changes summed); the pairs pass at least at
    the zone's 1 km (its margin is 1.05: the closest pass was measured at 1,050.01 m)."""
    r, bare = fly_traffic(superconflict(8, "mvp", radius_m=20_000.0), compiled=False)
    s = traffic_summary(r, bare)
    assert s["los_pairs"] == 0 and s["nmac_pairs"] == 0 and s["reached_goal"] == 8
    assert s["unequipped"]["nmac_pairs"] == 28


def test_the_domino_effect_is_a_conflict_that_only_the_laws_make():
    """a and b head-on, both PNCAG; c flies beside b's course, 2.5 km to its north (clear of the 1 km circle
    unequipped): b's right turn puts it into conflict with c. That pair, and only it, is a domino pair."""
    g = PNCAGParams(law="2d", safety_radius_m=1000.0)
    a = Flyer("a", (0.0, 0.0, 3000.0), 100.0, 0.0, (60_000.0, 0.0, 3000.0), "pncag")
    b = Flyer("b", (40_000.0, 0.0, 3000.0), 100.0, math.pi, (-20_000.0, 0.0, 3000.0), "pncag")
    c = Flyer("c", (40_000.0, 2500.0, 3000.0), 100.0, math.pi, (-20_000.0, 2500.0, 3000.0), "none")
    r, bare = fly_traffic(Sky((a, b, c), g, duration_s=600.0, dt_s=0.1), compiled=False)
    s = traffic_summary(r, bare)
    assert s["unequipped"]["conflict_pairs"] == 1 and s["conflict_pairs"] == 2
    assert s["domino"] == [["b", "c"]] and s["domino_pairs"] == 1
    assert s["los_pairs"] == 0


@pytest.mark.parametrize("avoidance", ["pncag", "mvp"])
def test_compiled_laws_fly_the_scalar_traffic_to_the_bit(avoidance):
    sky = superconflict(6, avoidance, radius_m=15_000.0)
    a = simulate_traffic(sky, traffic_laws(sky, compiled=True))
    b = simulate_traffic(sky, traffic_laws(sky, compiled=False))
    assert np.array_equal(a.states, b.states, equal_nan=True)
    assert np.array_equal(a.commands, b.commands, equal_nan=True)


def _present_count(sky, times):
    """The flyers in the sky at ``times`` if each flew straight from its start to its goal (the unequipped sky)."""
    count = np.zeros(len(times))
    for a in sky.flyers:
        leg = math.dist(a.position_m, a.goal_m) / a.speed_mps
        count += (times >= a.start_s) & (times <= a.start_s + leg)
    return count


def test_random_traffic_holds_its_density_and_starts_apart():
    """Density 30 per 10,000 km^2 in the 100 km square: 30 aircraft at the start, and the entries at the edge hold
    about 30 in the sky over the hour (the mean over ten seeds within 10 %: one seed's hour varies by about
    10 %, a few crossing times of 8 to 9 min, so ten seeds' mean by about 3 %)."""
    times = np.arange(0.0, 3600.0, 10.0)
    means = []
    for seed in range(10):
        sky = random_traffic(30.0, 3600.0, "none", seed=seed)
        assert sum(a.start_s == 0.0 for a in sky.flyers) == round(30.0 * 1e10 / DENSITY_AREA_M2)
        starts = np.array([a.position_m[:2] for a in sky.flyers if a.start_s == 0.0])
        d = np.hypot(*(starts[:, None, :] - starts[None, :, :]).transpose(2, 0, 1))
        assert d[np.triu_indices(len(starts), 1)].min() >= 2000.0  # two safety radii
        means.append(_present_count(sky, times).mean())
    assert np.mean(means) == pytest.approx(30.0, rel=0.10)
    assert random_traffic(30.0, 600.0, seed=4) == random_traffic(30.0, 600.0, seed=4)
    assert random_traffic(30.0, 600.0, seed=4) != random_traffic(30.0, 600.0, seed=5)


def test_bad_traffic_is_refused():
    with pytest.raises(ValueError, match="aircraft"):
        superconflict(1)
    with pytest.raises(ValueError, match="density"):
        random_traffic(0.0)
    with pytest.raises(ValueError, match="radius_m"):
        superconflict(4, radius_m=-1.0)


def test_the_traffic_command_writes_its_summary_tracks_and_trajectory(tmp_path, capsys):
    out = tmp_path / "sc"
    assert main(["traffic", "superconflict", "--aircraft", "3", "--radius-m", "8000", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert all(k in summary for k in SUMMARY_KEYS)
    assert summary["aircraft"] == 3 and summary["pairs"] == 3 and summary["case"] == "superconflict"
    lines = (out / "trajectory.csv").read_text().splitlines()
    assert lines[0].startswith("t_s,aircraft,x_m")
    assert {ln.split(",")[1] for ln in lines[1:]} == {"ac000", "ac001", "ac002"}
    assert (out / "tracks.png").stat().st_size > 0
    printed = capsys.readouterr().out
    assert "domino_pairs" in printed
    out2 = tmp_path / "rd"
    assert main(["traffic", "random", "--density", "20", "--duration-s", "120", "--side-m", "40000", "--avoidance",
                 "mvp", "--scalar", "--no-figures", "--out", str(out2)]) == 0  # fmt: skip
    s2 = json.loads((out2 / "summary.json").read_text())
    assert s2["avoidance"] == "mvp" and s2["case"] == "random" and not (out2 / "tracks.png").exists()


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["superconflict", "--aircraft", "1"], "--aircraft: expected an integer of at least 2"),
        (["superconflict", "--aircraft", "4", "--model", "jsbsim"], "--model jsbsim: traffic flies on the point mass"),
        (["random", "--density", "-3"], "--density: expected a finite positive number"),
        (["random", "--density", "3", "--seed", "x"], "--seed"),
        (["random", "--density", "60"], "the compiled laws see at most 256 other aircraft"),  # about 400 in the hour
    ],
)
def test_bad_traffic_arguments_are_one_line_and_exit_2(tmp_path, capsys, argv, message):
    out = tmp_path / "o"
    with pytest.raises(SystemExit) as exc:
        code = main(["traffic", *argv, "--out", str(out)])
        raise SystemExit(code)
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1
    assert not out.exists()


def test_dropping_the_along_track_part_holds_every_speed():
    """PNCAG commands an acceleration normal to v_rel, which the paper's point mass flies in the relative frame
    (Eq. 37): in the super-conflict of four, where every aircraft is both ownship and intruder, the speeds
    leave 150 m/s (from 24 to 153 m/s measured on the 20 km circle). With ``along_track = "drop"`` only the part
    normal to each aircraft's own velocity is flown: every speed stays 150 m/s to rounding."""
    flown, _ = fly_traffic(superconflict(4, "pncag", radius_m=20_000.0), compiled=False)
    held, _ = fly_traffic(superconflict(4, "pncag", radius_m=20_000.0, along_track="drop"), compiled=False)

    def speeds(r):
        v = r.states[:, :, 3:]
        s = np.sqrt((v * v).sum(axis=2))
        return s[np.isfinite(s)]

    assert np.abs(speeds(flown) - 150.0).max() > 50.0
    assert np.abs(speeds(held) - 150.0).max() < 1e-9
    s = traffic_summary(held, held)
    assert s["along_track"] == "drop" and s["reached_goal"] == 4
    with pytest.raises(ValueError, match="along_track"):
        superconflict(4, along_track="hold")


def test_a_sky_with_more_conflicts_than_the_compiled_mvp_holds_flies_mvp_in_python():
    """The compiled MVP keeps at most 16 active conflicts: the super-conflict of 64 at 1 Hz has more at once, and
    the compiled update stops there; in a sky of more than 17 aircraft MVP flies its Python update instead."""
    from pncag_fdm.guidance.mvp import MVP
    from pncag_fdm.guidance.registry import law_for
    from pncag_fdm.studies.compiled.steps import CompiledMVP

    sky = superconflict(64, "mvp", rate_hz=1.0)  # the 50 km circle
    with pytest.raises(ValueError, match="ran out of room"):
        simulate_traffic(sky, [CompiledMVP(law_for("mvp", sky.guidance, sky.mvp, a.goal_m)) for a in sky.flyers])
    assert all(type(w) is MVP for w in traffic_laws(sky))
    assert all(isinstance(w, CompiledMVP) for w in traffic_laws(superconflict(17, "mvp")))
