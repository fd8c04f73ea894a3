"""Encounters paired from the encounter model: geometry at closest approach and importance weights."""

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.stats import kstest

from pncag_fdm.core.units import FT
from pncag_fdm.encounters import EncounterModel
from pncag_fdm.encounters.pairing import (
    HMD_EDGES_FT,
    HMD_PROPOSAL,
    pair_encounter,
    piecewise_uniform,
    relative_heading,
    vrel_norm,
)
from pncag_fdm.scenarios.intruders import TrajectoryIntruder


@pytest.fixture(scope="module")
def model():
    return EncounterModel.shipped()


@pytest.mark.parametrize(("s0", "s1"), [(50.0, 50.0), (51.4, 77.2), (30.4, 91.6), (100.0, 0.0)])
def test_vrel_norm_is_the_integral_of_the_relative_speed(s0, s1):
    """4 S E(m) with E in the parameter m equals the quadrature over the heading (README section 6)."""
    exact = quad(lambda p: math.hypot(s1 * math.sin(p), s1 * math.cos(p) - s0), 0.0, 2.0 * math.pi, epsabs=1e-12)[0]
    assert vrel_norm(s0, s1) == pytest.approx(exact, rel=1e-10)


def test_headings_are_drawn_in_proportion_to_the_relative_speed():
    """KS test (seed 0, 4000 draws) against the CDF of the density |V_int(psi) - V_own| / vrel_norm."""
    rng = np.random.default_rng(0)
    s0, s1 = 60.0, 45.0
    draws = np.array([relative_heading(rng, s0, s1) for _ in range(4000)])
    total = vrel_norm(s0, s1)

    def cdf(x):
        return np.array([quad(lambda p: math.hypot(s1 * math.sin(p), s1 * math.cos(p) - s0), 0.0, v)[0]
                         for v in np.atleast_1d(x)]) / total  # fmt: skip

    assert kstest(draws, cdf).pvalue > 1e-3


def test_hmd_weights_turn_the_proposal_into_the_uniform_nominal():
    """The weighted share of each proposal bin equals its share of the uniform nominal (20,000 draws)."""
    rng = np.random.default_rng(1)
    hmax = HMD_EDGES_FT[-1]
    h, q = zip(*(piecewise_uniform(rng, HMD_EDGES_FT, HMD_PROPOSAL) for _ in range(20_000)), strict=True)
    h, w = np.array(h), (1.0 / (2.0 * hmax)) / np.array(q)
    k = np.searchsorted(HMD_EDGES_FT, h, side="right") - 1
    for b in range(len(HMD_PROPOSAL)):
        share = w[k == b].sum() / len(h)
        nominal = (HMD_EDGES_FT[b + 1] - HMD_EDGES_FT[b]) / (2.0 * hmax)
        assert share == pytest.approx(nominal, rel=0.05, abs=2e-3)


@pytest.mark.parametrize("index", range(6))
def test_the_drawn_geometry_holds_at_closest_approach(model, index):
    rng = np.random.default_rng(np.random.SeedSequence(3, spawn_key=(index,)))
    enc = pair_encounter(model, rng, own_speed_mps=60.0, own_altitude_m=1000.0)
    intr = TrajectoryIntruder("i", enc.times_s, enc.positions_m, enc.velocities_mps)
    t = enc.t_cpa_s
    own = np.array([0.0, 60.0 * t, 1000.0])
    s = intr.state_at(t)
    sep = np.asarray(s.position_m) - own
    rel = np.array([0.0, 60.0]) - np.asarray(s.velocity_mps)[:2]
    assert abs(sep[:2] @ rel) < 1e-6 * np.linalg.norm(rel)  # across the relative velocity
    assert math.hypot(*sep[:2]) == pytest.approx(abs(enc.hmd_m), abs=1e-6)
    assert sep[2] == pytest.approx(enc.vmd_m, abs=1e-6)
    heading = math.degrees(math.atan2(s.velocity_mps[0], s.velocity_mps[1])) % 360.0
    assert heading == pytest.approx(enc.intruder_heading_deg, abs=1e-6)
    assert enc.weight > 0.0 and math.isfinite(enc.weight)
    # the intruder's layer is the one of its altitude at closest approach (layers in ft AGL)
    agl_ft = (1000.0 + enc.vmd_m) / FT
    edges = model.boundaries[2]
    assert edges[enc.bins[2]] <= max(agl_ft, edges[0]) <= edges[enc.bins[2] + 1]
