"""Multi-intruder tracker: radar tracks (filterpy EKF or UKF) and ADS-B tracks (filterpy KF).

Processing (see :class:`Tracker`)
---------------------------------
* **Radar scan** at ``t``: every radar track is predicted to ``t``; each (track, detection) pair
  is gated with the chi-square test ``y' S^-1 y <= chi2.ppf(gate_probability, m)`` on the
  linearised innovation (azimuth wrapped); the gated pairs are assigned by global nearest
  neighbour (``scipy.optimize.linear_sum_assignment`` on the negative log-likelihood
  ``y' S^-1 y + ln det(2 pi S)``); a detection with a non-finite channel is ignored; assigned
  tracks are updated, the others coast. Leftover detections pair with the lone detections of
  earlier scans (within ``init_max_gap_s`` and a speed gate) to start tracks by two-point
  initiation (below); the rest become lone detections.
* **Two-point initiation** (REFERENCE.md section 4): the two polar measurements are converted to
  ENU with Jacobians ``J0, J1``; ``x = [p1, (p1 - p0)/T]`` and, without biases,
  ``P_pp = R1, P_pv = R1/T, P_vv = (R0 + R1)/T^2`` with ``Rk = Jk R Jk'``. The exact linear map of
  ``(b, v0, v1)`` is used, so bias states start with their prior ``N(0, bias^2)`` and the right
  cross-covariance with position and velocity; ``q T/3`` is added to ``P_vv`` (the two-point
  velocity is the mean velocity over ``T``, not the final one).
* **Range rate** joins a track's updates once its linearisation holds: the second-order term
  ``sigma_p sigma_v / r`` must be below 0.1 of the range-rate sigma (see
  ``_RadarFilter.range_rate_usable``); a freshly initiated track uses range and angles only.
* **M-of-N confirmation**: a new track counts its two points as hits and one hit or miss per later
  scan; ``confirm_m`` hits confirm it, failing within ``confirm_n`` scans deletes it.
* **Deletion**: any track not updated for ``delete_after_s`` or whose largest position standard
  deviation exceeds ``max_position_sigma_m`` is deleted. Between detections tracks coast.
* **Radar biases** (``bias_handling``): ``"states"`` appends one constant bias state per biased
  channel to each radar track, with the prior the radar advertises in its scans (the per-run bias
  sigma); the reported covariance is the marginal of the kinematic states, so it includes the bias
  uncertainty. ``"inflate"`` adds ``bias^2`` to ``R`` (treats the bias as white: optimistic);
  ``"none"`` ignores the bias.
* **ADS-B reports** associate by identity (``truth_id``, the ICAO address) with one ADS-B track per
  intruder, started from the first report (position and velocity measured, so one point suffices,
  confirmed at once) and updated with a linear Kalman filter at the report's time of applicability.
  Reports older than their track are dropped.
* **Radar and ADS-B tracks of one intruder** are associated track-to-track when estimates are
  requested (chi-square gate on the position difference with the summed covariances, cross
  correlation neglected, global nearest neighbour). Of an associated pair, the ADS-B track is
  reported when it was updated within ``adsb_fresh_s``, the radar track otherwise; unassociated
  tracks are all reported. (Choice, not fusion: it avoids double counting correlated errors.)
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np
from filterpy.kalman import ExtendedKalmanFilter, KalmanFilter, MerweScaledSigmaPoints, UnscentedKalmanFilter
from scipy.optimize import linear_sum_assignment
from scipy.special import gammaincinv

from pncag_fdm.core.state import AircraftState, Vec3
from pncag_fdm.sensors.adsb import AdsbReport
from pncag_fdm.sensors.radar import RadarScan
from pncag_fdm.tracking.config import TrackerConfig
from pncag_fdm.tracking.kernels import (
    cv_matrices,
    cv_predict,
    ekf_update,
    gaussian_loglik,
    imm_combine,
    imm_mix,
    innovation_cov,
    quadratic_form,
    spd_inverse,
    spd_logdet,
)
from pncag_fdm.tracking.kernels import largest_sigma as compiled_largest_sigma
from pncag_fdm.tracking.models import (
    AZ,
    converted_position,
    cv_transition,
    radar_channels,
    radar_h,
    radar_h_and_jacobian,
    radar_mean,
    radar_residual,
)

__all__ = ["TrackEstimate", "Tracker", "gate_threshold"]

_BIG = 1e12
_LOG_2PI = math.log(2.0 * math.pi)


def gate_threshold(probability: float, dof: int) -> float:
    """The chi-square gate holding ``probability`` of a residual with ``dof`` channels: ``chi2.ppf``,
    computed as SciPy's ``chi2`` computes it (``2 gammaincinv(dof / 2, p)``) without its per-call checks."""
    return 2.0 * float(gammaincinv(dof / 2.0, probability))


_EPS_T = 1e-9


