"""Monte Carlo consistency checks of the tracker (NEES / NIS against chi-square bands).

The truth is drawn from the filter's own motion model (nearly constant velocity with the
same process noise ``q``), so a consistent filter gives a time-averaged NEES near the number
of kinematic states ``n`` (4 in 2D, 6 in 3D) and a NIS near the measurement dimension.
Bands (two-sided 95 %): time average over ``M`` runs and ``K`` steps
``chi2.ppf([0.025, 0.975], M K n) / (M K)``; per-step ensemble average
``chi2.ppf([0.025, 0.975], M n) / M`` (Bar-Shalom, Li, Kirubarajan 2001, section 5.4).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.stats import chi2

from pncag_fdm.guidance.types import AircraftState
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
        Time- and run-averaged NEES and its 95 % band (dof ``2 * dimension``).
    nis_mean, nis_band, nis_dof:
        The same for the NIS over the scans with an update; ``nis_dof`` is the mean measurement
        dimension (3 or 4 in 3D: the range rate joins once usable), the band
        ``chi2.ppf([0.025, 0.975], sum of dofs) / count``.
    per_step_fraction:
        Fraction of steps whose ensemble NEES lies in the per-step 95 % band.
    nees_per_step:
        The ensemble NEES at each scored step.
    nees_per_run:
        The time-averaged NEES of each run; their spread gives a standard error of ``nees_mean``
        that allows for the correlation of the errors from step to step (which the chi-square band,
        treating all ``M K`` samples as independent, ignores).
    lost_runs:
        Runs without exactly one confirmed track on some scored step (excluded).
    """

    filter: str
    dimension: int
    biases: bool
    bias_handling: str
    runs: int
    steps: int
    nees_mean: float
    nees_band: tuple[float, float]
    nis_mean: float
    nis_band: tuple[float, float]
    nis_dof: float
    per_step_fraction: float
    nees_per_step: np.ndarray
    nees_per_run: np.ndarray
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
) -> ConsistencyResult:
    """Monte Carlo NEES / NIS of one radar track at 1 Hz, truth from the filter's CV model.

    Geometry: the ownship flies east at 50 m/s at 1000 m; the intruder starts about 4.3 km ahead
    (``[4000, 1500, 1100]`` m in 3D, the ownship's altitude in 2D) moving ``[20, 5, 0]`` m/s, plus
    the CV model's random accelerations. The radar has the default (DO-365 proxy) noise, range rate
    on, detection probability 1, no false alarms and a field of regard / range wide enough never to
    lose the target (this checks the filter, not the sensor coverage). Scoring starts at the scan
    of M-of-N confirmation (the third with the default 3 of 4). ``tracker`` sets the other tracker
    parameters (its filter, q and bias handling are replaced by the arguments).
    """
    dim = dimension
    base = radar if radar is not None else RadarConfig()
    rcfg = replace(
        base, biases=biases, detection_probability=1.0, false_alarm_rate=0.0, max_range_m=1e6,
        field_of_regard_azimuth_rad=np.pi, field_of_regard_elevation_rad=np.pi / 2,
    )  # fmt: skip
    tcfg = replace(
        tracker if tracker is not None else TrackerConfig(),
        filter=filter, process_noise_psd_m2ps3=q, bias_handling=bias_handling,
    )  # fmt: skip
    first = tcfg.confirm_m - 1
    k_scored = steps - first
    x0 = np.array([4000.0, 1500.0, 1100.0, 20.0, 5.0, 0.0]) if dim == 3 else np.array([4000.0, 1500.0, 20.0, 5.0])
    nees_all, nis_all, lost = [], [], 0
    for child in np.random.SeedSequence(seed).spawn(runs):
        rng = np.random.default_rng(child)
        sensor = Radar(rcfg, rng)
        truth = simulate_cv_truth(rng, x0, q, 1.0, steps - 1, dim)
        tracker = Tracker(tcfg, dimension=dim)
        run_nees, run_nis, ok = [], [], True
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
            if not ests:
                ok = False
                break
            est = ests[0]  # the first track; a rare gate miss makes it coast one scan
            run_nees.append(nees(est, st))
            if est.last_update_s == t:
                run_nis.append((est.last_nis, est.nis_dof))
        if ok:
            nees_all.append(run_nees)
            nis_all.append(run_nis)
        else:
            lost += 1
    ne = np.asarray(nees_all)
    ni = np.array([pair for v in nis_all for pair in v], float).reshape(-1, 2)
    nis_count = ni.shape[0]
    nis_dof_sum = float(ni[:, 1].sum())
    m_runs = ne.shape[0]
    n = 2 * dim
    per_step = ne.mean(axis=0)
    lo, hi = band_per_step(m_runs, n)
    return ConsistencyResult(
        filter=filter,
        dimension=dim,
        biases=biases,
        bias_handling=bias_handling,
        runs=m_runs,
        steps=k_scored,
        nees_mean=float(ne.mean()),
        nees_band=band_time_average(m_runs, k_scored, n),
        nis_mean=float(ni[:, 0].mean()),
        nis_band=tuple(float(b) for b in chi2.ppf([0.025, 0.975], nis_dof_sum) / nis_count),
        nis_dof=nis_dof_sum / nis_count,
        per_step_fraction=float(np.mean((per_step >= lo) & (per_step <= hi))),
        nees_per_step=per_step,
        nees_per_run=ne.mean(axis=1),
        lost_runs=lost,
    )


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
) -> TurnResult:
    """An intruder in a level coordinated turn (default 3 deg/s at 60 m/s) seen by the default radar.

    The ownship flies east at 50 m/s at 1000 m; the intruder flies straight north for 20 s from
    ``[4000, -1500]`` m, then turns left at ``turn_rate_rad_s`` (lateral acceleration
    ``speed * rate``, 3.1 m/s^2 by default) until ``duration_s``. Radar: defaults with biases off,
    detection probability 1, full field of regard. Scored: the scans of the turn.
    """
    dim = dimension
    rcfg = replace(
        RadarConfig(), biases=False, detection_probability=1.0, max_range_m=1e6,
        field_of_regard_azimuth_rad=np.pi, field_of_regard_elevation_rad=np.pi / 2,
    )  # fmt: skip
    tcfg = TrackerConfig(filter=filter, process_noise_psd_m2ps3=q)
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
