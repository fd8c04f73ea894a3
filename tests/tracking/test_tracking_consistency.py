"""Monte Carlo consistency of the radar tracker (25 runs x 58 scored scans, seed 0).

Truth from the filter's own CV model (same q), default DO-365-proxy radar noise, biases off unless
stated, chi-square gate open (module docstring of :mod:`pncag_fdm.tracking.consistency`). What is
asserted, and why these tolerances:

* The requirement's 95 % bands, for this run count: the NIS inside ``chi2.ppf([.025, .975], sum of
  dofs) / count`` and the time-averaged NEES inside the chi-square band whose mean and variance
  are those the filter's own model predicts for correlated scans (:func:`nees_sum_variance`), for
  EKF and UKF in 2D and 3D. Seed 0 at 25 runs is one draw of a 95 % test, here a fixed-seed
  regression check (``scripts/tracker_consistency.py --calibrate`` counts the misses over many
  seeds).
* The model-predicted variance of a run's time-averaged NEES agrees with the spread of the 25
  independent per-run averages: their ratio lies in the 99 % interval of a sample variance of 25
  normal values, ``chi2.ppf([.005, .995], 24) / 24`` = [0.41, 1.89]. So does the spread of the
  per-run NIS sums with the ``2 x dof`` of white innovations.
* Per-step ensemble NEES inside ``chi2.ppf([.025, .975], M n) / M`` on at least 90 % of the scans
  (the brief's criterion; 95 % expected).
* :func:`nees_sum_variance` itself: exact on a coasting random walk (closed form) and on
  independent errors (``2 K n``), and within Monte Carlo error of a linear Kalman filter's
  empirical variance.
"""

import numpy as np
import pytest
from scipy.stats import chi2

from pncag_fdm.tracking.consistency import (
    band_per_step,
    band_time_average,
    band_time_average_correlated,
    nees_sum_variance,
    run_consistency,
)

RUNS = 25
VAR_RATIO_99 = tuple(chi2.ppf([0.005, 0.995], RUNS - 1) / (RUNS - 1))


def _check_nees(r):
    lo, hi = r.nees_band
    assert lo <= r.nees_mean <= hi, (r.nees_mean, r.nees_band)
    ratio = float(r.nees_per_run.var(ddof=1)) / r.nees_var_model_per_run
    assert VAR_RATIO_99[0] <= ratio <= VAR_RATIO_99[1], ratio
    # the correlation matters: the band is wider than the independent-sample one, and still has teeth
    ilo, ihi = r.nees_band_independent
    assert hi - lo > 1.5 * (ihi - ilo)
    assert hi - lo < 0.5 * 2 * r.dimension


@pytest.mark.parametrize("filt", ["ekf", "ukf"])
@pytest.mark.parametrize("dim", [2, 3])
def test_consistent_without_bias(filt, dim):
    r = run_consistency(filter=filt, dimension=dim, runs=RUNS, seed=0)
    assert r.runs == RUNS and r.lost_runs == 0
    lo, hi = r.nis_band
    assert lo <= r.nis_mean <= hi, (r.nis_mean, r.nis_band)
    assert VAR_RATIO_99[0] <= r.nis_white_ratio <= VAR_RATIO_99[1]  # the innovations are white
    assert r.nees_band_independent == band_time_average(RUNS, 58, 2 * dim)
    assert r.per_step_fraction >= 0.9
    _check_nees(r)


def test_bias_states_restore_consistency_and_no_handling_does_not():
    """Default biases on (N(0, bias^2) per run): bias states consistent, ignoring them NEES ~ 3 n."""
    with_states = run_consistency(filter="ekf", dimension=3, runs=RUNS, seed=0, biases=True)
    ignored = run_consistency(filter="ekf", dimension=3, runs=RUNS, seed=0, biases=True, bias_handling="none")
    _check_nees(with_states)
    lo, hi = with_states.nis_band
    assert lo <= with_states.nis_mean <= hi
    assert ignored.nees_mean > 2.0 * 6  # measured 17.5 at 100 runs (scripts/tracker_consistency.py)
    assert ignored.per_step_fraction < 0.5


def test_band_formulas():
    """The bands of the brief: chi2.ppf([.025, .975], M K n)/(M K) and chi2.ppf(.., M n)/M."""
    lo, hi = band_per_step(100, 4)
    assert (lo, hi) == pytest.approx((3.46, 4.57), abs=0.01)  # REFERENCE.md section 4: 100 runs, 4 states
    lo, hi = band_time_average(100, 1, 4)
    assert (lo, hi) == pytest.approx(band_per_step(100, 4))


