"""Campaign statistics: Wilson intervals, risk ratios with paired analytic and bootstrap intervals."""

import numpy as np
import pytest

from pncag_fdm.evaluation.statistics import ratio, weighted_proportion


def test_unweighted_proportion_is_the_wilson_interval():
    """10 of 100: Wilson 95 % interval [0.0552, 0.1744] (Wilson 1927; e.g. Newcombe 1998, Table I, method 3)."""
    p = weighted_proportion([True] * 10 + [False] * 90)
    assert p.p == 0.1 and p.n_eff == 100.0 and p.events == 10
    assert p.ci95 == pytest.approx((0.0552, 0.1744), abs=5e-5)
    zero = weighted_proportion([False] * 50)
    assert zero.p == 0.0 and zero.ci95[0] == 0.0 and zero.ci95[1] == pytest.approx(0.0713, abs=5e-5)


def test_weights_enter_the_probability_and_the_effective_size():
    w = np.array([1.0, 3.0, 1.0, 3.0])
    p = weighted_proportion([True, False, False, True], w)
    assert p.p == pytest.approx(0.5) and p.n_eff == pytest.approx(64.0 / 20.0)
    with pytest.raises(ValueError, match="weights"):
        weighted_proportion([True, False], [1.0, -1.0])


def test_identical_pairs_give_a_ratio_of_one_with_no_spread():
    x = np.arange(200) % 10 == 0
    r = ratio(x, x, rng=np.random.default_rng(0))
    assert r.ratio == 1.0 and r.ci95_analytic == (1.0, 1.0) and r.ci95_bootstrap == (1.0, 1.0)
    assert r.induced == 0 and r.resolved == 0


def test_induced_and_resolved_events_and_the_undefined_ratio():
    a = [True, False, True, False]
    b = [False, True, True, False]
    r = ratio(a, b, weights=[2.0, 3.0, 1.0, 1.0], bootstrap=0)
    assert r.ratio == pytest.approx(3.0 / 4.0)
    assert (r.induced, r.resolved, r.induced_weight, r.resolved_weight) == (1, 1, 2.0, 3.0)
    none = ratio([True, False], [False, False], bootstrap=0)
    assert none.ratio is None and "no unequipped event" in none.warnings[0]


def test_the_intervals_cover_the_true_ratio_95_percent_of_the_time():
    """Paired synthetic campaigns (seed 0): the unequipped event with probability 0.2, the law resolving
    70 % of them and inducing 1 % elsewhere, true ratio (0.2 x 0.3 + 0.8 x 0.01) / 0.2 = 0.34. Over 400
    campaigns of 2000 encounters each interval covers it 95 % of the time; the binomial 99.9 % band of
    400 trials about 0.95 is [0.913, 0.977]."""
    rng = np.random.default_rng(0)
    true = (0.2 * 0.3 + 0.8 * 0.01) / 0.2
    hits = {"analytic": 0, "bootstrap": 0}
    for _ in range(400):
        b = rng.random(2000) < 0.2
        a = np.where(b, rng.random(2000) < 0.3, rng.random(2000) < 0.01)
        r = ratio(a, b, rng=rng, bootstrap=400)
        hits["analytic"] += r.ci95_analytic[0] <= true <= r.ci95_analytic[1]
        hits["bootstrap"] += r.ci95_bootstrap[0] <= true <= r.ci95_bootstrap[1]
    for name, h in hits.items():
        assert 0.913 <= h / 400 <= 0.977, name


def test_pairing_narrows_the_interval():
    """The same margins drawn independently give a wider analytic interval than the paired design."""
    rng = np.random.default_rng(1)
    b = rng.random(5000) < 0.2
    paired = np.where(b, rng.random(5000) < 0.5, False)
    unpaired = rng.permutation(paired)
    wp = ratio(paired, b, bootstrap=0).ci95_analytic
    wu = ratio(unpaired, b, bootstrap=0).ci95_analytic
    assert (wp[1] - wp[0]) < 0.8 * (wu[1] - wu[0])


def test_a_ratio_with_no_equipped_event_has_a_conservative_upper_bound():
    """0 equipped NMACs in 1000 encounters against 50 unequipped: [0, Wilson upper / Wilson lower]."""
    unequipped = np.zeros(1000, dtype=bool)
    unequipped[:50] = True
    r = ratio(np.zeros(1000, dtype=bool), unequipped, rng=np.random.default_rng(1), bootstrap=200)
    upper = weighted_proportion(np.zeros(1000, dtype=bool)).ci95[1] / weighted_proportion(unequipped).ci95[0]
    assert r.ratio == 0.0 and r.ci95_analytic == (0.0, pytest.approx(upper)) and 0.08 < upper < 0.12
    assert r.ci95_bootstrap == (0.0, 0.0) and any("conservative" in m for m in r.warnings)


def test_weighted_quantiles_and_summary_by_hand():
    """Values 1, 2, 3, 4 with weights 1, 1, 1, 5 (total 8): the median is the first value whose cumulative
    weight reaches 4, i.e. 4 (cumulative 1, 2, 3, 8); unweighted it is 2 (cumulative 1, 2 reaches 2); the
    weighted mean is (1 + 2 + 3 + 20) / 8 = 3.25. NaN values are left out."""
    from pncag_fdm.evaluation.statistics import weighted_quantile, weighted_summary

    x, w = [1.0, 2.0, 3.0, 4.0, float("nan")], [1.0, 1.0, 1.0, 5.0, 1.0]
    assert weighted_quantile(x, 0.5, w) == 4.0
    assert weighted_quantile(x, 0.5) == 2.0
    assert weighted_quantile(x, 0.0, w) == 1.0 and weighted_quantile(x, 1.0, w) == 4.0
    # Kish: (1 + 1 + 1 + 5)^2 / (1 + 1 + 1 + 25) = 64 / 28
    assert weighted_summary(x, w) == {"mean": 3.25, "p50": 4.0, "p95": 4.0, "max": 4.0, "n": 4, "n_eff": 64 / 28}
    assert weighted_summary([float("nan")])["n"] == 0
