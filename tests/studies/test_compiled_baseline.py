"""The compiled baseline kernel (pncag_fdm.studies.compiled.baseline) against the scalar path: the same rows.

MVP (2D and 3D, each of its options) and the unequipped ownship with the 3D law's vertical navigation, flown
both ways on random encounters: every numeric figure of the row within 1e-9 of the scalar one, relative to
max(1, |scalar|), every other one equal (the acceptance rule of the compiled path, issue 23).
"""

import math

import numpy as np
import pytest
from test_compiled import TEMPLATE, _encounters, _worst  # the compiled path's encounters and its rule

from pncag_fdm.evaluation.metrics import summary_row
from pncag_fdm.sim.loop import run
from pncag_fdm.studies import compiled

THREE_D = {
    **TEMPLATE,
    "guidance": {**TEMPLATE["guidance"], "law": "3d", "safety_half_height_m": 150.0, "altitude_min_m": 0.0,
                 "altitude_max_m": 15000.0},
}  # fmt: skip


def _with(template, **tables):
    """``template`` with the keys of ``tables`` (section -> keys) added."""
    out = dict(template)
    for section, keys in tables.items():
        out[section] = {**template.get(section, {}), **keys}
    return out


def _rows_of(scenarios, avoidance):
    return [compiled.fly(sc, avoidance) for sc in scenarios]


WELL_CLEAR_3D = _with(THREE_D, guidance={"region": "do365", "region_margin": 0.2})


@pytest.mark.parametrize("template", [THREE_D, WELL_CLEAR_3D], ids=["paper-region", "well-clear-region"])
def test_the_3d_law_agrees_with_the_scalar_path(template):
    scenarios = _encounters(15, seed=31, template=template)
    assert _worst(scenarios, "pncag") <= 1e-9
    rows = _rows_of(scenarios, "pncag")
    assert any(r["time_avoiding_vertically_s"] > 0.0 for r in rows)
    assert compiled.unsupported(scenarios[0], "pncag", "truth") is None


def test_the_f3442_region_agrees_with_the_scalar_path_in_2d_and_3d():
    flat = _encounters(8, seed=34, template=_with(TEMPLATE, guidance={"region": "f3442", "region_margin": 0.2}))
    tall = _encounters(8, seed=35, template=_with(THREE_D, guidance={"region": "f3442", "region_margin": 0.2}))
    assert _worst(flat, "pncag") <= 1e-9 and _worst(tall, "pncag") <= 1e-9


def test_the_3d_law_in_wind_bounded_and_with_a_look_ahead_agrees():
    template = _with(
        WELL_CLEAR_3D, guidance={"max_accel_mps2": 3.0, "lookahead_s": 25.0}, environment={"wind_mps": [8.0, -5.0, 0.0]}
    )
    scenarios = _encounters(10, seed=32, template=template)
    assert _worst(scenarios, "pncag") <= 1e-9
    assert all(r["max_accel_cmd_mps2"] <= 3.0 + 1e-12 for r in _rows_of(scenarios, "pncag"))


def test_the_3d_law_avoiding_horizontally_agrees():
    """Intruders far off in height and a narrow operating band, so that Eq. (73) takes the horizontal plane."""
    template = _with(WELL_CLEAR_3D, guidance={"altitude_min_m": 1400.0, "altitude_max_m": 1600.0})
    scenarios = _encounters(10, seed=33, template=template)
    assert _worst(scenarios, "pncag") <= 1e-9
    assert any(r["time_avoiding_horizontally_s"] > 0.0 for r in _rows_of(scenarios, "pncag"))


def test_mvp_in_2d_and_3d_and_the_3d_unequipped_flight_agree_with_the_scalar_path():
    flat = _encounters(15, seed=7)
    tall = _encounters(15, seed=8, template=THREE_D)
    assert _worst(flat, "mvp") <= 1e-9
    assert _worst(tall, "mvp") <= 1e-9
    assert _worst(tall, "none") <= 1e-9
    # the sample covers resolutions in both planes (in 3D, within 100 m of height, the vertical change is the
    # smaller) and a flight with none
    rows = _rows_of(tall, "mvp")
    assert any(r["time_avoiding_vertically_s"] > 0.0 for r in rows)
    flat_rows = _rows_of(flat, "mvp")
    assert any(r["time_avoiding_horizontally_s"] > 0.0 for r in flat_rows)
    assert any(r["time_in_avoidance_s"] == 0.0 for r in rows + flat_rows)


@pytest.mark.parametrize(
    "tables",
    [
        {"environment": {"wind_mps": [12.0, -7.0, 0.0]}},
        {"mvp": {"resume": "route", "route_lookahead_s": 15.0}},
        {"mvp": {"speed": False}},
        {"mvp": {"lookahead_s": 20.0, "margin": 1.2}},
        {"mvp": {"time_constant_s": 8.0, "max_speed_change_fraction": 0.05}},
        {"guidance": {"max_accel_mps2": 2.0}},
        {"mvp": {"one_sided": True}},
    ],
    ids=["wind", "route", "heading-only", "short-lookahead", "slow-tau", "bounded", "one-sided"],
)
def test_each_option_of_mvp_agrees_with_the_scalar_path(tables):
    assert _worst(_encounters(6, seed=21, template=_with(TEMPLATE, **tables)), "mvp") <= 1e-9
    tall = _encounters(6, seed=22, template=_with(THREE_D, **tables))
    assert _worst(tall, "mvp") <= 1e-9
    if "guidance" in tables:  # the bound holds on the compiled path too
        assert all(r["max_accel_cmd_avoidance_mps2"] <= 2.0 + 1e-12 for r in _rows_of(tall, "mvp"))
    if "one_sided" in tables.get("mvp", {}):  # the rule is exercised: it changes some of these 3D flights
        plain = _rows_of(_encounters(6, seed=22, template=THREE_D), "mvp")
        assert any(a["vmd_m"] != b["vmd_m"] for a, b in zip(_rows_of(tall, "mvp"), plain, strict=True))


