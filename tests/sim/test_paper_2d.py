"""The paper's 2D cases (Section 5, Figs. 4-6, reconstructed obstacles) on the point-mass model."""

import math

import numpy as np
import pytest

from pncag_fdm.evaluation.metrics import summarize
from pncag_fdm.guidance.analysis import final_time, linear_solution, tangent_range
from pncag_fdm.guidance.types import Mode
from pncag_fdm.sim.loop import run


def _initial_command(sc):
    """Eq. (23) at t = 0: a = N C / t_f with C = v_rel gamma_0 (Eq. 20) and t_f of Eq. (34)."""
    own = sc.ownship.initial_state()
    intr = sc.intruders[0].state_at(0.0)
    rx, ry = intr.position_m[0] - own.position_m[0], intr.position_m[1] - own.position_m[1]
    ux, uy = own.velocity_mps[0] - intr.velocity_mps[0], own.velocity_mps[1] - intr.velocity_mps[1]
    r_t, v_rel = math.hypot(rx, ry), math.hypot(ux, uy)
    r_p = sc.guidance.safety_radius_m
    n = sc.guidance.navigation_constant
    off = abs(math.atan2(rx * uy - ry * ux, rx * ux + ry * uy))  # angle of v_rel from the LOS
    gamma0 = math.asin(r_p / r_t) - off  # from v_rel to the tangent on the near side
    tf = final_time(0.0, tangent_range(r_t, r_p), v_rel, gamma0, n, r_p)
    _, _, a0 = linear_solution(0.0, tf, v_rel * gamma0, n)
    return float(a0)


@pytest.fixture(scope="module")
def flown(paper_2d):
    return {c: (sc, run(sc)) for c, sc in paper_2d.items()}


@pytest.mark.parametrize("case", [1, 2, 3])
def test_paper_case_avoids(flown, case):
    sc, result = flown[case]
    s = summarize(result)
    assert s["min_normalized_separation"] >= 0.99
    assert s["reached_goal"] and s["end_reason"] == "goal"
    assert s["mode_switches"] <= 4
    assert not s["nmac"]
    c = result.columns
    avoid = c["mode"] == Mode.AVOIDANCE
    assert avoid.sum() > 100
    vrel = np.hypot(c["own_vx_mps"] - c["int0_vx_mps"], c["own_vy_mps"] - c["int0_vy_mps"])[avoid]
    assert np.ptp(vrel) / vrel.mean() <= 1e-6


@pytest.mark.parametrize("case", [1, 2, 3])
def test_avoidance_command_bounded_by_eq23(flown, case):
    """max |a| in avoidance <= 1.5 x Eq. (23)'s initial command; the law starts close to it
    (Eq. 23 is the small-angle solution: the reconstructed cases start at gamma_0 <= 0.1 rad, where
    the linearisation errors are of order gamma_0^2, a few per cent)."""
    sc, result = flown[case]
    s = summarize(result)
    a0 = _initial_command(sc)
    assert s["max_accel_cmd_avoidance_mps2"] <= 1.5 * a0
    first = abs(result.columns["a_h_cmd_mps2"][0])
    assert first == pytest.approx(a0, rel=0.05)


def test_head_on_turns_right(flown):
    """Case II is head-on: the tie turns right (east when flying north), 14 CFR 91.113(e)."""
    _, result = flown[2]
    assert result.columns["side"][0] == -1
    assert result.columns["own_x_m"].max() > 900.0 and result.columns["own_x_m"].min() > -1e-6


def test_two_intruders_one_after_the_other():
    from pncag_fdm.scenarios.loader import load_scenario

    s = summarize(run(load_scenario("two-intruders-2d")))
    assert s["reached_goal"] and s["min_normalized_separation"] >= 0.99
    assert all(p["time_as_threat_s"] > 10.0 for p in s["intruders"])
    assert s["mode_switches"] <= 4
