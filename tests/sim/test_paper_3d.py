"""The paper's 3D cases (Section 6, Figs. 16-19, reconstructed obstacles) and other 3D encounters,
on the point-mass model with perfect information."""

import numpy as np
import pytest

from pncag_fdm.evaluation.metrics import summarize
from pncag_fdm.guidance.types import Mode
from pncag_fdm.scenarios.loader import load_scenario
from pncag_fdm.sim.loop import run

# Figs. 16 and 18: "collision avoidance takes place about the vertical direction"; Figs. 17 and 19:
# "achieved in the horizontal direction" (Section 6.5, text under Table 6).
PAPER_3D = {
    "paper-3d-case1-fig16": "vertical",
    "paper-3d-case1-fig17": "horizontal",
    "paper-3d-case2-fig18": "vertical",
    "paper-3d-case2-fig19": "horizontal",
}


@pytest.fixture(scope="module")
def flown():
    out = {}
    for name in PAPER_3D:
        r = run(load_scenario(name))
        out[name] = (r, summarize(r))
    return out


@pytest.mark.parametrize("name", list(PAPER_3D))
def test_paper_3d_case_avoids_in_the_papers_plane(flown, name):
    result, s = flown[name]
    assert s["min_normalized_separation"] >= 0.99
    assert s["reached_goal"]
    assert not s["nmac"]
    plane = PAPER_3D[name]
    t_avoid = s["time_in_avoidance_s"]
    assert t_avoid > 60.0
    assert s[f"time_avoiding_{plane}ly_s"] >= 0.9 * t_avoid
    # consistent with the deviations: the avoiding plane's deviation dominates. The vertical reference is
    # the straight descent from 5.49 km to 4.31 km, so horizontal cases deviate a little vertically too
    # (PN on the goal's line of sight after the avoidance), but far less than R_h.
    if plane == "vertical":
        assert s["max_vertical_deviation_m"] > 0.5 * 304.8
        assert s["max_lateral_deviation_m"] < 0.05 * 1000.0
    else:
        assert s["max_lateral_deviation_m"] > 0.5 * 1000.0
        assert s["max_vertical_deviation_m"] < 0.25 * 304.8


@pytest.mark.parametrize("name", list(PAPER_3D))
def test_relative_speed_constant_in_avoidance(flown, name):
    """a_h and a_v act normal to v_rel: |v_rel| is constant while the intruder flies straight."""
    result, _ = flown[name]
    c = result.columns
    avoid = c["mode"] == Mode.AVOIDANCE
    u = np.column_stack([c[f"own_v{a}_mps"] - c[f"int0_v{a}_mps"] for a in "xyz"])[avoid]
    vrel = np.linalg.norm(u, axis=1)
    assert np.ptp(vrel) / vrel.mean() <= 1e-6


@pytest.mark.parametrize("name", ["climbing-intruder-3d", "level-in-band-3d", "two-intruders-3d"])
def test_other_3d_encounters_avoid(name):
    s = summarize(run(load_scenario(name)))
    assert s["reached_goal"]
    assert s["min_normalized_separation"] >= 0.99
    assert not s["nmac"]
    if name.startswith("two-"):
        assert all(p["time_as_threat_s"] > 10.0 for p in s["intruders"])


@pytest.mark.parametrize("name", ["paper-3d-case1-fig17", "paper-3d-case2-fig18"])
def test_fixed_step_agrees_with_continuous_law_3d(name):
    """As in 2D: the sampled law and the continuous law agree within 1e-3 in minimum range and t_cpa."""
    sc = load_scenario(name)
    a = summarize(run(sc, model="point-mass"))
    b = summarize(run(sc, model="point-mass-continuous"))
    assert a["min_range_m"] == pytest.approx(b["min_range_m"], rel=1e-3)
    assert a["t_cpa_s"] == pytest.approx(b["t_cpa_s"], rel=1e-3)
