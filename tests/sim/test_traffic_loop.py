"""The traffic loop (pncag_fdm.sim.traffic): the one-ownship run as its special case, reciprocal encounters on
the paper's 2D cases, entries and exits."""

import math

import numpy as np
import pytest
from parametric_draws import parametric_scenarios

from pncag_fdm import load_scenario
from pncag_fdm.core.errors import ScenarioError
from pncag_fdm.evaluation.metrics import summary_row
from pncag_fdm.evaluation.traffic import pair_figures
from pncag_fdm.guidance.law import PNCAGParams
from pncag_fdm.sim.loop import run
from pncag_fdm.sim.traffic import Flyer, Sky, simulate_scenario, simulate_traffic, sky_of_scenario

RANGES = {
    "hmd_m": [-1500.0, 1500.0], "vmd_m": [-100.0, 100.0], "t_cpa_s": 90.0, "own_speed_mps": [40.0, 90.0],
    "intruder_speed_mps": [20.0, 80.0], "relative_heading_deg": [0.0, 360.0], "intruder_vertical_rate_mps": 0.0,
    "own_altitude_m": 1500.0,
}  # fmt: skip
TEMPLATE = {
    "origin_lat_deg": 40.0, "origin_lon_deg": -75.0,
    "guidance": {"law": "2d", "safety_radius_m": 1341.0, "rate_hz": 10.0}, "simulation": {"dt_s": 0.05},
}  # fmt: skip
THREE_D = {
    **TEMPLATE,
    "guidance": {
        **TEMPLATE["guidance"],
        "law": "3d",
        "safety_half_height_m": 150.0,
        "altitude_min_m": 0.0,
        "altitude_max_m": 15000.0,
    },
}


def _encounters(count, seed, template):
    return parametric_scenarios(count, seed, RANGES, template)


def _same_flight(a, b):
    assert set(a.columns) == set(b.columns)
    for c in a.columns:
        assert np.array_equal(a.columns[c], b.columns[c], equal_nan=True), c
    ra, rb = summary_row(a), summary_row(b)
    assert ra.keys() == rb.keys()
    for k, x in ra.items():
        assert x == rb[k] or (isinstance(x, float) and math.isnan(x) and math.isnan(rb[k])), k


@pytest.mark.parametrize("name", ["paper-2d-case1", "paper-2d-case2", "paper-2d-case3", "two-intruders-2d",
                                  "turning-intruder-2d", "two-intruders-3d", "paper-3d-case1-fig16"])  # fmt: skip
@pytest.mark.parametrize("avoidance", ["pncag", "mvp", "none"])
def test_the_one_ownship_run_is_the_special_case_to_the_bit(name, avoidance):
    """The scenario's ownship as the one flyer and its intruders as paths: every column and every figure of the
    row the same floats as run()'s (the single-ownship run stays what it is)."""
    sc = load_scenario(name)
    _same_flight(run(sc, model="point-mass", avoidance=avoidance, sensor="truth"), simulate_scenario(sc, avoidance))


@pytest.mark.parametrize("template", [TEMPLATE, THREE_D], ids=["2d", "3d"])
def test_random_encounters_are_the_special_case_to_the_bit(template):
    for sc in _encounters(12, 77, template):
        for avoidance in ("pncag", "mvp"):
            _same_flight(
                run(sc, model="point-mass", avoidance=avoidance, sensor="truth"), simulate_scenario(sc, avoidance)
            )


@pytest.mark.parametrize("name", ["paper-2d-case1", "paper-2d-case2", "paper-2d-case3"])
def test_both_pncag_aircraft_of_a_paper_case_turn_right_and_keep_the_circle(name):
    """The paper's 2D cases with the intruder flying PNCAG too: each turns to its right (side -1, the tie rule of
    a head-on or near head-on geometry seen from either aircraft), none mirrors the other into the circle, and
    the pair's minimum normalized separation is at least 1 to the law's discretization (one guidance update of
    closing, 10 Hz: the solo flights of these cases end at 1.00000-1.00001)."""
    sc = load_scenario(name)
    sky = sky_of_scenario(sc, "pncag", "pncag")
    r = simulate_traffic(sky)
    for i in range(2):
        sides = r.commands[:, i, 3]
        avoiding = r.commands[:, i, 0] > 0
        assert avoiding.any()
        assert set(sides[avoiding].astype(int)) == {-1}, (name, i)
    assert pair_figures(r)["min_normalized_separation"] >= 1.0 - 1e-4


@pytest.mark.parametrize("pair", [("mvp", "mvp"), ("pncag", "mvp"), ("mvp", "pncag")])
def test_mixed_and_mvp_pairs_of_the_paper_cases_keep_the_circle(pair):
    for name in ("paper-2d-case1", "paper-2d-case2", "paper-2d-case3"):
        r = simulate_traffic(sky_of_scenario(load_scenario(name), *pair))
        assert pair_figures(r)["min_normalized_separation"] >= 1.0 - 1e-4, (name, pair)


