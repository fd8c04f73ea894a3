"""The compiled point-mass path (pncag_fdm.studies.compiled) against the scalar one: the same summaries.

The compiled loop is a second implementation of the 2D law, the point-mass model and the metrics; the
issue's acceptance rule is the same summaries to 1e-9 on at least a thousand random encounters. Every
numeric figure of the row is compared relative to max(1, |scalar|), every other one for equality.
"""

import math

import numpy as np
import pytest

from pncag_fdm.core.errors import ScenarioError
from pncag_fdm.encounters.parametric import check_parametric, parametric_encounter
from pncag_fdm.evaluation.metrics import summary_row
from pncag_fdm.scenarios.loader import from_mapping
from pncag_fdm.sim.loop import run
from pncag_fdm.studies import compiled
from pncag_fdm.studies.compiled import common, pncag2d

RANGES = {
    "hmd_m": [-1500.0, 1500.0],
    "vmd_m": [-100.0, 100.0],
    "t_cpa_s": [20.0, 40.0],
    "own_speed_mps": [40.0, 90.0],
    "intruder_speed_mps": [0.0, 80.0],
    "relative_heading_deg": [0.0, 360.0],
    "intruder_vertical_rate_mps": [-5.0, 5.0],
    "own_altitude_m": 1500.0,
}
TEMPLATE = {
    "origin_lat_deg": 40.0,
    "origin_lon_deg": -75.0,
    "guidance": {"law": "2d", "safety_radius_m": 1341.0, "rate_hz": 10.0},
    "simulation": {"dt_s": 0.05},
}


def _encounters(count, seed, template=TEMPLATE):
    ranges = check_parametric(RANGES, where="test")
    out, i = [], 0
    while len(out) < count:
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(i,)))
        i += 1
        mapping, _ = parametric_encounter(rng, ranges, template, name=f"e{i}")
        try:
            out.append(from_mapping(mapping, where="test"))
        except ScenarioError:  # drawn inside the safety circle: not an encounter of the law
            continue
    return out


def _worst(scenarios, avoidance):
    worst = 0.0
    for sc in scenarios:
        a = summary_row(run(sc, model="point-mass", avoidance=avoidance))
        b = compiled.fly(sc, avoidance)
        assert set(a) == set(b), sc.name
        for k, x in a.items():
            y = b[k]
            if isinstance(x, bool) or not isinstance(x, int | float):
                assert x == y, (sc.name, k, x, y)
            else:
                assert isinstance(y, int | float) and not isinstance(y, bool), (sc.name, k)
                worst = max(worst, abs(x - y) / max(1.0, abs(x)))
                assert abs(x - y) <= 1e-9 * max(1.0, abs(x)), (sc.name, k, x, y)
    return worst


def test_a_few_encounters_agree_with_the_scalar_path():
    scenarios = _encounters(20, seed=1)
    assert _worst(scenarios, "pncag") <= 1e-9 and _worst(scenarios, "none") <= 1e-9
    # the sample covers avoidance and the escape-free resolution the figures are about
    rows = [compiled.fly(sc, "pncag") for sc in scenarios]
    assert any(r["time_in_avoidance_s"] > 0.0 for r in rows) and any(r["time_in_avoidance_s"] == 0.0 for r in rows)


@pytest.mark.slow
def test_a_thousand_random_encounters_agree_with_the_scalar_path_to_1e_9():
    scenarios = _encounters(1000, seed=2024)
    assert _worst(scenarios, "pncag") <= 1e-9


WELL_CLEAR = {**TEMPLATE, "guidance": {**TEMPLATE["guidance"], "region": "do365", "region_margin": 0.15}}


def test_the_well_clear_region_agrees_with_the_scalar_path():
    """The well-clear region (pncag2d.well_clear_gain, the protected radius) flown both ways: the same rows."""
    scenarios = _encounters(20, seed=11, template=WELL_CLEAR)
    assert _worst(scenarios, "pncag") <= 1e-9
    rows = [compiled.fly(sc, "pncag") for sc in scenarios]
    assert any(r["time_in_avoidance_s"] > 0.0 for r in rows)


@pytest.mark.slow
def test_a_thousand_random_encounters_with_the_well_clear_region_agree_to_1e_9():
    scenarios = _encounters(1000, seed=2025, template=WELL_CLEAR)
    assert _worst(scenarios, "pncag") <= 1e-9
    assert _worst(scenarios[:200], "none") <= 1e-9


