"""Loss of well clear (REFERENCE.md section 3: RTCA DO-365 Phase I, ASTM F3442) on closed-form encounters."""

import math

import numpy as np
import pytest

from pncag_fdm.core.units import FT
from pncag_fdm.evaluation.metrics import DO365, F3442, loss_of_well_clear, summarize
from pncag_fdm.scenarios.loader import load_scenario
from pncag_fdm.sim.loop import run


def test_head_on_losses_begin_where_the_definitions_say():
    """paper-2d-case2 unequipped: head-on from 16,667 m at a closure of 250 m/s, co-altitude (REFERENCE.md
    section 2). DO-365 is lost when tau_mod = (d^2 - DMOD^2) / (d V) reaches 35 s, i.e. at
    d = (35 V + sqrt((35 V)^2 + 4 DMOD^2)) / 2; F3442 at d = 2000 ft."""
    s = summarize(run(load_scenario("paper-2d-case2"), model="point-mass", avoidance="none"))
    v, dmod = 250.0, 4000.0 * FT
    d_do365 = (35.0 * v + math.sqrt((35.0 * v) ** 2 + 4.0 * dmod**2)) / 2.0
    dt = 0.01  # the flight's sample step: the first sample at or past the boundary
    assert s["lowc_do365"] and s["t_first_lowc_do365_s"] == pytest.approx((16667.0 - d_do365) / v, abs=dt)
    assert s["lowc_f3442"] and s["t_first_lowc_f3442_s"] == pytest.approx((16667.0 - 2000.0 * FT) / v, abs=dt)
    i = s["intruders"][0]
    # a collision course sampled every 0.01 s at a closure of 250 m/s: within 1.25 m at the sample
    assert i["hmd_m"] < 1.25 and i["vmd_m"] == 0.0 and i["lowc_do365"]


def test_equipped_with_the_papers_1_km_circle_loses_do365_well_clear_but_not_f3442():
    """R_p = 1 km (3281 ft) lies inside DO-365's 4000 ft and outside F3442's 2000 ft (REFERENCE.md section 3)."""
    s = summarize(run(load_scenario("paper-2d-case2"), model="point-mass"))
    assert s["lowc_do365"] and not s["lowc_f3442"]
    assert s["time_in_lowc_f3442_s"] == 0.0 and s["t_first_lowc_f3442_s"] is None


@pytest.mark.parametrize(
    ("s", "v", "dz", "do365", "f3442"),
    [
        ((4000.0 * FT, 0.0), (0.0, 0.0), 450.0 * FT, True, False),  # on DMOD and ZTHR: inclusive
        ((4000.0 * FT + 0.01, 0.0), (0.0, 0.0), 0.0, False, False),  # just outside, not closing
        ((2000.0 * FT, 0.0), (0.0, 0.0), 250.0 * FT, True, True),
        ((1000.0, 0.0), (0.0, 0.0), 450.0 * FT + 0.01, False, False),  # vertically clear
        ((3000.0, 0.0), (-86.0, 0.0), 0.0, True, False),  # tau_mod = (DMOD^2 - s^2)/(s . v) = 29.1 s
        ((3000.0, 0.0), (-50.0, 0.0), 0.0, False, False),  # tau_mod = 50.1 s
        ((3000.0, 1300.0), (-100.0, 0.0), 0.0, False, False),  # closing fast but HMD 1300 m > HMD*
        ((3000.0, 0.0), (50.0, 0.0), 0.0, False, False),  # opening
    ],
)
def test_the_definitions_at_single_points(s, v, dz, do365, f3442):
    args = ([s[0]], [s[1]], [v[0]], [v[1]], [dz])
    assert bool(loss_of_well_clear(*args, DO365)[0]) is do365
    assert bool(loss_of_well_clear(*args, F3442)[0]) is f3442


def test_tau_mod_of_the_closing_cases_is_what_the_table_says():
    dmod = DO365.dmod_m
    assert (dmod**2 - 3000.0**2) / (3000.0 * -86.0) == pytest.approx(29.1, abs=0.05)
    assert (dmod**2 - 3000.0**2) / (3000.0 * -50.0) == pytest.approx(50.1, abs=0.05)
    # the boundary: the closure at which tau_mod is 35 s exactly loses well clear (inclusive)
    v35 = (3000.0**2 - dmod**2) / (3000.0 * 35.0)
    assert np.all(loss_of_well_clear([3000.0], [0.0], [-v35 * (1 + 1e-12)], [0.0], [0.0], DO365))
    assert not np.any(loss_of_well_clear([3000.0], [0.0], [-v35 * (1 - 1e-9)], [0.0], [0.0], DO365))


def test_a_flat_row_joins_an_intruders_tracks_whatever_their_number():
    """Three track slots are a list of slots, not a vector (they once became int0_tracks_x, _y, _z)."""
    from pncag_fdm.evaluation.metrics import flatten_summary

    for tracks, joined in (([0], "0"), ([0, 2], "0;2"), ([0, 2, 5], "0;2;5"), ([1, 2, 3, 4], "1;2;3;4")):
        row = flatten_summary({"miss_m": [1.0, 2.0, 3.0], "intruders": [{"tracks": tracks}]})
        assert row["int0_tracks"] == joined and "int0_tracks_x" not in row
        assert (row["miss_m_x"], row["miss_m_y"], row["miss_m_z"]) == (1.0, 2.0, 3.0)