def test_a_flyer_enters_late_and_leaves_at_its_goal_and_is_unseen_out_of_the_sky():
    g = PNCAGParams(law="2d", safety_radius_m=1000.0)
    a = Flyer("a", (0.0, 0.0, 1000.0), 100.0, 0.0, (20_000.0, 0.0, 1000.0), "pncag")
    # b enters at 30 s head-on with a: without it, a would fly straight
    b = Flyer("b", (16_000.0, 0.0, 1000.0), 100.0, math.pi, (-20_000.0, 0.0, 1000.0), "none", start_s=30.0)
    r = simulate_traffic(Sky((a, b), g, duration_s=400.0))
    present = r.present()
    first_b = int(np.argmax(present[:, 1]))
    assert r.t_s[first_b] == pytest.approx(30.0, abs=1e-9)
    assert not present[:first_b, 1].any()
    modes = r.commands[:, 0, 0]
    assert (modes[: first_b // r.sky.steps_per_update] == 0).all()  # nothing to avoid before b is in the sky
    assert (modes > 0).any()
    assert r.end_reasons[0] == "goal"
    last_a = np.flatnonzero(present[:, 0])[-1]
    assert math.hypot(r.states[last_a, 0, 0] - 20_000.0, r.states[last_a, 0, 1]) <= 500.0
    assert not present[last_a + 1 :, 0].any()


def test_bad_skies_are_refused_with_the_key():
    g = PNCAGParams()
    a = Flyer("a", (0.0, 0.0, 0.0), 100.0, 0.0, (1.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="avoidance"):
        Flyer("x", (0.0, 0.0, 0.0), 100.0, 0.0, (1.0, 0.0, 0.0), "tcas")
    with pytest.raises(ValueError, match="speed_mps"):
        Flyer("x", (0.0, 0.0, 0.0), 0.0, 0.0, (1.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="distinct names"):
        Sky((a, a), g)
    with pytest.raises(ValueError, match="dt_s"):
        Sky((a,), g, dt_s=0.0)
    with pytest.raises(ValueError, match="only a straight intruder"):
        sky_of_scenario(load_scenario("turning-intruder-2d"), "pncag", "pncag")


def _equipped_case(tmp_path, name: str, law: str, extra: str = ""):
    """The shipped scenario ``name`` with its intruder flying ``law`` (its ``avoidance`` key)."""
    from importlib import resources

    text = (resources.files("pncag_fdm.scenarios") / "data" / f"{name}.toml").read_text()
    head, tail = text.split("[[intruder]]\n", 1)
    path = tmp_path / f"{name}-{law}.toml"
    path.write_text(f'{head}[[intruder]]\navoidance = "{law}"\n{extra}{tail}')
    return path


def test_an_intruder_of_the_avoidance_key_flies_its_law_and_the_run_reads_its_flown_track(tmp_path):
    """paper-2d-case1 with the intruder on PNCAG: the ownship's result is the sky's flyer 0, and the intruder's
    columns are the track it flew (the sky's flyer 1, at every sample), on which the summary is reckoned."""
    sc = load_scenario(_equipped_case(tmp_path, "paper-2d-case1", "pncag"))
    assert sc.intruders[0].avoidance == "pncag"
    with pytest.raises(ValueError, match="flies a law"):
        run(sc, model="point-mass")
    res = simulate_scenario(sc)
    sky = simulate_traffic(sky_of_scenario(sc))
    n = len(res.columns["t_s"])
    assert np.array_equal(res.columns["own_x_m"], sky.states[:n, 0, 0])
    assert np.allclose(res.columns["int0_x_m"], sky.states[:n, 1, 0], rtol=0.0, atol=1e-6)
    assert np.allclose(res.columns["int0_y_m"], sky.states[:n, 1, 1], rtol=0.0, atol=1e-6)
    s = summary_row(res)
    assert s["min_range_m"] == pytest.approx(pair_figures(sky)["min_pair_range_m"], abs=1e-6)
    assert res.info["intruder_avoidance"] == ["pncag"]
    assert (res.columns["threat"][res.columns["mode"] > 0] == 0).all()  # the scenario's intruder 0


def test_the_avoidance_key_of_an_intruder_is_checked(tmp_path):
    with pytest.raises(ScenarioError, match=r"key 'intruder\[0\].avoidance': expected one of"):
        load_scenario(_equipped_case(tmp_path, "paper-2d-case1", "tcas"))
    with pytest.raises(ScenarioError, match=r"key 'intruder\[0\].avoidance': expected 'none' for a turning"):
        load_scenario(_equipped_case(tmp_path, "paper-2d-case2", "mvp", "turn_rate_deg_s = 1.0\n"))


def test_pncag_run_flies_an_equipped_intruder_on_the_point_mass_and_refuses_jsbsim(tmp_path, capsys):
    from pncag_fdm.cli import main

    path = _equipped_case(tmp_path, "paper-2d-case1", "mvp")
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out)]) == 0  # the point mass is the default of such a scenario
    assert (out / "summary.json").exists() and (out / "trajectory.csv").exists()
    assert "point-mass" in capsys.readouterr().out
    for extra in (["--model", "jsbsim"], ["--sensor", "radar"]):
        assert main(["run", str(path), *extra, "--out", str(tmp_path / "no")]) == 2
        err = capsys.readouterr().err.strip()
        assert "key 'intruder[0].avoidance'" in err and len(err.splitlines()) == 1
        assert not (tmp_path / "no").exists()