def test_a_trajectory_intruder_and_a_bounded_command_agree():
    """An intruder from the encounter model's tracks (Hermite table) and max_accel_mps2 clipping the law."""
    from pncag_fdm.studies.campaign import draw_encounter, encounter_model, load_campaign

    scenarios = []
    text = (
        '[campaign]\nname = "t"\nencounters = 6\nseed = 5\navoidance = ["none", "pncag"]\n'
        '[encounters]\nsource = "mit-ll-uncor"\nt_cpa_s = 40.0\nduration_s = 60.0\n'
        '[guidance]\nlaw = "2d"\nsafety_radius_m = 1341.0\nmax_accel_mps2 = 3.0\n[simulation]\ndt_s = 0.05\n'
    )
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "c.toml"
        p.write_text(text)
        cfg = load_campaign(p)
        model = encounter_model(cfg)
        scenarios = [draw_encounter(cfg, i, model)[0] for i in range(6)]
    assert _worst(scenarios, "pncag") <= 1e-9
    assert all(compiled.fly(sc, "pncag")["max_accel_cmd_mps2"] <= 3.0 + 1e-12 for sc in scenarios)


def test_what_the_compiled_path_does_not_fly_is_refused():
    sc = _encounters(1, seed=3)[0]
    import dataclasses

    from pncag_fdm.scenarios.loader import load_scenario

    two = load_scenario("two-intruders-2d")
    assert compiled.unsupported(two, "pncag", "truth") == "not one intruder"
    assert compiled.unsupported(sc, "pncag", "radar") is None  # the 2D law on its radar source
    assert compiled.unsupported(sc, "mvp", "radar") is None
    assert compiled.unsupported(sc, "mvp", "adsb") is None  # the ADS-B receiver and its tracks
    assert compiled.unsupported(sc, "none", "adsb") is None
    assert compiled.unsupported(sc, "pncag", "radar+adsb") is None  # both, and the tracker's choice
    from pncag_fdm.sensors import sensor_suite_from_mapping

    alarms = dataclasses.replace(sc, sensors=sensor_suite_from_mapping(
        {"source": "radar", "radar": {"false_alarm_rate": 0.5}}, where="<test>"))  # fmt: skip
    assert compiled.unsupported(alarms, "pncag", None) == (
        "tracked intruders: false alarms (sensors.radar.false_alarm_rate > 0)"
    )
    assert compiled.unsupported(sc, "pncag", "truth") is None
    climbing = dataclasses.replace(sc, ownship=dataclasses.replace(sc.ownship, gamma_rad=0.05))
    assert compiled.unsupported(climbing, "pncag", "truth") == "a climbing ownship with the 2D law"
    with pytest.raises(ValueError, match="one intruder"):
        compiled.fly(two, "pncag")


def test_the_hypot_of_the_compiled_path_is_pythons_to_the_bit():
    rng = np.random.default_rng(0)
    a = rng.normal(size=20000) * 10.0 ** rng.integers(-3, 6, 20000)
    b = rng.normal(size=20000) * 10.0 ** rng.integers(-3, 6, 20000)
    assert all(common.hypot(x, y) == math.hypot(x, y) for x, y in zip(a, b, strict=True))
    assert common.hypot(0.0, 0.0) == 0.0 and common.hypot(-3.0, 4.0) == 5.0 and math.isinf(common.hypot(math.inf, 1.0))
    big = [(1e308, 1e307), (1.5e308, 2e300), (2.0**1023, 2.0**1022)]  # the exponent's largest values
    assert all(common.hypot(x, y) == math.hypot(x, y) for x, y in big)
    assert math.isnan(common.hypot(math.nan, 1.0)) and common.hypot(1.0, 0.0) == 1.0


def test_an_equipped_flight_that_never_leaves_navigation_is_the_unequipped_one():
    """fly_laws flies the equipped flight only if the unequipped one met a state where the law would avoid."""
    scenarios = _encounters(30, seed=9, template={**TEMPLATE, "guidance": {**TEMPLATE["guidance"], "lookahead_s": 5.0}})
    quiet = 0
    for sc in scenarios:
        both = compiled.fly_laws(sc, ["none", "pncag"])
        assert both == [compiled.fly(sc, "none"), compiled.fly(sc, "pncag")]
        quiet += both[1]["time_in_avoidance_s"] == 0.0
    assert 0 < quiet < len(scenarios)  # both cases are exercised