def test_correlated_band_reduces_to_independent_band():
    """With the variance of independent samples (2 x mean) the moment-matched band is chi2(M K n)."""
    lo, hi, h = band_time_average_correlated(100 * 58 * 4.0, 2 * 100 * 58 * 4.0, 100 * 58)
    assert h == pytest.approx(100 * 58 * 4)
    assert (lo, hi) == pytest.approx(band_time_average(100, 58, 4), rel=1e-12)
    with pytest.raises(ValueError, match="positive"):
        band_time_average_correlated(1.0, 0.0, 1)


def test_nees_sum_variance_closed_forms():
    """Coasting scalar random walk: e_k = e_0 + w_1 + ... + w_k, P_k = P_0 + k Q, so
    C_kj = P_j and Var(sum e_k^2 / P_k) = 2 K + 4 sum_{k > j} P_j / P_k (Gaussian fourth moments).
    Independent errors (F = 0): 2 K n."""
    p0, q, k = 4.0, 1.5, 12
    ps = [np.array([[p0 + i * q]]) for i in range(k)]
    want = 2 * k + 4 * sum((p0 + j * q) / (p0 + i * q) for i in range(k) for j in range(i))
    assert nees_sum_variance(ps, np.eye(1), np.array([[q]]), 1) == pytest.approx(want, rel=1e-12)
    ps2 = [np.diag([2.0, 3.0, 5.0])] * 7
    assert nees_sum_variance(ps2, np.zeros((3, 3)), np.diag([2.0, 3.0, 5.0]), 2) == pytest.approx(2 * 7 * 2)


def test_nees_sum_variance_matches_linear_kalman_filter_monte_carlo():
    """A linear KF (1D CV model, position measured, truth from the same model), 20000 runs x 20 scans.

    The gains and covariances come from filterpy's ``KalmanFilter`` (they do not depend on the
    data); the 20000 runs apply them to independent truths and measurements at once. The empirical
    variance of the per-run NEES sum must match the formula. Tolerance: the sample variance of N
    values has relative standard error sqrt(2/(N-1) + kappa/N), kappa the excess kurtosis, about 12/h
    for the scaled chi-square of h effective dof; 4 standard errors.
    """
    from filterpy.kalman import KalmanFilter

    rng = np.random.default_rng(20091)
    f = np.array([[1.0, 1.0], [0.0, 1.0]])
    qd = 0.5 * np.array([[1 / 3, 1 / 2], [1 / 2, 1.0]])
    r = 4.0
    p0 = np.diag([r, 2.0])
    n_runs, k_steps = 20000, 20
    kf = KalmanFilter(dim_x=2, dim_z=1)
    kf.F, kf.Q, kf.H, kf.R, kf.P = f, qd, np.array([[1.0, 0.0]]), np.array([[r]]), p0.copy()
    gains, posts = [], []
    for _ in range(k_steps):
        kf.predict()
        kf.update(np.zeros(1))
        gains.append(kf.K[:, 0].copy())
        posts.append(kf.P.copy())
    x = np.array([0.0, 1.0]) + rng.standard_normal((n_runs, 2)) @ np.linalg.cholesky(p0).T
    xh = np.tile([0.0, 1.0], (n_runs, 1))
    lq = np.linalg.cholesky(qd)
    sums = np.zeros(n_runs)
    for k in range(k_steps):
        x = x @ f.T + rng.standard_normal((n_runs, 2)) @ lq.T
        xh = xh @ f.T
        z = x[:, 0] + np.sqrt(r) * rng.standard_normal(n_runs)
        xh = xh + np.outer(z - xh[:, 0], gains[k])
        e = xh - x
        sums += np.einsum("ni,ij,nj->n", e, np.linalg.inv(posts[k]), e)
    want = nees_sum_variance(posts, f, qd, 2)
    assert want > 2.0 * 2 * k_steps * 2  # the errors are correlated: at least twice the independent value
    h = 2 * (2 * k_steps) ** 2 / want
    se = np.sqrt(2 / (n_runs - 1) + 12 / h / n_runs)
    assert sums.mean() == pytest.approx(2 * k_steps, rel=4 * np.sqrt(want / n_runs) / (2 * k_steps))
    assert sums.var(ddof=1) / want == pytest.approx(1.0, abs=4 * se)


def _load_script(name):
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "scripts" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_consistency_script_smoke(capsys):
    assert _load_script("tracker_consistency").main(["--runs", "3", "--steps", "8", "--no-bias"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert sum(line.startswith("NEES ekf 3d: ") for line in out) == 1
    assert sum(line.startswith("NIS ukf 2d: ") for line in out) == 1
    assert any(line.startswith("TURN ekf 2d 3 deg/s q=10:") for line in out)


def test_bench_script_smoke(capsys):
    assert _load_script("bench_tracker").main(["--n", "20", "--intruders", "2"]) == 0
    out = capsys.readouterr().out
    assert "ekf predict+update per intruder" in out and "ukf predict+update per intruder" in out and " ms" in out
