r"""Monte Carlo consistency checks of the tracker (NEES / NIS against chi-square bands).

The truth is drawn from the filter's own motion model (nearly constant velocity with the
same process noise ``q``), so a consistent filter gives a time-averaged NEES near the number
of kinematic states ``n`` (4 in 2D, 6 in 3D) and a NIS near the measurement dimension.

Bands (two-sided 95 %, Bar-Shalom, Li, Kirubarajan 2001, section 5.4):

* per-step ensemble NEES over ``M`` independent runs: ``chi2.ppf([0.025, 0.975], M n) / M``;
* time-averaged NIS over all runs and scans: ``chi2.ppf([0.025, 0.975], sum of dofs) / count``.
  The innovations of a consistent filter are white, so the samples are independent and the band
  is exact for a linear filter;
* time-averaged NEES over ``M`` runs and ``K`` scans. The estimation errors are *not* white: the
  error at scan ``k`` carries most of the error at ``k - 1``. So the sum ``T = sum_k eps_k`` of one
  run has mean ``K n`` but a variance well above the ``2 K n`` of ``K n`` independent degrees of
  freedom. The independent-sample band ``chi2.ppf(.., M K n) / (M K)`` (:func:`band_time_average`)
  is therefore too narrow (a consistent filter falls outside it on a third to a half of the seeds,
  measured). The band used instead is the scaled chi-square with the same mean and variance
  (Satterthwaite), :func:`band_time_average_correlated`, with the variance predicted by the
  filter's own model along each run (:func:`nees_sum_variance`): no Monte Carlo spread enters it.
  For Gaussian errors ``e_j, e_k`` with ``C_kj = E[e_k e_j']`` and ``eps_k = e_k' W_k e_k``,

  .. math::

      \operatorname{Var} T = \sum_k 2 n + 4 \sum_{k > j} \operatorname{tr}(W_j C_{kj}' W_k C_{kj}),
      \qquad C_{kj} = \Phi_{kj} P_j, \quad \Phi_{kj} = A_k F A_{k-1} F \cdots A_{j+1} F,

  with ``A_k = P_k^+ (P_k^-)^{-1}`` (``= I - K_k H_k`` for the filter's gain and linearisation,
  EKF or UKF; ``I`` on a scan without update) and ``P_k^- = F P_{k-1}^+ F' + Q``.

The chi-square gate belongs to data association, not to the filter: with one target and no clutter
its only effect is to drop the tail of the true innovations, which truncates the NIS distribution
(expected NIS / dof ``F_{m+2}(c) / F_m(c)`` at the gate ``c``: 0.993 for ``m = 2`` and 0.995 for
``m = 3`` at the default ``P_G = 0.999``). :func:`run_consistency` therefore opens the gate to
``1 - 1e-9`` by default, as it sets the detection probability to 1 and removes clutter.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.stats import chi2

from pncag_fdm.core.state import AircraftState
from pncag_fdm.sensors.config import RadarConfig
from pncag_fdm.sensors.radar import Radar
from pncag_fdm.sensors.truth import IntruderTruth
from pncag_fdm.tracking.config import TrackerConfig
from pncag_fdm.tracking.models import cv_process_noise, cv_transition
from pncag_fdm.tracking.tracker import Tracker, TrackEstimate

__all__ = [
    "nees",
    "band_time_average",
    "band_per_step",
    "band_time_average_correlated",
    "nees_sum_variance",
    "simulate_cv_truth",
    "ConsistencyResult",
    "run_consistency",
    "TurnResult",
    "run_turn",
]


def nees(est: TrackEstimate, truth: AircraftState) -> float:
    """Normalised estimation error squared of an estimate against the truth (tracked dimensions)."""
    d = est.dimension
    xt = np.array(tuple(truth.position_m[:d]) + tuple(truth.velocity_mps[:d]))
    e = est.state_vector() - xt
    return float(e @ np.linalg.solve(est.covariance, e))


def band_time_average(runs: int, steps: int, n: int, p: float = 0.95) -> tuple[float, float]:
    """Two-sided band of the NEES (or NIS) averaged over ``runs`` x ``steps`` samples of dof ``n``."""
    a = (1.0 - p) / 2.0
    lo, hi = chi2.ppf([a, 1.0 - a], runs * steps * n) / (runs * steps)
    return float(lo), float(hi)


def band_per_step(runs: int, n: int, p: float = 0.95) -> tuple[float, float]:
    """Two-sided band of the ensemble average over ``runs`` samples of dof ``n`` at one step."""
    a = (1.0 - p) / 2.0
    lo, hi = chi2.ppf([a, 1.0 - a], runs * n) / runs
    return float(lo), float(hi)


def band_time_average_correlated(
    mean_sum: float, var_sum: float, count: int, p: float = 0.95
) -> tuple[float, float, float]:
    """Band of an average of correlated chi-square samples by a moment-matched scaled chi-square.

    Parameters
    ----------
    mean_sum, var_sum:
        Mean and variance of the sum of the ``count`` samples under the null hypothesis (for the
        NEES: ``M K n`` and the sum of :func:`nees_sum_variance` over the runs).
    count:
        Number of samples averaged (``M K``).

    Returns
    -------
    (lo, hi, dof)
        The band ``g chi2.ppf([a, 1 - a], h) / count`` with ``g = var / (2 mean)`` and
        ``h = 2 mean^2 / var`` (Satterthwaite), and the effective degrees of freedom ``h``. With
        independent samples (``var = 2 mean``) it is :func:`band_time_average`.
    """
    if not (mean_sum > 0.0 and var_sum > 0.0 and count > 0):
        raise ValueError(f"band_time_average_correlated needs positive mean, variance and count, got "
                         f"{mean_sum}, {var_sum}, {count}")  # fmt: skip
    a = (1.0 - p) / 2.0
    g = var_sum / (2.0 * mean_sum)
    h = 2.0 * mean_sum**2 / var_sum
    lo, hi = g * chi2.ppf([a, 1.0 - a], h) / count
    return float(lo), float(hi), float(h)


def nees_sum_variance(posteriors, f: np.ndarray, q: np.ndarray, n: int) -> float:
    """Variance of the sum of the NEES over consecutive scans, as the filter's own model predicts it.

    Parameters
    ----------
    posteriors:
        Full posterior covariances ``P_k^+`` (any bias states included) at ``K`` consecutive scans.
    f, q:
        Transition and process noise of the full state between two scans.
    n:
        Number of leading (kinematic) states the NEES is taken over.

    Returns
    -------
    float
        ``Var(sum_k eps_k)`` by the formula of the module docstring; ``2 K n`` if the errors were
        independent from scan to scan.
    """
    ps = np.asarray(posteriors, float)
    k_count, nf, _ = ps.shape
    w = np.zeros_like(ps)
    w[:, :n, :n] = np.linalg.inv(ps[:, :n, :n])
    g = np.empty((0, nf, nf))  # g[j] = C_kj = Phi_kj P_j for the scans j < k so far
    var = 0.0
    for k in range(k_count):
        if k:
            prior = f @ ps[k - 1] @ f.T + q
            af = ps[k] @ np.linalg.solve(prior, f)
            g = np.einsum("ab,jbc->jac", af, g)
            wk_g = np.einsum("ab,jbc->jac", w[k], g)
            wj_gt = np.einsum("jab,jcb->jac", w[:k], g)
            var += 4.0 * float(np.einsum("jab,jba->", wj_gt, wk_g))
        var += 2.0 * n
        g = np.concatenate([g, ps[k][None]], axis=0)
    return var


def simulate_cv_truth(rng: np.random.Generator, x0, q: float, dt: float, steps: int, dim: int) -> np.ndarray:
    """States ``[p, v]`` at ``steps + 1`` times of the discrete CV model ``x+ = F x + w``, ``w ~ N(0, Q)``."""
    f = cv_transition(dim, dt)
    lq = np.linalg.cholesky(cv_process_noise(dim, dt, q))
    xs = np.empty((steps + 1, 2 * dim))
    xs[0] = x0
    for k in range(steps):
        xs[k + 1] = f @ xs[k] + lq @ rng.standard_normal(2 * dim)
    return xs


@dataclass(frozen=True, slots=True)
class ConsistencyResult:
    """Outcome of :func:`run_consistency`.

    Attributes
    ----------
    filter, dimension, biases, bias_handling:
        The configuration run.
    runs, steps:
        Monte Carlo runs kept and scored steps per run.
    nees_mean, nees_band:
        Time- and run-averaged NEES and its 95 % band, the moment-matched chi-square of
        :func:`band_time_average_correlated` with the scan-to-scan correlation the filter's own
        model predicts (:func:`nees_sum_variance`).
    nees_dof_effective:
        Effective degrees of freedom of that band (``M K n`` if the errors were independent).
    nees_band_independent:
        The independent-sample band ``chi2.ppf([.025, .975], M K n) / (M K)`` for comparison.
    nis_mean, nis_band, nis_dof:
        The same for the NIS over the scans with an update; ``nis_dof`` is the mean measurement
        dimension (3 or 4 in 3D: the range rate joins once usable), the band
        ``chi2.ppf([0.025, 0.975], sum of dofs) / count``.
    nis_white_ratio:
        Variance over the runs of a run's NIS sum, divided by the ``2 x dof`` a white innovation
        sequence gives (near 1 when the NIS band's independence assumption holds; ``nan`` for a
        single run).
    per_step_fraction:
        Fraction of steps whose ensemble NEES lies in the per-step 95 % band.
    nees_per_step:
        The ensemble NEES at each scored step.
    nees_per_run:
        The time-averaged NEES of each run; their spread gives an empirical standard error of
        ``nees_mean`` (a check on the model-predicted variance behind ``nees_band``).
    nees_var_model_per_run:
        The model-predicted variance of one run's time-averaged NEES (mean over the runs of
        :func:`nees_sum_variance` ``/ K^2``), to compare with the spread of ``nees_per_run``.
    lost_runs:
        Runs without exactly one confirmed track on some scored step, or whose track was replaced
        by another (excluded).
    """

    filter: str
    dimension: int
    biases: bool
    bias_handling: str
    runs: int
    steps: int
    nees_mean: float
    nees_band: tuple[float, float]
    nees_dof_effective: float
    nees_band_independent: tuple[float, float]
    nis_mean: float
    nis_band: tuple[float, float]
    nis_dof: float
    nis_white_ratio: float
    per_step_fraction: float
    nees_per_step: np.ndarray
    nees_per_run: np.ndarray
    nees_var_model_per_run: float
    lost_runs: int


def run_consistency(
    *,
    filter: str = "ekf",
    dimension: int = 3,
    runs: int = 100,
    seed: int = 0,
    steps: int = 60,
    q: float = TrackerConfig().process_noise_psd_m2ps3,
    biases: bool = False,
    bias_handling: str = "states",
    radar: RadarConfig | None = None,
    tracker: TrackerConfig | None = None,
    gate_probability: float = 1.0 - 1e-9,
) -> ConsistencyResult:
    """Monte Carlo NEES / NIS of one radar track at 1 Hz, truth from the filter's CV model.

    Geometry: the ownship flies east at 50 m/s at 1000 m; the intruder starts about 4.3 km ahead
    (``[4000, 1500, 1100]`` m in 3D, the ownship's altitude in 2D) moving ``[20, 5, 0]`` m/s, plus
    the CV model's random accelerations. The radar has the default (DO-365 proxy) noise, range rate
    on, detection probability 1, no false alarms and a field of regard / range wide enough never to
    lose the target (this checks the filter, not the sensor coverage). Scoring starts at the scan
    of M-of-N confirmation (the third with the default 3 of 4). ``tracker`` sets the other tracker
    parameters (its filter, q, bias handling and gate probability are replaced by the arguments, and
    its motion model by ``cv``: the check is of the constant-velocity filter against truth drawn from
    that filter's own model, which the predicted NEES variance assumes); the gate is open by default
    (see the module docstring).
    """
    dim = dimension
    base = radar if radar is not None else RadarConfig()
    rcfg = replace(
        base, biases=biases, detection_probability=1.0, false_alarm_rate=0.0, max_range_m=1e6,
        field_of_regard_azimuth_rad=np.pi, field_of_regard_elevation_rad=np.pi / 2,
    )  # fmt: skip
    tcfg = replace(
        tracker if tracker is not None else TrackerConfig(),
        filter=filter, process_noise_psd_m2ps3=q, bias_handling=bias_handling, gate_probability=gate_probability,
        motion_model="cv",
    )  # fmt: skip
    first = tcfg.confirm_m - 1
    k_scored = steps - first
    x0 = np.array([4000.0, 1500.0, 1100.0, 20.0, 5.0, 0.0]) if dim == 3 else np.array([4000.0, 1500.0, 20.0, 5.0])
    nees_all, nis_all, var_all, lost = [], [], [], 0
    for child in np.random.SeedSequence(seed).spawn(runs):
        rng = np.random.default_rng(child)
        sensor = Radar(rcfg, rng)
        truth = simulate_cv_truth(rng, x0, q, 1.0, steps - 1, dim)
        tracker = Tracker(tcfg, dimension=dim)
        run_nees, run_nis, posts, run_ids, ok = [], [], [], [], True
        for k in range(steps):
            t = float(k)
            own = AircraftState(position_m=(50.0 * t, 0.0, 1000.0), velocity_mps=(50.0, 0.0, 0.0))
            if dim == 3:
                st = AircraftState(position_m=tuple(truth[k, :3]), velocity_mps=tuple(truth[k, 3:]))
            else:
                st = AircraftState(
                    position_m=(truth[k, 0], truth[k, 1], 1000.0),
                    velocity_mps=(truth[k, 2], truth[k, 3], 0.0),
                )
            scan = sensor.scan(t, own, [IntruderTruth(1, st)])
            tracker.process(t, own, [scan])
            if k < first:
                continue
            ests = tracker.estimates(t)
            if len(ests) != 1:
                ok = False  # no track, or a second one (a duplicate): not one filter's run
                break
            est = ests[0]
            if run_ids and est.track_id != run_ids[-1]:
                ok = False  # the track was dropped and restarted: not one filter's run
                break
            run_ids.append(est.track_id)
            run_nees.append(nees(est, st))
            posts.append(_full_covariance(tracker, est.track_id))
            if est.last_update_s == t:
                run_nis.append((est.last_nis, est.nis_dof))
        if ok:
            nees_all.append(run_nees)
            nis_all.append(run_nis)
            nf = posts[0].shape[0]
            var_all.append(nees_sum_variance(posts, cv_transition(dim, 1.0, nf - 2 * dim),
                                             cv_process_noise(dim, 1.0, q, nf - 2 * dim), 2 * dim))  # fmt: skip
        else:
            lost += 1
    if not nees_all:
        raise RuntimeError("run_consistency: every run lost its track")
    ne = np.asarray(nees_all)
    ni = np.array([pair for v in nis_all for pair in v], float).reshape(-1, 2)
    nis_count = ni.shape[0]
    nis_dof_sum = float(ni[:, 1].sum())
    m_runs = ne.shape[0]
    n = 2 * dim
    per_step = ne.mean(axis=0)
    lo, hi = band_per_step(m_runs, n)
    count = m_runs * k_scored
    b_lo, b_hi, h = band_time_average_correlated(count * n, float(np.sum(var_all)), count)
    return ConsistencyResult(
        filter=filter,
        dimension=dim,
        biases=biases,
        bias_handling=bias_handling,
        runs=m_runs,
        steps=k_scored,
        nees_mean=float(ne.mean()),
        nees_band=(b_lo, b_hi),
        nees_dof_effective=h,
        nees_band_independent=band_time_average(m_runs, k_scored, n),
        nis_mean=float(ni[:, 0].mean()),
        nis_band=tuple(float(b) for b in chi2.ppf([0.025, 0.975], nis_dof_sum) / nis_count),
        nis_dof=nis_dof_sum / nis_count,
        nis_white_ratio=_nis_white_ratio(nis_all),
        per_step_fraction=float(np.mean((per_step >= lo) & (per_step <= hi))),
        nees_per_step=per_step,
        nees_per_run=ne.mean(axis=1),
        nees_var_model_per_run=float(np.mean(var_all)) / k_scored**2,
        lost_runs=lost,
    )


def _nis_white_ratio(nis_runs) -> float:
    """Variance of the per-run NIS sums over their variance for white innovations (``2 x dof``)."""
    if len(nis_runs) < 2:
        return float("nan")
    sums = np.array([sum(v for v, _ in run) for run in nis_runs])
    dofs = np.array([sum(d for _, d in run) for run in nis_runs], float)
    return float(np.var(sums - dofs, ddof=1) / np.mean(2.0 * dofs))


def _full_covariance(tracker: Tracker, track_id: int) -> np.ndarray:
    """Full posterior covariance (bias states included) of one radar track of ``tracker``."""
    for tr in tracker._radar:  # the tracker's own track list: this module checks its filters
        if tr.track_id == track_id:
            return np.array(tr.filt.P, float)
    raise KeyError(f"no radar track {track_id}")


@dataclass(frozen=True, slots=True)
class TurnResult:
    """Tracking error on a coordinated turn (see :func:`run_turn`).

    Attributes
    ----------
    filter, dimension, q:
        Filter, dimension and process noise spectral density, m^2/s^3.
    runs:
        Monte Carlo runs.
    rms_position_m, rms_velocity_mps:
        RMS position / velocity error over the turn (all runs, scored scans).
    rms_measurement_m:
        RMS error of the raw converted radar position over the same scans (what no filter at
        all would give).
    nees_mean:
        Time- and run-averaged NEES (the CV model is wrong here, so it can exceed ``2 d``).
    lost_runs:
        Runs that lost the track or held more than one confirmed track at some scan.
    """

    filter: str
    dimension: int
    q: float
    runs: int
    rms_position_m: float
    rms_velocity_mps: float
    rms_measurement_m: float
    nees_mean: float
    lost_runs: int


def run_turn(
    *,
    filter: str = "ekf",
    dimension: int = 2,
    q: float = 1.0,
    runs: int = 20,
    seed: int = 0,
    turn_rate_rad_s: float = np.radians(3.0),
    speed_mps: float = 60.0,
    duration_s: float = 90.0,
    adaptive: bool = False,
    motion_model: str = "cv",
) -> TurnResult:
    """An intruder in a level coordinated turn (default 3 deg/s at 60 m/s) seen by the default radar.

    The ownship flies east at 50 m/s at 1000 m; the intruder flies straight north for 20 s from
    ``[4000, -1500]`` m, then turns left at ``turn_rate_rad_s`` (lateral acceleration
    ``speed * rate``, 3.1 m/s^2 by default) until ``duration_s``. ``adaptive``: the tracker's adaptive
    process noise (``TrackerConfig.adaptive_process_noise``); ``motion_model``: the tracker's (``cv`` by
    default, the filter whose ``q`` is compared; ``imm`` its quiet model's ``q``). Radar: defaults with biases off,
    detection probability 1, full field of regard. Scored: the scans of the turn.
    """
    dim = dimension
    rcfg = replace(
        RadarConfig(), biases=False, detection_probability=1.0, max_range_m=1e6,
        field_of_regard_azimuth_rad=np.pi, field_of_regard_elevation_rad=np.pi / 2,
    )  # fmt: skip
    tcfg = TrackerConfig(
        filter=filter, process_noise_psd_m2ps3=q, adaptive_process_noise=adaptive, motion_model=motion_model
    )
    t_turn = 20.0
    steps = int(duration_s) + 1
    pos_e, vel_e, meas_e, nees_all, lost = [], [], [], [], 0
    for child in np.random.SeedSequence(seed).spawn(runs):
        rng = np.random.default_rng(child)
        sensor = Radar(rcfg, rng)
        tracker = Tracker(tcfg, dimension=dim)
        ok = True
        run_p, run_v, run_m, run_n = [], [], [], []
        for k in range(steps):
            t = float(k)
            own = AircraftState(position_m=(50.0 * t, 0.0, 1000.0), velocity_mps=(50.0, 0.0, 0.0))
            if t <= t_turn:
                p = np.array([4000.0, -1500.0 + speed_mps * t])
                v = np.array([0.0, speed_mps])
            else:
                a = turn_rate_rad_s * (t - t_turn)
                rad = speed_mps / turn_rate_rad_s
                c = np.array([4000.0 - rad, -1500.0 + speed_mps * t_turn])
                p = c + rad * np.array([np.cos(a), np.sin(a)])
                v = speed_mps * np.array([-np.sin(a), np.cos(a)])
            st = AircraftState(position_m=(p[0], p[1], 1000.0), velocity_mps=(v[0], v[1], 0.0))
            scan = sensor.scan(t, own, [IntruderTruth(1, st)])
            tracker.process(t, own, [scan])
            if t <= t_turn:
                continue
            ests = tracker.estimates(t)
            if len(ests) != 1:
                ok = False
                break
            e = ests[0]
            run_p.append(np.linalg.norm(np.asarray(e.position_m[:dim]) - np.asarray(st.position_m[:dim])))
            run_v.append(np.linalg.norm(np.asarray(e.velocity_mps[:dim]) - np.asarray(st.velocity_mps[:dim])))
            run_n.append(nees(e, st))
            d = scan.detections[0]
            rel = np.array(
                [
                    d.range_m * np.cos(d.elevation_rad) * np.cos(d.azimuth_rad),
                    d.range_m * np.cos(d.elevation_rad) * np.sin(d.azimuth_rad),
                    d.range_m * np.sin(d.elevation_rad),
                ]
            )
            zp = np.asarray(own.position_m) + rel
            run_m.append(np.linalg.norm(zp[:dim] - np.asarray(st.position_m[:dim])))
        if ok:
            pos_e += run_p
            vel_e += run_v
            meas_e += run_m
            nees_all += run_n
        else:
            lost += 1
    rms = lambda a: float(np.sqrt(np.mean(np.square(a)))) if a else float("nan")  # noqa: E731
    return TurnResult(
        filter=filter, dimension=dim, q=q, runs=runs, rms_position_m=rms(pos_e), rms_velocity_mps=rms(vel_e),
        rms_measurement_m=rms(meas_e), nees_mean=float(np.mean(nees_all)) if nees_all else float("nan"),
        lost_runs=lost,
    )  # fmt: skip