@dataclass(frozen=True, slots=True, eq=False)
class TrackEstimate:
    """One track's estimate at one time, in ENU.

    Attributes
    ----------
    track_id:
        The tracker's identifier of the track (stable over the track's life).
    t_s:
        Time the estimate applies to, s (estimates are predicted to the requested time).
    position_m:
        (east, north, up) position, m. A 2D track's up component is the coplanar reference
        altitude (ownship altitude at its last radar update, or the last ADS-B altitude).
    velocity_mps:
        (east, north, up) velocity, m/s (up is 0 for a 2D track).
    covariance:
        Covariance of ``[position, velocity]`` (6x6 in 3D, 4x4 ``[e, n, ve, vn]`` in 2D), read-only,
        SI units; marginal over any bias states.
    source:
        ``"radar"``, ``"adsb"`` or ``"truth"``.
    confirmed:
        Whether the track is confirmed.
    last_update_s:
        Time of the last measurement used, s.
    truth_id:
        Identity of the intruder behind the last measurement used (ADS-B identity, or the
        scoring label of the radar detection; ``None`` for a false alarm), for scoring.
    dimension:
        2 or 3.
    last_nis:
        Normalised innovation squared of the last update, or ``None`` (initiation, truth).
    nis_dof:
        Degrees of freedom of ``last_nis`` (the measurement dimension).
    updates:
        Measurements the track has used (a radar track's two-point initiation counts two).
    started_s:
        Time of the track's first measurement, s.
    """

    track_id: int
    t_s: float
    position_m: Vec3
    velocity_mps: Vec3
    covariance: np.ndarray
    source: str
    confirmed: bool
    last_update_s: float
    truth_id: int | None = None
    dimension: int = 3
    last_nis: float | None = None
    nis_dof: int = 0
    updates: int = 0
    started_s: float = math.nan

    def __post_init__(self) -> None:
        n = 2 * self.dimension
        if self.dimension not in (2, 3):
            raise ValueError(f"TrackEstimate.dimension must be 2 or 3, got {self.dimension!r}")
        if np.shape(self.covariance) != (n, n):
            raise ValueError(f"TrackEstimate.covariance must be {n}x{n}, got shape {np.shape(self.covariance)}")
        if len(self.position_m) != 3 or len(self.velocity_mps) != 3:
            raise ValueError("TrackEstimate needs 3-component position and velocity")

    def state_vector(self) -> np.ndarray:
        """``[position, velocity]`` of the tracked dimensions (matches ``covariance``)."""
        d = self.dimension
        return np.array(tuple(self.position_m[:d]) + tuple(self.velocity_mps[:d]))

    def to_aircraft_state(self) -> AircraftState:
        """The estimate as the guidance law's :class:`AircraftState` (ENU, m and m/s)."""
        return AircraftState(position_m=tuple(self.position_m), velocity_mps=tuple(self.velocity_mps))


def _radar_ut(sigmas, wm, wc, noise_cov=None, mean_fn=None, residual_fn=None):
    """Vectorised unscented transform of the radar sigma points (circular azimuth mean).

    Same result as filterpy's ``unscented_transform`` with ``mean_fn=radar_mean`` and
    ``residual_fn=radar_residual``, without its per-sigma-point Python loop.
    """
    z = radar_mean(sigmas, wm)
    y = sigmas - z
    y[:, AZ] = np.mod(y[:, AZ] + np.pi, 2.0 * np.pi) - np.pi
    p = (y.T * wc) @ y
    if noise_cov is not None:
        p = p + noise_cov
    return z, p


class _RadarUKF(UnscentedKalmanFilter):
    """filterpy's UKF with a vectorised cross covariance and unscented transform of the radar model."""

    def cross_variance(self, x, z, sigmas_f, sigmas_h):
        dx = sigmas_f - x
        dz = sigmas_h - z
        dz[:, AZ] = np.mod(dz[:, AZ] + np.pi, 2.0 * np.pi) - np.pi
        return (dx.T * self.Wc) @ dz

    def update(self, z, R=None, UT=None, hx=None, **hx_args):  # noqa: N803 - filterpy's signature
        super().update(z, R=R, UT=_radar_ut if UT is None else UT, hx=hx, **hx_args)