def test_a_turning_intruder_and_a_reached_goal_agree():
    """The shipped turning-intruder scenario (the law sees math's state_at, the figures numpy's track) and the
    paper's 2D cases, whose flights end at the goal."""
    from pncag_fdm.scenarios.loader import load_scenario

    for name in ("turning-intruder-2d", "paper-2d-case1", "paper-2d-case3"):
        sc = load_scenario(name)
        for avoidance in ("none", "pncag"):
            a = summary_row(run(sc, model="point-mass", avoidance=avoidance, sensor="truth"))
            b = compiled.fly(sc, avoidance)
            assert set(a) == set(b)
            for k, x in a.items():
                if isinstance(x, float):
                    assert abs(x - b[k]) <= 1e-9 * max(1.0, abs(x)), (name, avoidance, k)
                else:
                    assert x == b[k], (name, avoidance, k)
        assert b["end_reason"] == "goal" or name == "turning-intruder-2d"


def test_every_named_slot_of_the_kernel_is_used_and_no_unnamed_one():
    """The kernel's vectors are read and written by name: each parameter is read, each output written, and
    no slot is reached by a bare index (a slot added to a table but not to the kernel fails here)."""
    import inspect
    import re

    source = inspect.getsource(pncag2d.kernel)
    for prefix, names in (("_P", pncag2d.PARAMS), ("OUT_AT", common.OUT), ("WC_AT", common.WELL_CLEAR)):
        assert set(re.findall(rf"\b{prefix}\.(\w+)", source)) == set(names), prefix
    # a straight line's position and velocity are read as vectors from their first slot (_L.x + c, _L.a + c);
    # a turn's altitude is read for the radar's view of it
    assert set(re.findall(r"\bLINE_AT\.(\w+)", source)) == set(common.LINE)
    assert not re.search(r"\b(params|out|wc|line)\[\d", source)
    written = set(re.findall(r"\b(?:out\[OUT_AT\.(\w+)\])", source))
    assert written == set(common.OUT)
    # the law's parameters on tracks, read by name in its step
    from pncag_fdm.studies.compiled import aware

    assert set(re.findall(r"\b_U\.(\w+)", inspect.getsource(aware))) == set(aware.UPARAMS)
    assert not re.search(r"\bup\[\d", inspect.getsource(aware))


def _mit_ll(seed: int, **guidance):
    """An MIT LL encounter (ownship 120 m/s at 3000 m, closest approach at 120 s; its intruder turns, climbs
    and changes speed) for the 2D law with the campaign's well-clear region, the tables given merged in."""
    import dataclasses

    from pncag_fdm.encounters import EncounterModel
    from pncag_fdm.encounters.pairing import pair_encounter
    from pncag_fdm.scenarios.intruders import TrajectoryIntruder

    rng = np.random.default_rng(seed)
    enc = pair_encounter(EncounterModel.shipped(), rng, own_speed_mps=120.0, own_altitude_m=3000.0, t_cpa_s=120.0,
                         duration_s=150.0)  # fmt: skip
    g = {"law": "2d", "safety_radius_m": 1341.0, "rate_hz": 20.0, "region": "do365", "region_margin": 0.2,
         "max_accel_mps2": 20.0, **guidance}  # fmt: skip
    sc = from_mapping(
        {**TEMPLATE, "name": f"mitll-{seed}", "source": "test", "guidance": g,
         "simulation": {"dt_s": 0.01, "duration_s": 150.0},
         "ownship": {"position_m": [0.0, 0.0, 3000.0], "speed_mps": 120.0, "heading_deg": 0.0,
                     "goal_m": [0.0, 40000.0, 3000.0]},
         "intruder": [{"name": "i", "position_m": [0.0, 30000.0, 3000.0], "speed_mps": 100.0, "heading_deg": 180.0}]},
        where="test",
    )  # fmt: skip
    return dataclasses.replace(
        sc, intruders=(TrajectoryIntruder("i", enc.times_s, enc.positions_m, enc.velocities_mps),)
    )


def test_the_one_sided_rule_on_the_truth_agrees_with_the_scalar_path():
    """guidance.one_sided on perfect information (on by default in the do365 region) flown both ways, on MIT LL
    encounters whose intruders manoeuvre after the threat is taken (found by comparing the rule on and off:
    it changes each of these rows; in 71 and 199 the two-sided law loses well clear and the one-sided keeps it)."""
    seeds = (17, 60, 71, 199)
    on = [_mit_ll(s) for s in seeds]
    off = [_mit_ll(s, one_sided=False) for s in seeds]
    assert _worst(on, "pncag") <= 1e-9 and _worst(off, "pncag") <= 1e-9
    rows_on, rows_off = ([compiled.fly(sc, "pncag") for sc in scs] for scs in (on, off))
    changed = [a["hmd_m"] != b["hmd_m"] for a, b in zip(rows_on, rows_off, strict=True)]
    assert all(changed)
    assert [r["lowc_do365"] for r in rows_on] == [True, False, False, False]
    assert [r["lowc_do365"] for r in rows_off] == [True, False, True, True]
