"""The compiled table functions against what they replace: SciPy's Hermite spline and the rates loop, bit for bit."""

import math

import numpy as np
import pytest
from scipy.interpolate import CubicHermiteSpline

from pncag_fdm.encounters.pairing import HMD_EDGES_FT, HMD_PROPOSAL, VMD_EDGES_FT, VMD_PROPOSAL, piecewise_uniform
from pncag_fdm.scenarios.intruders import TrajectoryIntruder
from pncag_fdm.scenarios.tables import hermite_track, integrate_rates


def _scipy_track(times, pos, vel, tq):
    """``TrajectoryIntruder.track`` as it was on SciPy: the spline inside, straight flight beyond the ends."""
    spline = CubicHermiteSpline(times, pos, vel, axis=0)
    deriv = spline.derivative()
    inside = np.clip(tq, times[0], times[-1])
    v = deriv(inside)
    return spline(inside) + v * (tq - inside)[:, None], v


def _random_table(rng, n):
    times = np.cumsum(rng.uniform(0.05, 3.0, n)) - 1.0
    pos = rng.normal(0.0, 3000.0, (n, 3))
    vel = rng.normal(0.0, 150.0, (n, 3))
    return times, pos, vel


@pytest.mark.parametrize("seed", range(20))
def test_hermite_track_is_scipys_spline_to_the_bit(seed):
    """At random times, at every node, at both ends and beyond them: the same floats as SciPy's spline."""
    rng = np.random.default_rng(seed)
    times, pos, vel = _random_table(rng, int(rng.integers(2, 60)))
    tq = np.concatenate([rng.uniform(times[0] - 20.0, times[-1] + 20.0, 400), times, [times[0], times[-1]]])
    p, v = hermite_track(times, pos, vel, tq)
    p_ref, v_ref = _scipy_track(times, pos, vel, tq)
    assert np.array_equal(p, p_ref) and np.array_equal(v, v_ref)


def _rates_loop(position, v, psi, t, rates, substeps):
    """The rates integration as a Python loop over substeps (Simpson on the velocity; the speed stops at 0)."""
    x, y, z = position

    def velocity(v, psi, hdot):
        vh = math.sqrt(max(v * v - hdot * hdot, 0.0))
        return (vh * math.cos(psi), vh * math.sin(psi), hdot)

    times, pos, vel = [float(t[0])], [(x, y, z)], [velocity(v, psi, rates[1][0])]
    for k in range(len(t) - 1):
        a, hdot, w = rates[0][k], rates[1][k], rates[2][k]
        h = (t[k + 1] - t[k]) / substeps
        for j in range(substeps):
            v0 = velocity(v, psi, hdot)
            vm = velocity(max(v + 0.5 * h * a, 0.0), psi + 0.5 * h * w, hdot)
            v, psi = max(v + h * a, 0.0), psi + h * w
            v1 = velocity(v, psi, hdot)
            x += h / 6.0 * (v0[0] + 4.0 * vm[0] + v1[0])
            y += h / 6.0 * (v0[1] + 4.0 * vm[1] + v1[1])
            z += h / 6.0 * (v0[2] + 4.0 * vm[2] + v1[2])
            times.append(float(t[k] + (j + 1) * h))
            pos.append((x, y, z))
            vel.append(v1)
    return np.array(times), np.array(pos), np.array(vel)


@pytest.mark.parametrize("seed", range(12))
def test_integrated_rates_are_the_loops_to_the_bit(seed):
    """Random controls with steady spans (no speed change, no turn, where one velocity serves every substep),
    turns, climbs, and a deceleration that stops the aircraft: the loop's floats."""
    rng = np.random.default_rng(100 + seed)
    n = int(rng.integers(2, 80))
    t = np.arange(n, dtype=float) * rng.uniform(0.5, 2.0)
    a = np.where(rng.random(n - 1) < 0.5, 0.0, rng.normal(0.0, 2.0, n - 1))
    w = np.where(rng.random(n - 1) < 0.5, 0.0, rng.normal(0.0, 0.05, n - 1))
    hdot = np.where(rng.random(n - 1) < 0.3, 0.0, rng.normal(0.0, 5.0, n - 1))
    if seed % 3 == 0:
        a[n // 2 :] = -30.0  # the speed reaches zero and stays there
    v0, psi0 = float(rng.uniform(20.0, 250.0)), float(rng.uniform(-math.pi, math.pi))
    start = tuple(float(c) for c in rng.normal(0.0, 1000.0, 3))
    substeps = int(rng.integers(1, 25))
    got = integrate_rates(*start, v0, psi0, t, a, hdot, w, substeps)
    ref = _rates_loop(start, v0, psi0, t, (a, hdot, w), substeps)
    for g, r in zip(got, ref, strict=True):
        assert np.array_equal(g, r)
    if seed % 3 == 0:
        assert np.all(np.isfinite(got[1])) and np.linalg.norm(got[2][-1, :2]) == 0.0


def test_from_rates_builds_its_table_with_the_compiled_integration():
    rng = np.random.default_rng(7)
    t = np.arange(31.0)
    a, hdot, w = rng.normal(0.0, 1.0, 30), rng.normal(0.0, 3.0, 30), rng.normal(0.0, 0.02, 30)
    tr = TrajectoryIntruder.from_rates("a", (1.0, 2.0, 3.0), 120.0, 0.4, 0.0, t, a, hdot, w, substeps=10)
    ref = _rates_loop((1.0, 2.0, 3.0), 120.0, 0.4, t, (a, hdot, w), 10)
    assert np.array_equal(tr.times_s, ref[0]) and np.array_equal(tr.positions_m, ref[1])
    assert np.array_equal(tr.velocities_mps, ref[2])


def test_a_two_row_table_without_velocities_flies_its_secant():
    tr = TrajectoryIntruder("x", (0.0, 10.0), ((0.0, 0.0, 0.0), (1000.0, -500.0, 100.0)))
    p, v = tr.track(np.array([-5.0, 0.0, 4.0, 10.0, 12.0]))
    assert np.allclose(v, [100.0, -50.0, 10.0], rtol=0.0, atol=1e-12)
    assert np.allclose(p[2], [400.0, -200.0, 40.0], rtol=0.0, atol=1e-9)
    assert np.allclose(p[0], [-500.0, 250.0, -50.0], rtol=0.0, atol=1e-9)


@pytest.mark.parametrize(("edges", "proposal"), [(HMD_EDGES_FT, HMD_PROPOSAL), (VMD_EDGES_FT, VMD_PROPOSAL)])
def test_proposal_bins_are_drawn_as_numpys_choice_draws_them(edges, proposal):
    """The bin from one ``random()`` on the normalised cumulative sum: ``Generator.choice``'s draw, and the
    generator left in the same state (so the rest of the encounter is drawn the same)."""
    p = np.asarray(proposal, float) / sum(proposal)
    for seed in range(3000):
        a, b = np.random.default_rng(seed), np.random.default_rng(seed)
        value, density = piecewise_uniform(a, edges, proposal)
        k = int(b.choice(len(p), p=p))
        assert value == b.uniform(edges[k], edges[k + 1])
        assert density == p[k] / (edges[k + 1] - edges[k])
        assert a.random() == b.random()