class _RadarFilter:
    """A filterpy EKF or UKF on the CV model with optional bias states and the radar model."""

    def __init__(self, kind, dim, q, x0, p0, rr, bias_rows, adaptive=None):
        self.kind, self.dim, self.q, self.rr = kind, dim, q, rr
        #: adaptive process noise: ``(memory, max_scale)``, or None; ``scale`` multiplies ``q``
        self.adaptive = adaptive
        self.scale = 1.0
        self.nis_average = 1.0
        self.bias_rows = tuple(bias_rows)
        self.nb = len(self.bias_rows)
        n = x0.size
        m = (3 if dim == 3 else 2) + (1 if rr else 0)
        self.m = m
        self._args = (dim, rr, self.bias_rows)
        if kind == "ekf":
            f = ExtendedKalmanFilter(dim_x=n, dim_z=m)
        else:
            pts = MerweScaledSigmaPoints(n, alpha=1.0, beta=2.0, kappa=0.0)
            f = _RadarUKF(
                dim_x=n, dim_z=m, dt=1.0, hx=self._hx, fx=self._fx, points=pts,
                z_mean_fn=radar_mean, residual_z=radar_residual,
            )  # fmt: skip
        f.x = np.array(x0, float)
        f.P = np.array(p0, float)
        self.f = f
        self._dt = None
        self._fq = None
        #: (x, own_p, own_v, rr, h, H) linearisation at the current x, shared by gating and the EKF update
        self._lin = None

    def _fx(self, x, dt):
        return cv_transition(self.dim, dt, self.nb) @ x

    def _hx(self, x, own_p, own_v, rr):
        return radar_h(x, own_p, own_v, self.dim, rr, self.bias_rows)

    @property
    def x(self) -> np.ndarray:
        return self.f.x

    @property
    def q_effective(self) -> float:
        """The process noise the next prediction uses, m^2/s^3 (``q`` times the adaptive scale)."""
        return self.q * self.scale

    @property
    def P(self) -> np.ndarray:  # noqa: N802 - filterpy's name
        return self.f.P

    def _cv(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """``F(dt)`` and ``Q(dt)`` (read-only), kept for the last ``dt`` and scale (scans come at a fixed rate)."""
        if (dt, self.scale) != self._dt:
            self._dt = (dt, self.scale)
            self._fq = cv_matrices(self.dim, self.nb, float(dt), self.q * self.scale)
        return self._fq

    def predict(self, dt: float) -> None:
        """Predict by ``dt`` s: ``x = F x``, ``P = F P F' + Q`` on the filterpy object's ``x`` and ``P``.

        The CV model is linear, so this is exactly what filterpy's ``predict`` computes (for the UKF:
        the unscented transform of a linear map is exact), without its per-call overheads.
        """
        f = self.f
        self._lin = None
        if self.kind == "ekf":
            if dt == 0.0:
                return
            f.x, f.P = x, p = cv_predict(f.x, f.P, self.dim, self.nb, float(dt), self.q * self.scale)
            # filterpy's predict stores copies; x and P are fresh arrays that filterpy's update
            # replaces rather than modifies, so the prior can share them
            f.x_prior, f.P_prior = x, p
        else:
            # The UKF needs fresh sigma points before every update, even for dt = 0, as filterpy's
            # own predict leaves them.
            fm, q = self._cv(dt)
            f.x = fm @ f.x
            f.P = fm @ f.P @ fm.T + q
            f.sigmas_f = f.points_fn.sigma_points(f.x, f.P)
            f.x_prior = f.x.copy()
            f.P_prior = f.P.copy()

    def range_rate_usable(self, own_p, sigma_rr: float) -> bool:
        """Whether the range rate's linearisation holds for the current covariance.

        ``r_dot = u . w`` has the second-order term ``du . dw`` with ``|du| ~ sigma_p / r``; its
        standard deviation ``sigma_p sigma_v / r`` (largest position and velocity sigmas) must stay
        below a tenth of the range-rate noise sigma (its variance under 1 % of R), else the range
        rate is left out of this update. This keeps a freshly initiated track (velocity sigma of
        tens of m/s) from being over-confident; a threshold of 0.5 gave an EKF NEES of about 7
        instead of 6 over the first ten scans (100 runs, 3D).
        """
        return self.rr and _range_rate_usable(self.f.x, self.f.P, self.dim, own_p, sigma_rr)

    def _linearise(self, own_p, own_v, rr):
        """``(h(x), H(x))`` at the current state, computed once per state and scan geometry."""
        lin, x = self._lin, self.f.x
        if lin is not None and lin[0] is x and lin[1] is own_p and lin[2] is own_v and lin[3] == rr:
            return lin[4], lin[5]
        h, hj = radar_h_and_jacobian(x, own_p, own_v, self.dim, rr, self.bias_rows)
        self._lin = (x, own_p, own_v, rr, h, hj)
        return h, hj

    def predicted(self, own_p, own_v, r, rr):
        """Linearised predicted measurement and its covariance S (for gating)."""
        h, hj = self._linearise(own_p, own_v, rr)
        return h, innovation_cov(hj, self.f.P, np.ascontiguousarray(r))

    def update(self, z, r, own_p, own_v, rr) -> float:
        """Update with measurement ``z`` (noise ``r``); return the NIS ``y' S^-1 y``.

        The EKF update is filterpy's ``ExtendedKalmanFilter.update`` (Joseph form, residual with the
        azimuth wrapped) as the compiled :func:`~.kernels.ekf_update`, which the compiled information source
        calls too; the Jacobian and predicted measurement are those already computed at the prior state (by
        the gating, or here). The filterpy object keeps ``x``, ``P``, ``y``, ``S``, ``SI`` and ``R`` as its
        own update would leave them.
        """
        f = self.f
        if self.kind == "ekf":
            h, hj = self._linearise(own_p, own_v, rr)
            r = np.ascontiguousarray(r)
            f.R = r
            f.y = radar_residual(z, h)
            f.x, f.P, f.S, f.SI = ekf_update(f.x, f.P, f.y, hj, r)
        else:
            f.update(z, R=r, own_p=own_p, own_v=own_v, rr=rr)
        self._lin = None
        y = f.y
        nis = float(f.SI.dot(y).dot(y))
        if self.adaptive is not None:
            memory, max_scale = self.adaptive
            self.nis_average = memory * self.nis_average + (1.0 - memory) * nis / y.size
            self.scale = min(max(self.nis_average, 1.0), max_scale)
        return nis


def _range_rate_usable(x, p, dim: int, own_p, sigma_rr: float) -> bool:
    """``sigma_p sigma_v / r <= 0.1 sigma_rr`` (see :meth:`_RadarFilter.range_rate_usable`)."""
    sp = compiled_largest_sigma(p, 0, dim)
    sv = compiled_largest_sigma(p, dim, dim)
    d = x[:dim] - own_p[:dim]
    r = math.sqrt(float(d @ d))
    return sp * sv <= 0.1 * sigma_rr * r


class _RadarIMM:
    """An interacting multiple model (IMM) of constant-velocity radar filters that differ in ``q`` alone.

    Blom and Bar-Shalom's cycle (Bar-Shalom, Li and Kirubarajan 2001, section 11.6) at every scan: the model
    probabilities ``mu`` are mixed through the Markov matrix (``switch`` off the diagonal), each model's
    filter starts from its mixed estimate and predicts with its own ``q``; a detection updates every model
    and re-weights ``mu`` by the Gaussian likelihood of its innovation. The track reports the mixture's
    mean and covariance, spread of the means included, so a manoeuvre that the quiet model cannot follow
    shows in the covariance as soon as the likelihoods shift, and in part before (the loud model's share).
    Gating and the range-rate test use the mixture. Same interface as :class:`_RadarFilter`.
    """

    def __init__(self, kind, dim, qs, x0, p0, rr, bias_rows, switch, mu0):
        self.models = [_RadarFilter(kind, dim, q, np.array(x0, float), np.array(p0, float), rr, bias_rows)
                       for q in qs]  # fmt: skip
        self.qs = np.array(qs, float)
        self.dim, self.rr, self.bias_rows = dim, rr, tuple(bias_rows)
        k = len(qs)
        self.trans = np.full((k, k), switch / (k - 1))
        np.fill_diagonal(self.trans, 1.0 - switch)
        self.mu = np.array(mu0, float)
        self._combine()

    def _combine(self) -> None:
        self._x, self._p = imm_combine(
            np.array([m.x for m in self.models]), np.array([m.P for m in self.models]), self.mu
        )

    @property
    def x(self) -> np.ndarray:
        return self._x

    @property
    def P(self) -> np.ndarray:  # noqa: N802 - filterpy's name
        return self._p

    @property
    def q_effective(self) -> float:
        """The mixture's process noise for a prediction between scans, ``sum mu_j q_j``, m^2/s^3."""
        return float(self.mu @ self.qs)

    def predict(self, dt: float) -> None:
        """Mix, then predict each model by ``dt`` s with its own ``q``; ``mu`` becomes the predicted one."""
        if dt == 0.0:
            return
        # c_j = sum_i p_ij mu_i; each model starts from its mixed estimate (the weights mu_{i|j})
        x0s, p0s, c = imm_mix(
            np.array([m.x for m in self.models]), np.array([m.P for m in self.models]), self.mu, self.trans
        )
        for j, m in enumerate(self.models):
            m.f.x, m.f.P = x0s[j], p0s[j]
            m.predict(dt)
        self.mu = c / c.sum()
        self._combine()

    def range_rate_usable(self, own_p, sigma_rr: float) -> bool:
        return self.rr and _range_rate_usable(self._x, self._p, self.dim, own_p, sigma_rr)

    def predicted(self, own_p, own_v, r, rr):
        """The mixture's linearised predicted measurement and its covariance S (for gating)."""
        h, hj = radar_h_and_jacobian(self._x, own_p, own_v, self.dim, rr, self.bias_rows)
        return h, innovation_cov(hj, self._p, np.ascontiguousarray(r))

    def update(self, z, r, own_p, own_v, rr) -> float:
        """Update every model, re-weight ``mu`` by the likelihoods; return the mixture's prior NIS."""
        h, s = self.predicted(own_p, own_v, r, rr)
        y = radar_residual(z, h)
        nis = float(quadratic_form(s, y))
        loglik = []
        for m in self.models:
            m.update(z, r, own_p, own_v, rr)
            loglik.append(float(gaussian_loglik(np.asarray(m.f.S, float), np.asarray(m.f.y, float).reshape(-1))))
        ll = np.array(loglik)
        post = self.mu * np.exp(ll - ll.max())
        if post.sum() > 0.0 and np.isfinite(post).all():
            self.mu = post / post.sum()
        self._combine()
        return nis


@dataclass(slots=True)
class _Stub:
    """A lone detection waiting for its second point."""

    t: float
    z_pos: np.ndarray
    own_p: np.ndarray
    truth_id: int | None


@dataclass(slots=True)
class _Track:
    track_id: int
    source: str
    filt: object
    t: float
    last_update: float
    confirmed: bool
    truth_id: int | None
    up_m: float
    hits: list = field(default_factory=list)
    last_nis: float | None = None
    nis_dof: int = 0
    updates: int = 1  #: measurements the track has used (two-point initiation counts two)
    started_s: float = math.nan  #: time of the track's first measurement, s


class Tracker:
    """Tracks intruders from radar scans and ADS-B reports.

    Parameters
    ----------
    config:
        Tracker parameters (defaults when ``None``).
    dimension:
        2 (east, north; 4 states) or 3 (6 states), plus bias states for radar tracks.

    Notes
    -----
    Call :meth:`process` with non-decreasing times; then :meth:`estimates` for the guidance time.
    The tracker holds no global state; all its randomness-free logic is deterministic.
    """

    def __init__(self, config: TrackerConfig | None = None, dimension: int = 3):
        if dimension not in (2, 3):
            raise ValueError(f"Tracker dimension must be 2 or 3, got {dimension!r}")
        self.config = config if config is not None else TrackerConfig()
        self.dimension = dimension
        self._radar: list[_Track] = []
        self._adsb: dict[int, _Track] = {}
        self._stubs: list[_Stub] = []
        self._next_id = 1
        self._t_radar = -math.inf
        self._t = -math.inf
        self._gates: dict[tuple[float, int], float] = {}

    # ------------------------------------------------------------------ public
    def process(self, t_s: float, ownship: AircraftState | None, measurements: Iterable) -> None:
        """Ingest the radar scans and ADS-B reports available at ``t_s``.

        Parameters
        ----------
        t_s:
            Current time, s (non-decreasing from call to call).
        ownship:
            Ownship state at ``t_s``. Not used by the measurement model: each
            :class:`~pncag_fdm.sensors.radar.RadarScan` carries the ownship state at its own scan
            time, which is what range, azimuth and elevation are predicted from. May be ``None``.
        measurements:
            :class:`RadarScan` and :class:`AdsbReport` objects with times ``<= t_s``, processed in
            time order; ``None`` entries (a radar that was not due) are skipped. An empty sequence
            just coasts the tracks (and applies deletion at ``t_s``).

        Raises
        ------
        ValueError
            For a measurement later than ``t_s``, a radar scan older than the last one, or ``t_s``
            earlier than the previous call.
        TypeError
            For an object that is neither a scan nor a report.
        """
        if t_s < self._t - _EPS_T:
            raise ValueError(f"Tracker.process: time {t_s} is before the previous call ({self._t})")
        items = [m for m in measurements if m is not None]
        for it in items:
            if not isinstance(it, RadarScan | AdsbReport):
                raise TypeError(f"Tracker.process: expected RadarScan or AdsbReport, got {type(it).__name__}")
            if it.t_s > t_s + _EPS_T:
                raise ValueError(f"Tracker.process: measurement at {it.t_s} s is later than t_s = {t_s}")
        for it in sorted(items, key=lambda m: m.t_s):
            if isinstance(it, RadarScan):
                self._process_scan(it)
            else:
                self._process_adsb(it)
        self._delete(t_s)
        self._t = t_s

    def estimates(self, t_s: float, *, confirmed_only: bool = True, combine: bool = True) -> list[TrackEstimate]:
        """Track estimates predicted to ``t_s`` (the filters are not modified).

        Parameters
        ----------
        t_s:
            Time to predict to, s (at or after each track's last update).
        confirmed_only:
            Report confirmed tracks only (the guidance input); ``False`` adds tentative ones.
        combine:
            Apply the radar / ADS-B choice described in the module docstring; ``False`` reports
            every track of both sources.
        """
        radar = [self._estimate(tr, t_s) for tr in self._radar if tr.confirmed or not confirmed_only]
        adsb = [self._estimate(tr, t_s) for tr in self._adsb.values() if tr.confirmed or not confirmed_only]
        if combine and radar and adsb:
            radar, adsb = self._choose(t_s, radar, adsb)
        return sorted(radar + adsb, key=lambda e: e.track_id)

    # ------------------------------------------------------------------ radar
    def _gate(self, m: int) -> float:
        key = (self.config.gate_probability, m)
        if key not in self._gates:
            self._gates[key] = gate_threshold(self.config.gate_probability, m)
        return self._gates[key]

    def _process_scan(self, scan: RadarScan) -> None:
        cfg = self.config
        if scan.t_s < self._t_radar - _EPS_T:
            raise ValueError(f"Tracker: radar scan at {scan.t_s} s is older than the last one ({self._t_radar})")
        self._t_radar = scan.t_s
        dim = self.dimension
        dets = scan.detections
        rr = cfg.use_range_rate and bool(dets) and dets[0].range_rate_mps is not None
        if self._radar:
            rr = self._radar[0].filt.rr  # one radar: its tracks all use the same channels
        chans = radar_channels(dim, rr)
        own_p = np.asarray(scan.ownship_position_m, float)
        own_v = np.asarray(scan.ownship_velocity_mps, float)
        sig = np.asarray(scan.noise_sigma, float)[list(chans)]
        bsig = np.asarray(scan.bias_sigma, float)[list(chans)]
        r_noise = np.diag(sig**2)
        r_eff = r_noise + np.diag(bsig**2) if cfg.bias_handling == "inflate" else r_noise
        zs = np.array(
            [[(d.range_m, d.azimuth_rad, d.elevation_rad, d.range_rate_mps or 0.0)[c] for c in chans] for d in dets]
        ).reshape(len(dets), len(chans))
        for tr in self._radar:
            tr.filt.predict(scan.t_s - tr.t)
            tr.t = scan.t_s
        # a detection with a non-finite channel is neither associated nor used to start a track
        used = ~np.isfinite(zs).all(axis=1)
        assigned = set()
        if self._radar and len(dets):
            m = len(chans)
            d2 = np.full((len(self._radar), len(dets)), _BIG)
            cost = np.full_like(d2, _BIG)
            gates = np.zeros(len(self._radar))
            use_rr = [tr.filt.range_rate_usable(own_p, sig[-1]) for tr in self._radar]
            for i, tr in enumerate(self._radar):
                mi = m if use_rr[i] or not rr else m - 1
                zhat, s = tr.filt.predicted(own_p, own_v, r_eff[:mi, :mi], use_rr[i])
                y = zs[:, :mi] - zhat
                y[:, AZ] = np.mod(y[:, AZ] + np.pi, 2 * np.pi) - np.pi
                si = spd_inverse(s)
                d2[i] = np.where(used, _BIG, [(row @ si) @ row for row in y])
                gate = self._gate(mi)
                gates[i] = gate
                # negative log-likelihood (up to a constant common to all pairs): comparable between
                # tracks that use the range rate and tracks that do not
                cost[i] = np.where(d2[i] <= gate, d2[i] + spd_logdet(s) + mi * _LOG_2PI, _BIG)
            rows, cols = linear_sum_assignment(cost)
            for i, j in zip(rows, cols, strict=True):
                if not d2[i, j] <= gates[i]:  # outside the gate (a forced pair of the assignment)
                    continue
                tr = self._radar[i]
                mi = m if use_rr[i] or not rr else m - 1
                tr.last_nis = tr.filt.update(zs[j, :mi], r_eff[:mi, :mi], own_p, own_v, use_rr[i])
                tr.nis_dof = mi
                tr.last_update = scan.t_s
                tr.updates += 1
                tr.truth_id = dets[j].truth_id
                tr.up_m = float(own_p[2])
                used[j] = True
                assigned.add(i)
        for i, tr in enumerate(self._radar):
            if not tr.confirmed:
                tr.hits.append(i in assigned)
        self._radar = [tr for tr in self._radar if self._mofn(tr)]
        self._initiate(scan, dets, zs, used, own_p, chans, sig, bsig, rr)

    def _mofn(self, tr: _Track) -> bool:
        """Apply M-of-N; return whether the track survives."""
        cfg = self.config
        if tr.confirmed:
            return True
        if sum(tr.hits) >= cfg.confirm_m:
            tr.confirmed = True
            return True
        return len(tr.hits) < cfg.confirm_n

    def _initiate(self, scan, dets, zs, used, own_p, chans, sig, bsig, rr) -> None:
        cfg = self.config
        dim = self.dimension
        t1 = scan.t_s
        self._stubs = [s for s in self._stubs if t1 - s.t <= cfg.init_max_gap_s + _EPS_T and t1 > s.t]
        free = [j for j in range(len(dets)) if not used[j]]
        if not free:
            return
        rpos = np.diag(sig[:dim] ** 2 + (bsig[:dim] ** 2 if cfg.bias_handling != "none" else 0.0))
        pairs: list[tuple[int, int]] = []
        if self._stubs:
            cost = np.full((len(self._stubs), len(free)), _BIG)
            conv1 = [converted_position(zs[j, :dim], own_p, dim) for j in free]
            for a, s in enumerate(self._stubs):
                p0, j0 = converted_position(s.z_pos, s.own_p, dim)
                tgap = t1 - s.t
                for b, (p1, j1) in enumerate(conv1):
                    spread = 4.0 * math.sqrt(np.trace(j0 @ rpos @ j0.T + j1 @ rpos @ j1.T))
                    allowed = cfg.max_speed_mps * tgap + spread
                    dp = p1 - p0
                    c = float(dp @ dp) / (allowed * allowed)
                    if c <= 1.0:
                        cost[a, b] = c
            rows, cols = linear_sum_assignment(cost)
            pairs = [(a, b) for a, b in zip(rows, cols, strict=True) if cost[a, b] <= 1.0]
        taken_stubs = {a for a, _ in pairs}
        taken_free = {b for _, b in pairs}
        for a, b in pairs:
            j = free[b]
            self._new_track(self._stubs[a], scan, zs[j], dets[j].truth_id, own_p, chans, sig, bsig, rr)
        self._stubs = [s for a, s in enumerate(self._stubs) if a not in taken_stubs]
        for b, j in enumerate(free):
            if b not in taken_free:
                self._stubs.append(_Stub(t1, zs[j, :dim].copy(), own_p.copy(), dets[j].truth_id))

    def _new_track(self, stub, scan, z1, truth_id, own_p1, chans, sig, bsig, rr) -> None:
        cfg = self.config
        dim = self.dimension
        big_t = scan.t_s - stub.t
        p0, jac0 = converted_position(stub.z_pos, stub.own_p, dim)
        p1, jac1 = converted_position(z1[:dim], own_p1, dim)
        rows = [k for k in range(len(chans)) if bsig[k] > 0.0] if cfg.bias_handling == "states" else []
        nb = len(rows)
        rpos = sig[:dim] ** 2
        if cfg.bias_handling == "inflate":
            rpos = rpos + bsig[:dim] ** 2
        # errors (estimate - truth): e_p1 = J1 (S b + v1), e_v = (J1 (S b + v1) - J0 (S b + v0)) / T, e_b = -b
        sel = np.zeros((dim, nb))
        for jj, row in enumerate(rows):
            if row < dim:
                sel[row, jj] = 1.0
        n = 2 * dim + nb
        a = np.zeros((n, nb + 2 * dim))
        a[:dim, :nb] = jac1 @ sel
        a[:dim, nb + dim :] = jac1
        a[dim : 2 * dim, :nb] = (jac1 - jac0) @ sel / big_t
        a[dim : 2 * dim, nb : nb + dim] = -jac0 / big_t
        a[dim : 2 * dim, nb + dim :] = jac1 / big_t
        a[2 * dim :, :nb] = -np.eye(nb)
        cov_in = np.diag(np.concatenate([bsig[rows] ** 2, rpos, rpos]))
        p = a @ cov_in @ a.T
        p[dim : 2 * dim, dim : 2 * dim] += cfg.process_noise_psd_m2ps3 * big_t / 3.0 * np.eye(dim)
        x = np.concatenate([p1, (p1 - p0) / big_t, np.zeros(nb)])
        if cfg.motion_model == "imm":
            q = cfg.process_noise_psd_m2ps3
            filt = _RadarIMM(cfg.filter, dim, (q, q * cfg.imm_q_ratio), x, p, rr, rows, cfg.imm_switch_probability,
                             (1.0 - cfg.imm_initial_probability, cfg.imm_initial_probability))  # fmt: skip
        else:
            adaptive = (cfg.adaptive_memory, cfg.adaptive_max_scale) if cfg.adaptive_process_noise else None
            filt = _RadarFilter(cfg.filter, dim, cfg.process_noise_psd_m2ps3, x, p, rr, rows, adaptive)
        tr = _Track(
            track_id=self._next_id, source="radar", filt=filt, t=scan.t_s, last_update=scan.t_s,
            confirmed=cfg.confirm_m <= 2, truth_id=truth_id, up_m=float(own_p1[2]), hits=[True, True],
            updates=2, started_s=stub.t,
        )  # fmt: skip
        self._next_id += 1
        self._radar.append(tr)

    # ------------------------------------------------------------------ ADS-B
    def _process_adsb(self, rep: AdsbReport) -> None:
        dim = self.dimension
        q = self.config.process_noise_psd_m2ps3
        z = np.array(tuple(rep.position_m[:dim]) + tuple(rep.velocity_mps[:dim]))
        r = np.diag(np.array(tuple(rep.position_sigma_m[:dim]) + tuple(rep.velocity_sigma_mps[:dim])) ** 2)
        if not (np.isfinite(z).all() and np.isfinite(r).all() and math.isfinite(rep.t_s)):
            return  # a corrupt report is dropped
        tr = self._adsb.get(rep.truth_id)
        if tr is None:
            kf = KalmanFilter(dim_x=2 * dim, dim_z=2 * dim)
            kf.x = z.copy()
            kf.P = r.copy()
            kf.H = np.eye(2 * dim)
            self._adsb[rep.truth_id] = _Track(
                track_id=self._next_id, source="adsb", filt=kf, t=rep.t_s, last_update=rep.t_s,
                confirmed=True, truth_id=rep.truth_id, up_m=float(rep.position_m[2]), started_s=rep.t_s,
            )  # fmt: skip
            self._next_id += 1
            return
        if rep.t_s < tr.t - _EPS_T:
            return  # out of sequence: older than the track
        kf = tr.filt
        dt = rep.t_s - tr.t
        if dt > 0.0:  # filterpy's KalmanFilter.predict, with the compiled matrices the compiled source uses
            kf.x, kf.P = cv_predict(kf.x, kf.P, dim, 0, float(dt), float(q))
        # filterpy's KalmanFilter.update (H = I) in the Joseph form, the compiled update the radar's EKF uses
        kf.y = z - kf.x
        kf.x, kf.P, kf.S, kf.SI = ekf_update(kf.x, np.ascontiguousarray(kf.P), kf.y, np.eye(2 * dim), r)
        tr.t = tr.last_update = rep.t_s
        tr.updates += 1
        tr.up_m = float(rep.position_m[2])
        tr.last_nis = float(kf.y @ kf.SI @ kf.y)
        tr.nis_dof = 2 * dim

    # ------------------------------------------------------------------ common
    def _predict_kin(self, tr: _Track, t_s: float) -> tuple[np.ndarray, np.ndarray]:
        dim = self.dimension
        k = 2 * dim
        x = np.asarray(tr.filt.x, float).reshape(-1)[:k]
        p = np.asarray(tr.filt.P, float)[:k, :k]
        dt = t_s - tr.t
        if dt < -_EPS_T:
            raise ValueError(f"Tracker.estimates: time {t_s} is before track {tr.track_id}'s state ({tr.t})")
        if dt > 0.0:
            q = getattr(tr.filt, "q_effective", self.config.process_noise_psd_m2ps3)
            x, p = cv_predict(x, np.ascontiguousarray(p), dim, 0, float(dt), float(q))
        return x, p

    def _estimate(self, tr: _Track, t_s: float) -> TrackEstimate:
        dim = self.dimension
        x, p = self._predict_kin(tr, t_s)
        p = 0.5 * (p + p.T)
        p.setflags(write=False)
        if dim == 3:
            pos, vel = tuple(float(c) for c in x[:3]), tuple(float(c) for c in x[3:6])
        else:
            pos, vel = (float(x[0]), float(x[1]), tr.up_m), (float(x[2]), float(x[3]), 0.0)
        return TrackEstimate(
            track_id=tr.track_id, t_s=float(t_s), position_m=pos, velocity_mps=vel, covariance=p,
            source=tr.source, confirmed=tr.confirmed, last_update_s=tr.last_update, truth_id=tr.truth_id,
            dimension=dim, last_nis=tr.last_nis, nis_dof=tr.nis_dof, updates=tr.updates, started_s=tr.started_s,
        )  # fmt: skip

    def _choose(self, t_s, radar: list[TrackEstimate], adsb: list[TrackEstimate]):
        dim = self.dimension
        gate = self._gate(dim)
        cost = np.full((len(radar), len(adsb)), _BIG)
        for i, er in enumerate(radar):
            for j, ea in enumerate(adsb):
                dp = er.state_vector()[:dim] - ea.state_vector()[:dim]
                s = np.ascontiguousarray(er.covariance[:dim, :dim] + ea.covariance[:dim, :dim])
                d2 = float(quadratic_form(s, np.ascontiguousarray(dp)))
                if d2 <= gate:
                    cost[i, j] = d2
        rows, cols = linear_sum_assignment(cost)
        drop_r, drop_a = set(), set()
        for i, j in zip(rows, cols, strict=True):
            if cost[i, j] >= _BIG:
                continue
            if t_s - adsb[j].last_update_s <= self.config.adsb_fresh_s:
                drop_r.add(i)
            else:
                drop_a.add(j)
        return (
            [e for i, e in enumerate(radar) if i not in drop_r],
            [e for j, e in enumerate(adsb) if j not in drop_a],
        )

    def _delete(self, t_s: float) -> None:
        cfg = self.config
        dim = self.dimension

        def alive(tr: _Track) -> bool:
            if t_s - tr.last_update > cfg.delete_after_s:
                return False
            _, p = self._predict_kin(tr, max(t_s, tr.t))
            sigma = compiled_largest_sigma(p, 0, dim)
            return sigma <= cfg.max_position_sigma_m

        self._radar = [tr for tr in self._radar if alive(tr)]
        self._adsb = {k: tr for k, tr in self._adsb.items() if alive(tr)}
