"""Parametric encounters: the drawn geometry is exact for the straight unequipped flights."""

import math

import numpy as np
import pytest

from pncag_fdm.core.errors import ScenarioError
from pncag_fdm.encounters.parametric import check_parametric, parametric_encounter
from pncag_fdm.evaluation.metrics import summarize
from pncag_fdm.scenarios.loader import from_mapping
from pncag_fdm.sim.loop import run

SPEC = {
    "hmd_m": [-600.0, 600.0],
    "vmd_m": [-100.0, 100.0],
    "t_cpa_s": [60.0, 120.0],
    "own_speed_mps": [60.0, 120.0],
    "intruder_speed_mps": [40.0, 100.0],
    "relative_heading_deg": [0.0, 360.0],
    "intruder_vertical_rate_mps": [-3.0, 3.0],
    "own_altitude_m": 1500.0,
}
TEMPLATE = {
    "origin_lat_deg": 40.0,
    "origin_lon_deg": -75.0,
    "guidance": {"law": "3d", "safety_radius_m": 1300.0, "safety_half_height_m": 150.0,
                 "altitude_min_m": 300.0, "altitude_max_m": 3000.0},
    "simulation": {"dt_s": 0.01},
}  # fmt: skip


@pytest.mark.parametrize("index", range(8))
def test_hmd_vmd_and_t_cpa_are_exact_for_the_straight_flights(index):
    rng = np.random.default_rng(np.random.SeedSequence(0, spawn_key=(index,)))
    ranges = check_parametric(SPEC, where="c.toml")
    mapping, drawn = parametric_encounter(rng, ranges, TEMPLATE, name=f"p{index}")
    sc = from_mapping(mapping, where="<p>")
    own, intr = sc.ownship.initial_state(), sc.intruders[0]
    t = drawn["drawn_t_cpa_s"]
    po = np.add(own.position_m, np.multiply(own.velocity_mps, t))
    pi = np.asarray(intr.state_at(t).position_m)
    rel = np.subtract(own.velocity_mps, intr.state_at(0.0).velocity_mps)[:2]
    # the horizontal closest approach of the straight flights is at t_cpa: the separation is across rel
    sep = (pi - po)[:2]
    assert abs(sep @ rel) <= 1e-9 * np.linalg.norm(sep) * np.linalg.norm(rel) + 1e-9
    assert math.hypot(*sep) == pytest.approx(abs(drawn["drawn_hmd_m"]), abs=1e-6)
    assert pi[2] - po[2] == pytest.approx(drawn["drawn_vmd_m"], abs=1e-6)
    right = np.array([rel[1], -rel[0]])  # positive HMD: to the right of v_own - v_intruder
    assert np.sign(sep @ right) == np.sign(drawn["drawn_hmd_m"])
    # and flown unequipped on the point mass, the summary's figures agree
    s = summarize(run(sc, model="point-mass", avoidance="none"))
    assert s["intruders"][0]["min_horizontal_range_m"] == pytest.approx(abs(drawn["drawn_hmd_m"]), abs=0.05)


def test_fixed_values_and_one_line_errors():
    ranges = check_parametric({**SPEC, "hmd_m": 0.0, "relative_heading_deg": 180.0}, where="c.toml")
    assert ranges["hmd_m"] == (0.0, 0.0)
    _, drawn = parametric_encounter(np.random.default_rng(0), ranges, TEMPLATE, name="x")
    assert drawn["drawn_hmd_m"] == 0.0 and drawn["drawn_relative_heading_deg"] == 180.0
    for bad, key in (
        ({**SPEC, "hmd_m": [5.0, 1.0]}, "encounters.hmd_m"),
        ({**SPEC, "t_cpa_s": 0.0}, "encounters.t_cpa_s"),
        ({**SPEC, "own_altitude_m": [1.0, 2.0]}, "encounters.own_altitude_m"),
        ({**SPEC, "vmd": 1.0}, "encounters.vmd"),
        ({k: v for k, v in SPEC.items() if k != "vmd_m"}, "encounters.vmd_m"),
        ({**SPEC, "intruder_speed_mps": [-1.0, 5.0]}, "encounters.intruder_speed_mps"),
    ):
        with pytest.raises(ScenarioError, match=f"c.toml: (missing )?key '{key}'") as err:
            check_parametric(bad, where="c.toml")
        assert "\n" not in str(err.value)