def test_vertical_only_resolutions_agree_with_the_scalar_path():
    tall = _encounters(8, seed=23, template=_with(THREE_D, mvp={"directions": "vertical"}))
    assert _worst(tall, "mvp") <= 1e-9
    assert any(r["time_avoiding_vertically_s"] > 0.0 for r in _rows_of(tall, "mvp"))


def test_encounter_model_intruders_in_3d_agree_with_the_scalar_path():
    """MIT LL intruders (Hermite tables) at the campaign defaults (the 3D law, its well-clear region), with MVP
    and unequipped."""
    import tempfile
    from pathlib import Path

    from pncag_fdm.studies.campaign import draw_encounter, encounter_model, load_campaign

    text = (
        '[campaign]\nname = "t"\nencounters = 6\nseed = 5\navoidance = ["none", "mvp"]\n'
        '[encounters]\nsource = "mit-ll-uncor"\nt_cpa_s = 40.0\nduration_s = 60.0\n[simulation]\ndt_s = 0.05\n'
    )
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "c.toml"
        p.write_text(text)
        cfg = load_campaign(p)
        model = encounter_model(cfg)
        scenarios = [draw_encounter(cfg, i, model)[0] for i in range(6)]
    assert all(sc.guidance.law == "3d" and sc.guidance.region == "do365" for sc in scenarios)
    for avoidance in ("pncag", "mvp", "none"):
        assert _worst(scenarios, avoidance) <= 1e-9, avoidance


def test_shipped_scenarios_with_a_turning_intruder_or_a_climb_agree():
    from pncag_fdm.scenarios.loader import load_scenario

    for name in ("turning-intruder-2d", "climbing-intruder-3d", "paper-3d-case1-fig16"):
        sc = load_scenario(name)
        for avoidance in ("mvp", "none"):
            if compiled.unsupported(sc, avoidance, "truth") is not None:
                continue
            a = summary_row(run(sc, model="point-mass", avoidance=avoidance, sensor="truth"))
            b = compiled.fly(sc, avoidance)
            assert set(a) == set(b)
            for k, x in a.items():
                if isinstance(x, float):
                    assert abs(x - b[k]) <= 1e-9 * max(1.0, abs(x)), (name, avoidance, k)
                else:
                    assert x == b[k], (name, avoidance, k)


@pytest.mark.slow
@pytest.mark.parametrize(
    ("template", "avoidance"),
    [
        (THREE_D, "pncag"),
        (WELL_CLEAR_3D, "pncag"),
        (TEMPLATE, "mvp"),
        (THREE_D, "mvp"),
        (THREE_D, "none"),
        (_with(THREE_D, environment={"wind_mps": [9.0, 4.0, 0.0]}), "mvp"),
    ],
    ids=["pncag-3d-paper", "pncag-3d-well-clear", "mvp-2d", "mvp-3d", "none-3d", "mvp-3d-wind"],
)
def test_a_thousand_random_encounters_agree_with_the_scalar_path_to_1e_9(template, avoidance):
    assert _worst(_encounters(1000, seed=2026, template=template), avoidance) <= 1e-9


def test_what_the_compiled_path_flies_and_refuses():
    flat = _encounters(1, seed=3)[0]
    tall = _encounters(1, seed=3, template=THREE_D)[0]
    assert compiled.unsupported(flat, "mvp", "truth") is None
    assert compiled.unsupported(tall, "mvp", "truth") is None
    assert compiled.unsupported(tall, "none", "truth") is None
    assert compiled.unsupported(tall, "pncag", "truth") is None
    assert compiled.unsupported(tall, "mvp", "radar") is None
    assert compiled.unsupported(tall, "pncag", "radar") is None
    assert compiled.unsupported(tall, "none", "radar") is None
    assert compiled.unsupported(flat, "other", "truth") == "avoidance 'other'"


def test_the_three_coordinate_hypot_is_pythons_to_the_bit():
    from pncag_fdm.studies.compiled.common import hypot3

    rng = np.random.default_rng(1)
    v = rng.normal(size=(20000, 3)) * 10.0 ** rng.integers(-3, 6, (20000, 3))
    v[::7, 1] = 0.0  # a zero coordinate, as a command with no vertical part
    assert all(hypot3(a, b, c) == math.hypot(a, b, c) for a, b, c in v)
    assert hypot3(0.0, 0.0, 0.0) == 0.0 and hypot3(2.0, -3.0, 6.0) == 7.0
    assert math.isinf(hypot3(1.0, math.inf, math.nan)) and math.isnan(hypot3(math.nan, 1.0, 2.0))


def test_the_sample_times_are_the_models_sequential_sums_to_the_bit():
    from pncag_fdm.studies.compiled.common import sample_times

    for dt, total in ((0.01, 20000), (0.05, 4001), (1.0 / 120.0, 36000), (0.1, 0)):
        t = 0.0  # the point-mass model's clock: t += dt at every step
        expected = [t]
        for _ in range(total):
            t += dt
            expected.append(t)
        got = sample_times(dt, np.int64(total))
        assert got.shape == (total + 1,) and got.tolist() == expected


def test_every_named_parameter_of_the_kernel_is_read():
    import inspect
    import re

    from pncag_fdm.studies.compiled import baseline as compiled_baseline

    source = inspect.getsource(compiled_baseline.kernel)
    assert set(re.findall(r"\b_B\.(\w+)", source)) == set(compiled_baseline.BASELINE_PARAMS)
    assert not re.search(r"\b(params|wc|line)\[\d", source)
