"""The tracked information source of one intruder, compiled (numba): the sensors, the tracker, the source.

What :class:`pncag_fdm.sim.sources.TrackedSource` does for a radar, an ADS-B receiver or both and one
intruder, as one compiled step on arrays, so that a compiled flight can ask it at every guidance update:

* the **radar** (:class:`pncag_fdm.sensors.radar.Radar`): the scan schedule, the field of regard about the
  ownship's velocity, the range, the detection draw and the noise, drawn from the run's ``radar`` stream
  (numba draws ``random()`` and ``normal()`` from a NumPy generator as NumPy does);
* the **ADS-B receiver** (:class:`pncag_fdm.sensors.adsb.AdsbReceiver`): its schedule, dropouts and noise
  from the run's ``adsb`` stream, the delivery latency;
* the **tracker** (:class:`pncag_fdm.tracking.Tracker`) with its EKF (one constant-velocity filter, or the
  IMM of two), bias states, gating, two-point initiation, M-of-N confirmation and deletion; the ADS-B track's
  Kalman filter; with both sensors the measurements in time order and the choice between the intruder's
  radar and ADS-B tracks (the ADS-B track while it is fresh); the numerical steps are the functions of
  :mod:`pncag_fdm.tracking.kernels` that the scalar tracker calls;
* the **source** itself: the refresh every scan and every :attr:`~pncag_fdm.sim.sources.TrackedSource.
  REFRESH_S`, the slots by track identity, the constant-velocity extrapolation of each estimate between
  refreshes.

The state lives in a few arrays (:class:`RadarSourceState`); :func:`source_step` advances it to a time
and writes the estimates by slot. :class:`CompiledRadarSource` wraps it with the information-source
interface, so a scalar run can fly it, and the tests compare it with :class:`TrackedSource` to the bit.

Covered: one intruder; the radar (no false alarms, the EKF (``filter = "ekf"``), ``motion_model`` ``cv``
without adaptive process noise or ``imm``, every ``bias_handling``, with or without range rate), the ADS-B
receiver (every option) or both; 2D and 3D; :func:`supported` says what else is refused.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ...sensors.geometry import in_field_of_regard
from ...tracking.kernels import (
    cv_predict,
    ekf_update,
    gaussian_loglik,
    imm_combine,
    imm_mix,
    innovation_cov,
    largest_sigma,
    quadratic_form,
    radar_h_and_jacobian,
    spd_inverse,
    spd_logdet,
    wrap_pi,
)
from .common import hypot

__all__ = [
    "CompiledRadarSource",
    "RadarSourceState",
    "ask_and_associate",
    "carry_estimates",
    "sensors_on",
    "source_ask",
    "source_quiet",
    "source_step",
    "supported",
    "track_along",
]

#: most radar tracks held at once, stubs waiting for their second point, slots a run can open
MAX_TRACKS, MAX_STUBS, MAX_SLOTS = 8, 16, 256
_BIG = 1e12
_LOG_2PI = math.log(2.0 * math.pi)
_EPS_T = 1e-9
# A constant or a counter's first value handed to a compiled callee is written ``np.int64(0)``: numba types a
# literal ``0`` (or ``-1``, ``True``) as a literal, compiles the callee for it, and then again for ``int64`` once
# the counter's type is known; each such specialization is compiled, linked and optimised for nothing.

# the run's scalars (``cfg``), by index
(C_DIM, C_RR, C_RATE, C_MAX_RANGE, C_FOV_AZ, C_FOV_EL, C_PD, C_MEASURE_RR, C_S0, C_S1, C_S2, C_S3, C_B0, C_B1,
 C_B2, C_B3, C_BS0, C_BS1, C_BS2, C_BS3, C_Q, C_IMM, C_Q_RATIO, C_SWITCH, C_MU0, C_M, C_N, C_DELETE, C_MAX_SIGMA,
 C_MAX_SPEED, C_GAP, C_BIAS, C_REFRESH, C_G1, C_G2, C_G3, C_G4,
 # the source's sensor (RADAR or ADSB); the ADS-B receiver's rate, latency, dropout, sigmas and the intruder's
 # cooperation
 C_KIND, C_A_RATE, C_A_LATENCY, C_A_DROPOUT, C_A_PS0, C_A_PS1, C_A_PS2, C_A_VS0, C_A_VS1, C_A_VS2,
 C_A_COOPERATIVE,
 # the ADS-B track's row of ``info``/``mx``/``mp`` and its report queue's first row of ``stubs``; the tracker's
 # adsb_fresh_s (the radar / ADS-B choice)
 C_A_ROW, C_A_Q0, C_FRESH) = range(51)  # fmt: skip
N_CFG = 51
#: the source's sensors: the radar, the ADS-B receiver, both (the tracker chooses between their tracks)
RADAR, ADSB, FUSED = 0.0, 1.0, 2.0
#: bias handling codes
BIAS_STATES, BIAS_INFLATE, BIAS_NONE = 0.0, 1.0, 2.0

# per-track scalars (``info``), by index
(T_ID, T_T, T_LAST, T_CONFIRMED, T_UP, T_HITS, T_LEN, T_UPDATES, T_STARTED, T_NIS, T_DOF) = range(11)
N_INFO = 11

# the run's counters (``run``), by index: the radar's schedule (its first scan, scans so far), the tracks and
# stubs held, the identities and slots given, the last refresh; the ADS-B receiver's schedule, its queued
# reports, whether its track exists and the slot of its address
(R_T0, R_K, R_T_RADAR, R_T, R_NTR, R_NS, R_NEXT_ID, R_NEXT_SLOT, R_BASE_T, R_NBASE, R_TRACK_RR,
 R_A_T0, R_A_K, R_A_NQ, R_A_HAS, R_A_SLOT) = range(16)  # fmt: skip
N_RUN = 16


def sensors_on(sensors) -> tuple[bool, bool]:
    """Whether the run's radar and its ADS-B receiver fly (its source names them and they are enabled)."""
    radar = sensors.source in ("radar", "radar+adsb") and sensors.radar.enabled
    adsb = sensors.source in ("adsb", "radar+adsb") and sensors.adsb.enabled
    return radar, adsb


def supported(sensors, tracker, scenario) -> str | None:
    """Why this source cannot fly a run's sensors and tracker, or ``None`` if it can."""
    if len(scenario.intruders) != 1:
        return f"{len(scenario.intruders)} intruders (the compiled source tracks one)"
    radar, adsb = sensors_on(sensors)
    if not radar:
        return None if adsb else f"sensors.source = {sensors.source!r} with no sensor enabled"
    if sensors.radar.false_alarm_rate > 0.0:
        return "false alarms (sensors.radar.false_alarm_rate > 0)"
    if tracker.filter != "ekf":
        return f"tracker.filter = {tracker.filter!r}"
    if tracker.motion_model == "cv" and tracker.adaptive_process_noise:
        return "tracker.adaptive_process_noise"
    return None


@dataclass
class RadarSourceState:
    """The arrays of one run's compiled radar source (see the module docstring)."""

    cfg: np.ndarray
    run: np.ndarray
    info: np.ndarray  #: (MAX_TRACKS, N_INFO)
    xs: np.ndarray  #: (MAX_TRACKS, models, n) each model's state
    ps: np.ndarray  #: (MAX_TRACKS, models, n, n) each model's covariance
    mx: np.ndarray  #: (MAX_TRACKS, n) the track's state (the mixture's, or the one model's)
    mp: np.ndarray  #: (MAX_TRACKS, n, n)
    mu: np.ndarray  #: (MAX_TRACKS, models)
    #: (rows, 8): the radar's lone detections (t, the polar position (dim), the ownship position (3)), and the
    #: ADS-B receiver's queued reports (time of applicability, arrival, position (3), velocity (3)) after them
    stubs: np.ndarray
    slot_of: np.ndarray  #: slot of each track identity, -1 for none yet
    base: np.ndarray  #: (MAX_SLOTS, 45): slot, p (3), v (3), covariance (36), updates, age
    bias_rows: np.ndarray  #: the channels with a bias state, in order

    @staticmethod
    def _adsb_cfg(cfg, sensors, tracker, cooperative: bool, row: int, queue0: int) -> None:
        """The ADS-B receiver's entries of ``cfg``: its track in ``row``, its queue from ``stubs[queue0]``."""
        ac = sensors.adsb
        cfg[C_A_RATE], cfg[C_A_LATENCY], cfg[C_A_DROPOUT] = ac.update_rate_hz, ac.latency_s, ac.dropout_probability
        cfg[C_A_PS0 : C_A_PS2 + 1] = ac.position_sigma_m
        cfg[C_A_VS0 : C_A_VS2 + 1] = ac.velocity_sigma_mps
        cfg[C_A_COOPERATIVE] = float(cooperative)
        cfg[C_A_ROW], cfg[C_A_Q0], cfg[C_FRESH] = row, queue0, tracker.adsb_fresh_s

    @staticmethod
    def _run() -> np.ndarray:
        run = np.zeros(N_RUN)
        run[R_T0], run[R_T_RADAR], run[R_T], run[R_BASE_T] = math.nan, -math.inf, -math.inf, -math.inf
        run[R_A_T0], run[R_A_SLOT] = math.nan, -1.0
        run[R_NEXT_ID] = 1.0
        return run

    @classmethod
    def of_adsb(cls, sensors, tracker, dimension: int, cooperative: bool) -> RadarSourceState:
        """A run's state for the ADS-B receiver (its one track in row 0, the report queue in ``stubs``)."""
        from ...sim.sources import TrackedSource

        cfg = np.zeros(N_CFG)
        cfg[C_KIND], cfg[C_DIM], cfg[C_Q] = ADSB, dimension, tracker.process_noise_psd_m2ps3
        cfg[C_DELETE], cfg[C_MAX_SIGMA], cfg[C_REFRESH] = (tracker.delete_after_s, tracker.max_position_sigma_m,
                                                          TrackedSource.REFRESH_S)  # fmt: skip
        cls._adsb_cfg(cfg, sensors, tracker, cooperative, 0, 0)
        n = 2 * dimension
        return cls(
            cfg, cls._run(), np.zeros((1, N_INFO)), np.zeros((1, 1, n)), np.zeros((1, 1, n, n)), np.zeros((1, n)),
            np.zeros((1, n, n)), np.ones((1, 1)), np.zeros((MAX_STUBS, 8)), np.full(1, -1, np.int64),
            np.zeros((MAX_SLOTS, 45)), np.zeros(0, np.int64),
        )  # fmt: skip

    @classmethod
    def of(cls, sensors, tracker, dimension: int, radar_rng: np.random.Generator,
           cooperative: bool = True) -> RadarSourceState:  # fmt: skip
        """A run's state: the radar's per-run biases drawn from ``radar_rng`` as :class:`Radar` draws them; with
        ``sensors.source = "radar+adsb"`` the ADS-B receiver too (its track in the row after the radar's, its
        queue after the radar's stubs; ``cooperative``: whether the intruder broadcasts)."""
        rc = sensors.radar
        if rc.biases:
            bias = tuple(float(b) for b in radar_rng.normal(0.0, 1.0, 4) * np.asarray(rc.bias_sigma))
        else:
            bias = (0.0, 0.0, 0.0, 0.0)
        rr = tracker.use_range_rate and rc.measure_range_rate
        chans = (0, 1, 2)[:dimension] + ((3,) if rr else ())
        bsig = [rc.bias_sigma[c] for c in chans]
        rows = [k for k in range(len(chans)) if bsig[k] > 0.0] if tracker.bias_handling == "states" else []
        n = 2 * dimension + len(rows)
        models = 2 if tracker.motion_model == "imm" else 1
        cfg = np.zeros(N_CFG)
        cfg[C_DIM], cfg[C_RR], cfg[C_RATE], cfg[C_MAX_RANGE] = dimension, rr, rc.update_rate_hz, rc.max_range_m
        cfg[C_FOV_AZ], cfg[C_FOV_EL] = rc.field_of_regard_azimuth_rad, rc.field_of_regard_elevation_rad
        cfg[C_PD], cfg[C_MEASURE_RR] = rc.detection_probability, rc.measure_range_rate
        cfg[C_S0 : C_S3 + 1] = rc.noise_sigma
        cfg[C_B0 : C_B3 + 1] = bias
        cfg[C_BS0 : C_BS3 + 1] = rc.bias_sigma
        cfg[C_Q], cfg[C_IMM], cfg[C_Q_RATIO] = tracker.process_noise_psd_m2ps3, models == 2, tracker.imm_q_ratio
        cfg[C_SWITCH], cfg[C_MU0] = tracker.imm_switch_probability, tracker.imm_initial_probability
        cfg[C_M], cfg[C_N], cfg[C_DELETE] = tracker.confirm_m, tracker.confirm_n, tracker.delete_after_s
        cfg[C_MAX_SIGMA], cfg[C_MAX_SPEED] = tracker.max_position_sigma_m, tracker.max_speed_mps
        cfg[C_GAP] = tracker.init_max_gap_s
        cfg[C_BIAS] = {"states": BIAS_STATES, "inflate": BIAS_INFLATE, "none": BIAS_NONE}[tracker.bias_handling]
        from ...sim.sources import TrackedSource
        from ...tracking.tracker import gate_threshold

        cfg[C_REFRESH] = TrackedSource.REFRESH_S
        for m in range(1, 5):
            cfg[C_G1 + m - 1] = gate_threshold(tracker.gate_probability, m)
        fused = sensors_on(sensors)[1]
        rows_held, stub_rows = MAX_TRACKS, MAX_STUBS
        if fused:
            cfg[C_KIND] = FUSED
            cls._adsb_cfg(cfg, sensors, tracker, cooperative, MAX_TRACKS, MAX_STUBS)
            rows_held, stub_rows = MAX_TRACKS + 1, 2 * MAX_STUBS
        return cls(
            cfg, cls._run(), np.zeros((rows_held, N_INFO)), np.zeros((rows_held, models, n)),
            np.zeros((rows_held, models, n, n)), np.zeros((rows_held, n)), np.zeros((rows_held, n, n)),
            np.zeros((rows_held, models)), np.zeros((stub_rows, 8)), np.full(4096, -1, np.int64),
            np.zeros((MAX_SLOTS, 45)), np.array(rows, np.int64),
        )  # fmt: skip


def empty_arrays() -> tuple:
    """Arrays of :class:`RadarSourceState`'s types and shapes' ranks, empty (a kernel on perfect information
    takes them and never reads them)."""
    z = np.zeros
    return (z(0), z(0), z((0, 0)), z((0, 0, 0)), z((0, 0, 0, 0)), z((0, 0)), z((0, 0, 0)), z((0, 0)), z((0, 0)),
            np.zeros(0, np.int64), z((0, 0)), np.zeros(0, np.int64))  # fmt: skip


# ---------------------------------------------------------------------------------------------- the models
@njit(cache=True)
def _residual(z, h):
    """:func:`pncag_fdm.tracking.models.radar_residual`: ``z - h``, the azimuth wrapped."""
    y = z - h
    y[1] = wrap_pi(y[1])
    return y


@njit(cache=True)
def _mod_2pi_centred(a):
    """``numpy.mod(a + pi, 2 pi) - pi``, NumPy's floored modulo."""
    two_pi = 2.0 * math.pi
    b = a + math.pi
    mod = np.fmod(b, two_pi)
    if mod != 0.0:
        if mod < 0.0:
            mod += two_pi
    else:
        mod = 0.0
    return mod - math.pi


@njit(cache=True)
def _converted(zpos, own_p, dim):
    """:func:`pncag_fdm.tracking.models.converted_position`: the polar position in ENU and its Jacobian."""
    if dim == 3:
        r, az, el = zpos[0], zpos[1], zpos[2]
        ce = math.cos(el)
        p = np.empty(3)
        p[0] = own_p[0] + r * ce * math.cos(az)
        p[1] = own_p[1] + r * ce * math.sin(az)
        p[2] = own_p[2] + r * math.sin(el)
        ca, sa, se = math.cos(az), math.sin(az), math.sin(el)
        j = np.empty((3, 3))
        j[0, 0], j[0, 1], j[0, 2] = ce * ca, -r * ce * sa, -r * se * ca
        j[1, 0], j[1, 1], j[1, 2] = ce * sa, r * ce * ca, -r * se * sa
        j[2, 0], j[2, 1], j[2, 2] = se, 0.0, r * ce
        return p, j
    r, az = zpos[0], zpos[1]
    ca, sa = math.cos(az), math.sin(az)
    p = np.empty(2)
    p[0] = own_p[0] + r * ca
    p[1] = own_p[1] + r * sa
    j = np.empty((2, 2))
    j[0, 0], j[0, 1], j[1, 0], j[1, 1] = ca, -r * sa, sa, r * ca
    return p, j


# ---------------------------------------------------------------------------------------------- a track
@njit(cache=True)
def _combine(xs, ps, mu, mx, mp, i):
    """The IMM mixture's mean and covariance (the spread of the means included), symmetrised."""
    mx[i], mp[i] = imm_combine(xs[i], ps[i], mu[i])


@njit(cache=True)
def _predict_model(xs, ps, i, j, dim, nb, dt, q):
    xs[i, j], ps[i, j] = cv_predict(xs[i, j], ps[i, j], dim, nb, dt, q)


@njit(cache=True)
def _predict_track(st_cfg, xs, ps, mx, mp, mu, i, dt, nb):
    """The track's filter predicted by ``dt``: the EKF, or the IMM's mixing and its models' predictions."""
    if dt == 0.0:
        return
    dim = int(st_cfg[C_DIM])
    q = st_cfg[C_Q]
    if st_cfg[C_IMM] == 0.0:
        _predict_model(xs, ps, i, np.int64(0), dim, nb, dt, q * 1.0)
        mx[i] = xs[i, 0]
        mp[i] = ps[i, 0]
        return
    sw = st_cfg[C_SWITCH]
    trans = np.empty((2, 2))
    trans[0, 0], trans[0, 1], trans[1, 0], trans[1, 1] = 1.0 - sw, sw / 1.0, sw / 1.0, 1.0 - sw
    x0s, p0s, c = imm_mix(xs[i], ps[i], mu[i], trans)
    for j in range(2):
        xs[i, j] = x0s[j]
        ps[i, j] = p0s[j]
        qj = q if j == 0 else q * st_cfg[C_Q_RATIO]
        _predict_model(xs, ps, i, j, dim, nb, dt, qj * 1.0)
    total = c[0] + c[1]
    mu[i, 0] = c[0] / total
    mu[i, 1] = c[1] / total
    _combine(xs, ps, mu, mx, mp, i)


@njit(cache=True)
def _update_track(st_cfg, xs, ps, mx, mp, mu, i, z, r, own_p, own_v, rr, bias_rows):
    """The track updated with the measurement ``z`` (noise ``r``); returns the NIS (the mixture's prior one)."""
    dim = int(st_cfg[C_DIM])
    if st_cfg[C_IMM] == 0.0:
        h, hj = radar_h_and_jacobian(xs[i, 0], own_p, own_v, dim, rr, bias_rows)
        y = _residual(z, h)
        x, p, s, si = ekf_update(xs[i, 0], ps[i, 0], y, hj, r)
        xs[i, 0], ps[i, 0], mx[i], mp[i] = x, p, x, p
        return (si @ y) @ y
    h, hj = radar_h_and_jacobian(mx[i], own_p, own_v, dim, rr, bias_rows)
    s = innovation_cov(hj, mp[i], r)
    y = _residual(z, h)
    nis = quadratic_form(s, y)
    ll = np.empty(2)
    for j in range(2):
        hm, hjm = radar_h_and_jacobian(xs[i, j], own_p, own_v, dim, rr, bias_rows)
        ym = _residual(z, hm)
        x, p, sm, _ = ekf_update(xs[i, j], ps[i, j], ym, hjm, r)
        xs[i, j], ps[i, j] = x, p
        ll[j] = gaussian_loglik(sm, ym)
    post = mu[i] * np.exp(ll - ll.max())
    total = post[0] + post[1]
    if total > 0.0 and np.isfinite(post[0]) and np.isfinite(post[1]):
        mu[i, 0] = post[0] / total
        mu[i, 1] = post[1] / total
    _combine(xs, ps, mu, mx, mp, i)
    return nis


@njit(cache=True)
def _range_rate_usable(mx, mp, i, dim, own_p, sigma_rr):
    d = mx[i, :dim] - own_p[:dim]
    r = math.sqrt(d @ d)
    return largest_sigma(mp[i], np.int64(0), dim) * largest_sigma(mp[i], dim, dim) <= 0.1 * sigma_rr * r


@njit(cache=True)
def _predict_row(mx, mp, info, i, t, dim, q):
    """Row ``i``'s kinematic mean and covariance predicted to ``t`` with the process noise ``q`` (the filter
    untouched)."""
    k = 2 * dim
    x = mx[i, :k].copy()
    p = np.ascontiguousarray(mp[i, :k, :k])
    dt = t - info[i, T_T]
    if dt > 0.0:
        x, p = cv_predict(x, p, dim, np.int64(0), dt, q)
    return x, p


@njit(cache=True)
def _predict_kin(st_cfg, mx, mp, mu, info, i, t):
    """A radar track's kinematic mean and covariance predicted to ``t`` (its filter's, or the IMM's
    probability-weighted, process noise)."""
    q = st_cfg[C_Q] * 1.0
    if st_cfg[C_IMM] != 0.0 and t - info[i, T_T] > 0.0:
        qs = np.empty(2)
        qs[0], qs[1] = st_cfg[C_Q], st_cfg[C_Q] * st_cfg[C_Q_RATIO]
        q = np.dot(mu[i], qs)
    return _predict_row(mx, mp, info, i, t, int(st_cfg[C_DIM]), q)


# ---------------------------------------------------------------------------------------------- the tracker
@njit(cache=True)
def _remove_track(run, info, xs, ps, mx, mp, mu, i):
    """Drop track ``i``, the later ones moving up (the list keeps its order)."""
    ntr = int(run[R_NTR])
    for k in range(i, ntr - 1):
        info[k], xs[k], ps[k], mx[k], mp[k], mu[k] = info[k + 1], xs[k + 1], ps[k + 1], mx[k + 1], mp[k + 1], mu[k + 1]
    run[R_NTR] = ntr - 1


@njit(cache=True)
def _new_track(cfg, run, info, xs, ps, mx, mp, mu, stub, t, z1, own_p1, sig, bsig, bias_rows):
    """A track started from a stub and a detection: two-point initiation with the bias states' prior."""
    dim = int(cfg[C_DIM])
    big_t = t - stub[0]
    zp0 = stub[1 : 1 + dim].copy()
    own0 = stub[4:7].copy()
    p0, jac0 = _converted(zp0, own0, dim)
    p1, jac1 = _converted(z1[:dim].copy(), own_p1, dim)
    nb = bias_rows.shape[0]
    rpos = sig[:dim] * sig[:dim]
    if cfg[C_BIAS] == BIAS_INFLATE:
        rpos = rpos + bsig[:dim] * bsig[:dim]
    sel = np.zeros((dim, nb))
    for jj in range(nb):
        if bias_rows[jj] < dim:
            sel[bias_rows[jj], jj] = 1.0
    n = 2 * dim + nb
    a = np.zeros((n, nb + 2 * dim))
    a[:dim, :nb] = jac1 @ sel
    a[:dim, nb + dim :] = jac1
    a[dim : 2 * dim, :nb] = ((jac1 - jac0) @ sel) / big_t
    a[dim : 2 * dim, nb : nb + dim] = -jac0 / big_t
    a[dim : 2 * dim, nb + dim :] = jac1 / big_t
    for jj in range(nb):
        a[2 * dim + jj, jj] = -1.0
    diag = np.empty(nb + 2 * dim)
    for jj in range(nb):
        diag[jj] = bsig[bias_rows[jj]] * bsig[bias_rows[jj]]
    diag[nb : nb + dim] = rpos
    diag[nb + dim :] = rpos
    p = (a @ np.diag(diag)) @ a.T
    add = cfg[C_Q] * big_t / 3.0
    for d in range(dim):
        for e in range(dim):
            p[dim + d, dim + e] += add * (1.0 if d == e else 0.0)
    x = np.zeros(n)
    x[:dim] = p1
    x[dim : 2 * dim] = (p1 - p0) / big_t
    k = int(run[R_NTR])
    if k >= MAX_TRACKS:
        raise ValueError("the compiled radar source holds at most MAX_TRACKS tracks")
    if cfg[C_IMM] == 0.0:
        xs[k, 0], ps[k, 0], mx[k], mp[k] = x, p, x, p
    else:
        for j in range(2):
            xs[k, j], ps[k, j] = x, p
        mu[k, 0], mu[k, 1] = 1.0 - cfg[C_MU0], cfg[C_MU0]
        _combine(xs, ps, mu, mx, mp, k)
    info[k, :] = 0.0
    info[k, T_ID], info[k, T_T], info[k, T_LAST] = run[R_NEXT_ID], t, t
    info[k, T_CONFIRMED] = 1.0 if cfg[C_M] <= 2 else 0.0
    info[k, T_UP], info[k, T_HITS], info[k, T_LEN], info[k, T_UPDATES] = own_p1[2], 2.0, 2.0, 2.0
    info[k, T_STARTED], info[k, T_NIS] = stub[0], math.nan
    run[R_NEXT_ID] += 1.0
    run[R_NTR] = k + 1


@njit(cache=True)
def _process_scan(cfg, run, info, xs, ps, mx, mp, mu, stubs, bias_rows, t, own_p, own_v, detected, zdet):
    """:meth:`Tracker._process_scan` for a scan of at most one detection (``zdet``: range, azimuth,
    elevation, range rate)."""
    dim = int(cfg[C_DIM])
    ntr = int(run[R_NTR])
    run[R_T_RADAR] = t
    rr = cfg[C_RR] != 0.0 and detected
    if ntr > 0:
        rr = run[R_TRACK_RR] != 0.0
    nchan = dim + (1 if rr else 0)
    chans = np.empty(nchan, np.int64)
    for c in range(dim):
        chans[c] = c
    if rr:
        chans[dim] = 3
    sig = np.empty(nchan)
    bsig = np.empty(nchan)
    z = np.empty(nchan)
    for c in range(nchan):
        sig[c] = cfg[C_S0 + chans[c]]
        bsig[c] = cfg[C_BS0 + chans[c]]
        z[c] = zdet[chans[c]]
    r_eff = np.diag(sig * sig)
    if cfg[C_BIAS] == BIAS_INFLATE:
        r_eff = r_eff + np.diag(bsig * bsig)
    nb = bias_rows.shape[0]
    for i in range(ntr):
        _predict_track(cfg, xs, ps, mx, mp, mu, i, t - info[i, T_T], nb)
        info[i, T_T] = t
    used = not (detected and np.all(np.isfinite(z)))
    assigned = -1
    if ntr > 0 and detected:
        best, best_cost = np.int64(-1), np.inf
        d2s = np.empty(ntr)
        gates = np.empty(ntr)
        use_rr = np.zeros(ntr, np.bool_)
        for i in range(ntr):
            use_rr[i] = rr and _range_rate_usable(mx, mp, i, dim, own_p, sig[nchan - 1])
            mi = nchan if (use_rr[i] or not rr) else nchan - 1
            r_i = np.ascontiguousarray(r_eff[:mi, :mi])
            h, hj = radar_h_and_jacobian(mx[i], own_p, own_v, dim, use_rr[i], bias_rows)
            s = innovation_cov(hj, mp[i], r_i)
            y = z[:mi] - h
            y[1] = _mod_2pi_centred(y[1])
            si = spd_inverse(s)
            d2 = _BIG if used else (y @ si) @ y
            gate = cfg[C_G1 + mi - 1]
            d2s[i], gates[i] = d2, gate
            cost = d2 + spd_logdet(s) + mi * _LOG_2PI if d2 <= gate else _BIG
            if cost < best_cost:
                best, best_cost = i, cost
        if best >= 0 and d2s[best] <= gates[best]:
            i = best
            mi = nchan if (use_rr[i] or not rr) else nchan - 1
            r_i = np.ascontiguousarray(r_eff[:mi, :mi])
            info[i, T_NIS] = _update_track(cfg, xs, ps, mx, mp, mu, i, z[:mi].copy(), r_i, own_p, own_v, use_rr[i],
                                           bias_rows)  # fmt: skip
            info[i, T_DOF] = mi
            info[i, T_LAST] = t
            info[i, T_UPDATES] += 1.0
            info[i, T_UP] = own_p[2]
            used = True
            assigned = i
    for i in range(ntr):
        if info[i, T_CONFIRMED] == 0.0:
            info[i, T_LEN] += 1.0
            if i == assigned:
                info[i, T_HITS] += 1.0
    i = np.int64(0)
    while i < int(run[R_NTR]):  # M of N
        if info[i, T_CONFIRMED] == 0.0:
            if info[i, T_HITS] >= cfg[C_M]:
                info[i, T_CONFIRMED] = 1.0
            elif info[i, T_LEN] >= cfg[C_N]:
                _remove_track(run, info, xs, ps, mx, mp, mu, i)
                continue
        i += 1
    # initiation: the stubs still waiting, the detection no track took
    ns = int(run[R_NS])
    keep = 0
    for a in range(ns):
        if t - stubs[a, 0] <= cfg[C_GAP] + _EPS_T and t > stubs[a, 0]:
            stubs[keep] = stubs[a]
            keep += 1
    run[R_NS] = ns = keep
    if used:
        return
    rpos_v = sig[:dim] * sig[:dim]
    if cfg[C_BIAS] != BIAS_NONE:
        rpos_v = rpos_v + bsig[:dim] * bsig[:dim]
    else:
        rpos_v = rpos_v + 0.0
    rpos = np.diag(rpos_v)
    pair = -1
    if ns > 0:
        p1, j1 = _converted(z[:dim].copy(), own_p, dim)
        best_cost = np.inf
        for a in range(ns):
            p0, j0 = _converted(stubs[a, 1 : 1 + dim].copy(), stubs[a, 4:7].copy(), dim)
            tgap = t - stubs[a, 0]
            tr = ((j0 @ rpos) @ j0.T) + ((j1 @ rpos) @ j1.T)
            trace = 0.0
            for d in range(dim):
                trace += tr[d, d]
            spread = 4.0 * math.sqrt(trace)
            allowed = cfg[C_MAX_SPEED] * tgap + spread
            dp = p1 - p0
            c = (dp @ dp) / (allowed * allowed)
            cost = c if c <= 1.0 else _BIG
            if cost < best_cost:
                pair, best_cost = a, cost
        if best_cost > 1.0:
            pair = -1
    if pair >= 0:
        if int(run[R_NTR]) == 0:
            run[R_TRACK_RR] = 1.0 if rr else 0.0
        _new_track(cfg, run, info, xs, ps, mx, mp, mu, stubs[pair].copy(), t, z, own_p, sig, bsig, bias_rows)
        for a in range(pair, ns - 1):
            stubs[a] = stubs[a + 1]
        run[R_NS] = ns - 1
    else:
        if ns >= MAX_STUBS:
            raise ValueError("the compiled radar source holds at most MAX_STUBS lone detections")
        stubs[ns, :] = 0.0
        stubs[ns, 0] = t
        stubs[ns, 1 : 1 + dim] = z[:dim]
        stubs[ns, 4:7] = own_p
        run[R_NS] = ns + 1


@njit(cache=True)
def _delete(cfg, run, info, mx, mp, mu, xs, ps, t):
    """Tracks not updated for ``delete_after_s``, or too uncertain, are dropped."""
    dim = int(cfg[C_DIM])
    i = np.int64(0)
    while i < int(run[R_NTR]):
        alive = not (t - info[i, T_LAST] > cfg[C_DELETE])
        if alive:
            _, p = _predict_kin(cfg, mx, mp, mu, info, i, max(t, info[i, T_T]))
            alive = largest_sigma(p, np.int64(0), dim) <= cfg[C_MAX_SIGMA]
        if not alive:
            _remove_track(run, info, xs, ps, mx, mp, mu, i)
        else:
            i += 1


# ---------------------------------------------------------------------------------------------- the source
@njit(cache=True)
def _scan(cfg, bias, rng, own_p, own_v, int_p, int_v, zdet):
    """:meth:`Radar.scan`'s detection of the one intruder (``zdet`` filled); whether there is one."""
    vx, vy, vz = own_v[0], own_v[1], own_v[2]
    vh = hypot(vx, vy)
    if vh == 0.0 and vz == 0.0:
        heading, pitch = 0.0, 0.0
    else:
        heading = math.atan2(vy, vx) if vh > 0.0 else 0.0
        pitch = math.atan2(vz, vh)
    dx, dy, dz = int_p[0] - own_p[0], int_p[1] - own_p[1], int_p[2] - own_p[2]
    dvx, dvy, dvz = int_v[0] - own_v[0], int_v[1] - own_v[1], int_v[2] - own_v[2]
    rh = hypot(dx, dy)
    r = hypot(rh, dz)
    az = math.atan2(dy, dx)
    el = math.atan2(dz, rh)
    rr = (dx * dvx + dy * dvy + dz * dvz) / r if r > 0 else 0.0
    if not (0.0 < r <= cfg[C_MAX_RANGE]):
        return False
    if not in_field_of_regard(heading, pitch, 0.0, dx, dy, dz, cfg[C_FOV_AZ], cfg[C_FOV_EL]):
        return False
    if rng.random() >= cfg[C_PD]:
        return False
    n = rng.normal(0.0, 1.0, 4)
    zdet[0] = r + bias[0] + cfg[C_S0] * n[0]
    zdet[1] = wrap_pi(az + bias[1] + cfg[C_S1] * n[1])
    zdet[2] = el + bias[2] + cfg[C_S2] * n[2]
    zdet[3] = (rr + bias[3] + cfg[C_S3] * n[3]) if cfg[C_MEASURE_RR] != 0.0 else 0.0
    return True


@njit(cache=True)
def _radar_due(cfg, run, t):
    """``Radar.due``: the first scan, or the next one's time reached."""
    return math.isnan(run[R_T0]) or t >= run[R_T0] + run[R_K] / cfg[C_RATE] - 1e-9


@njit(cache=True)
def _adsb_due(cfg, run, t):
    """The ADS-B receiver's first report, or the next one's time reached."""
    return math.isnan(run[R_A_T0]) or t >= run[R_A_T0] + run[R_A_K] / cfg[C_A_RATE] - 1e-9


@njit(cache=True)
def _refresh_due(cfg, run, t):
    """``TrackedSource``'s refresh without a measurement: ``REFRESH_S`` since the last."""
    return t - run[R_BASE_T] >= cfg[C_REFRESH] - 1e-9


@njit(cache=True)
def _adsb_receive(cfg, run, stubs, rng, t, int_p, int_v):
    """:meth:`~pncag_fdm.sensors.adsb.AdsbReceiver.receive`: the report due at ``t`` queued (unless dropped),
    and the number of the queue's first rows received by ``t`` (the caller takes them off)."""
    rate = cfg[C_A_RATE]
    q0 = int(cfg[C_A_Q0])
    due = _adsb_due(cfg, run, t)
    if math.isnan(run[R_A_T0]):
        run[R_A_T0] = t
    if due:
        while run[R_A_T0] + run[R_A_K] / rate <= t + 1e-9:
            run[R_A_K] += 1.0
        if cfg[C_A_COOPERATIVE] != 0.0 and not rng.random() < cfg[C_A_DROPOUT]:
            n = rng.normal(0.0, 1.0, 6)
            nq = int(run[R_A_NQ])
            if q0 + nq >= stubs.shape[0] or nq >= MAX_STUBS:
                raise ValueError("the compiled ADS-B source ran out of room for its delayed reports")
            row = stubs[q0 + nq]
            row[0], row[1] = t, t + cfg[C_A_LATENCY]
            for c in range(3):
                row[2 + c] = int_p[c] + cfg[C_A_PS0 + c] * n[c]
                row[5 + c] = int_v[c] + cfg[C_A_VS0 + c] * n[3 + c]
            run[R_A_NQ] = nq + 1
    received = 0
    for q in range(int(run[R_A_NQ])):  # reports are queued in time order with one latency: a prefix is due
        if stubs[q0 + q, 1] <= t + 1e-9:
            received += 1
    return received


@njit(cache=True)
def _process_adsb(cfg, run, info, mx, mp, rep):
    """``Tracker._process_adsb`` of one report (a queue row) for the one intruder's track (row ``C_A_ROW``)."""
    dim = int(cfg[C_DIM])
    a = int(cfg[C_A_ROW])
    k = 2 * dim
    z = np.empty(k)
    r = np.zeros((k, k))
    for c in range(dim):
        z[c], z[dim + c] = rep[2 + c], rep[5 + c]
        r[c, c] = cfg[C_A_PS0 + c] * cfg[C_A_PS0 + c]
        r[dim + c, dim + c] = cfg[C_A_VS0 + c] * cfg[C_A_VS0 + c]
    if run[R_A_HAS] == 0.0:  # a new track, with the tracker's next identity (its slot is its address's)
        mx[a, :k] = z
        mp[a, :k, :k] = r
        info[a, :] = 0.0
        info[a, T_ID], info[a, T_T], info[a, T_LAST], info[a, T_CONFIRMED] = run[R_NEXT_ID], rep[0], rep[0], 1.0
        info[a, T_UP], info[a, T_UPDATES], info[a, T_STARTED] = rep[4], 1.0, rep[0]
        run[R_A_HAS] = 1.0
        run[R_NEXT_ID] += 1.0
        return
    if rep[0] < info[a, T_T] - _EPS_T:
        return  # out of sequence: older than the track
    x = mx[a, :k].copy()
    p = np.ascontiguousarray(mp[a, :k, :k])
    dt = rep[0] - info[a, T_T]
    if dt > 0.0:
        x, p = cv_predict(x, p, dim, np.int64(0), dt, cfg[C_Q] * 1.0)
    x, p, _, _ = ekf_update(x, np.ascontiguousarray(p), z - x, np.eye(k), r)
    mx[a, :k] = x
    mp[a, :k, :k] = p
    info[a, T_T] = info[a, T_LAST] = rep[0]
    info[a, T_UPDATES] += 1.0
    info[a, T_UP] = rep[4]


@njit(cache=True)
def _predict_adsb(cfg, mx, mp, info, t):
    """The ADS-B track's mean and covariance predicted to ``t`` (its Kalman filter's process noise)."""
    return _predict_row(mx, mp, info, int(cfg[C_A_ROW]), t, int(cfg[C_DIM]), cfg[C_Q] * 1.0)


@njit(cache=True)
def _delete_adsb(cfg, run, info, mx, mp, t):
    """The ADS-B track dropped when not updated for ``delete_after_s``, or too uncertain."""
    if run[R_A_HAS] == 0.0:
        return
    a = int(cfg[C_A_ROW])
    alive = not (t - info[a, T_LAST] > cfg[C_DELETE])
    if alive:
        _, p = _predict_adsb(cfg, mx, mp, info, max(t, info[a, T_T]))
        alive = largest_sigma(p, np.int64(0), int(cfg[C_DIM])) <= cfg[C_MAX_SIGMA]
    if not alive:
        run[R_A_HAS] = 0.0


@njit(cache=True)
def _emit(base, nbase, slot, x, p, up, updates, started, t, dim):
    """An estimate's row of ``base``: slot, position, velocity, the 6x6 covariance, updates, age."""
    row = base[nbase]
    row[:] = 0.0
    row[0] = slot
    if dim == 3:
        row[1:4] = x[:3]
        row[4:7] = x[3:6]
        row[7:43] = p.ravel()
    else:
        row[1], row[2], row[3] = x[0], x[1], up
        row[4], row[5], row[6] = x[2], x[3], 0.0
        index = (0, 1, -1, 2, 3, -1)
        for a in range(6):
            for b in range(6):
                if index[a] >= 0 and index[b] >= 0:
                    row[7 + 6 * a + b] = p[index[a], index[b]]
    row[43] = updates
    row[44] = t - started if math.isfinite(started) else 0.0


@njit(cache=True)
def source_step(cfg, run, info, xs, ps, mx, mp, mu, stubs, slot_of, base, bias_rows, rngs, t, own_p, own_v, int_p,
                int_v, seen, covariance):  # fmt: skip
    """Advance the source to ``t`` (the radar's scan if one is due, the ADS-B reports received by then; the
    tracker; the refresh) and write the estimates by slot into ``seen`` (one row per slot: present, p (3),
    v (3), covariance (36), updates, age); returns the number of slots opened so far. ``rngs``: the radar's
    generator and the ADS-B receiver's (each run draws from a stream of its own for each); ``covariance``:
    whether ``seen`` gets the covariances too (:func:`carry_estimates`)."""
    dim = int(cfg[C_DIM])
    kind = cfg[C_KIND]
    rate = cfg[C_RATE]
    scanned = False
    detected = False
    received = 0
    zdet = np.empty(0)
    if kind != ADSB and _radar_due(cfg, run, t):
        zdet = np.zeros(4)
        if math.isnan(run[R_T0]):
            run[R_T0] = t
        while run[R_T0] + run[R_K] / rate <= t + 1e-9:
            run[R_K] += 1.0
        detected = _scan(cfg, cfg[C_B0 : C_B3 + 1], rngs[0], own_p, own_v, int_p, int_v, zdet)
        scanned = True
    if kind != RADAR:
        received = _adsb_receive(cfg, run, stubs, rngs[1], t, int_p, int_v)
    if scanned or received > 0 or _refresh_due(cfg, run, t):
        # Tracker.process: the measurements in time order, the scan (at t) after the reports applicable before t
        q0 = int(cfg[C_A_Q0])
        q = 0
        while q < received and stubs[q0 + q, 0] < t:
            _process_adsb(cfg, run, info, mx, mp, stubs[q0 + q])
            q += 1
        if scanned:
            _process_scan(cfg, run, info, xs, ps, mx, mp, mu, stubs, bias_rows, t, own_p, own_v, detected, zdet)
        while q < received:
            _process_adsb(cfg, run, info, mx, mp, stubs[q0 + q])
            q += 1
        nq = int(run[R_A_NQ])
        for q in range(received, nq):
            stubs[q0 + q - received] = stubs[q0 + q]
        run[R_A_NQ] = nq - received
        _delete(cfg, run, info, mx, mp, mu, xs, ps, t)
        _delete_adsb(cfg, run, info, mx, mp, t)
        run[R_T] = t
        run[R_BASE_T] = t
        # Tracker.estimates: the confirmed tracks predicted to t, the radar / ADS-B choice, in identity order
        k = 2 * dim
        ntr = int(run[R_NTR])
        xr = np.empty((ntr, k))
        pr = np.empty((ntr, k, k))
        keep = np.zeros(ntr, np.bool_)
        nconf = 0
        for i in range(ntr):
            if info[i, T_CONFIRMED] != 0.0:
                x, p = _predict_kin(cfg, mx, mp, mu, info, i, t)
                xr[i] = x
                pr[i] = 0.5 * (p + np.ascontiguousarray(p.T))
                keep[i] = True
                nconf += 1
        has_a = run[R_A_HAS] != 0.0
        a = int(cfg[C_A_ROW])
        if has_a:
            xa, pa = _predict_adsb(cfg, mx, mp, info, t)
            pa = 0.5 * (pa + np.ascontiguousarray(pa.T))
            if nconf > 0:  # Tracker._choose with one ADS-B track: the radar track of least cost in the gate
                best, best_cost = np.int64(-1), _BIG
                for i in range(ntr):
                    if keep[i]:
                        dp = xr[i, :dim] - xa[:dim]
                        sp = np.ascontiguousarray(pr[i, :dim, :dim] + pa[:dim, :dim])
                        d2 = quadratic_form(sp, dp)
                        if d2 <= cfg[C_G1 + dim - 1] and d2 < best_cost:
                            best, best_cost = i, d2
                if best >= 0:
                    if t - info[a, T_LAST] <= cfg[C_FRESH]:
                        keep[best] = False
                    else:
                        has_a = False
        nbase = np.int64(0)
        a_done = not has_a
        for i in range(ntr + 1):
            if not a_done and (i == ntr or info[i, T_ID] > info[a, T_ID]):
                if run[R_A_SLOT] < 0.0:
                    if run[R_NEXT_SLOT] >= base.shape[0]:
                        raise ValueError("the compiled radar source ran out of slots")
                    run[R_A_SLOT] = run[R_NEXT_SLOT]
                    run[R_NEXT_SLOT] += 1.0
                _emit(base, nbase, run[R_A_SLOT], xa, pa, info[a, T_UP], info[a, T_UPDATES], info[a, T_STARTED], t,
                      dim)  # fmt: skip
                nbase += 1
                a_done = True
            if i == ntr or not keep[i]:
                continue
            tid = int(info[i, T_ID])
            if tid >= slot_of.shape[0] or run[R_NEXT_SLOT] >= base.shape[0]:
                raise ValueError("the compiled radar source ran out of track identities or slots")
            if slot_of[tid] < 0:
                slot_of[tid] = int(run[R_NEXT_SLOT])
                run[R_NEXT_SLOT] += 1.0
            _emit(base, nbase, float(slot_of[tid]), xr[i], pr[i], info[i, T_UP], info[i, T_UPDATES], info[i, T_STARTED],
                  t, dim)  # fmt: skip
            nbase += 1
        run[R_NBASE] = nbase
    return carry_estimates(run, base, seen, t, covariance)


@njit(cache=True)
def source_quiet(cfg, run, stubs, t):
    """Whether :func:`source_step` at ``t`` would neither scan, nor receive or draw an ADS-B report, nor
    refresh the tracker, so that all it does is :func:`carry_estimates` (the same tests, in its order)."""
    kind = cfg[C_KIND]
    if kind != ADSB and _radar_due(cfg, run, t):
        return False
    if kind != RADAR:
        if _adsb_due(cfg, run, t):
            return False
        # the queue is in time order (one latency): its first report is the first to arrive
        if run[R_A_NQ] > 0.0 and stubs[int(cfg[C_A_Q0]), 1] <= t + 1e-9:
            return False
    return not _refresh_due(cfg, run, t)


@njit(cache=True)
def carry_estimates(run, base, seen, t, covariance):
    """The last refresh's estimates carried to ``t`` at constant velocity into ``seen`` by slot (the end of
    :func:`source_step`); returns the number of slots opened so far. With ``covariance`` false the rows'
    covariances (entries 7 to 42) are left as they were: a flight whose law reads none of them (the unequipped
    ownship, whose evaluation associates by position) does not pay their carry, most of a quiet update's cost."""
    dt = t - run[R_BASE_T]
    nslot = int(run[R_NEXT_SLOT])
    for s_ in range(nslot):
        seen[s_, 0] = 0.0
    for e in range(int(run[R_NBASE])):
        s_ = int(base[e, 0])
        seen[s_, 0] = 1.0
        for c in range(3):
            seen[s_, 1 + c] = base[e, 1 + c] + base[e, 4 + c] * dt
            seen[s_, 4 + c] = base[e, 4 + c]
        if covariance and dt > 0.0:
            carry_covariance(base[e], dt, seen[s_])
        elif covariance:
            for c in range(7, 43):
                seen[s_, c] = base[e, c]
        seen[s_, 43] = base[e, 43]
        seen[s_, 44] = base[e, 44] + dt
    return nslot


@njit(cache=True)
def carry_covariance(row, dt, out):
    """:func:`~pncag_fdm.guidance.types.constant_velocity_covariance` of an estimate row's covariance (its
    entries 7 to 42) into ``out``'s: ``(F P) F'`` with ``F = [[I, dt I], [0, I]]``, each entry by the same
    operations, without the intermediate ``F P``."""
    for a in range(6):
        for b in range(6):
            pab = row[7 + 6 * a + b]
            if a < 3:
                fp = pab + dt * row[7 + 6 * (a + 3) + b]
                if b < 3:
                    fp3 = row[7 + 6 * a + b + 3] + dt * row[7 + 6 * (a + 3) + b + 3]
                    out[7 + 6 * a + b] = fp + dt * fp3
                else:
                    out[7 + 6 * a + b] = fp
            elif b < 3:
                out[7 + 6 * a + b] = pab + dt * row[7 + 6 * a + b + 3]
            else:
                out[7 + 6 * a + b] = pab


@njit(cache=True, inline="always")
def source_ask(src, s_cfg, s_run, s_stubs, s_base, rngs, t, own_p, own_v, int_p, int_v, seen, covariance):
    """The source at ``t``: :func:`carry_estimates` where :func:`source_quiet`, else :func:`source_step` on
    the arrays ``src`` (``s_cfg``, ``s_run``, ``s_stubs``, ``s_base``: its 0th, 1st, 8th and 10th, taken out
    once by the caller); returns the number of slots. ``covariance``: whether ``seen`` gets the covariances
    (:func:`carry_estimates`).

    Inlined into its callers (``inline="always"``), as :func:`ask_and_associate` is: numba links a compiled
    callee's code into each caller and optimises it there again, so a thin layer compiled on its own costs the
    whole source's optimisation once more (12-14 s each of a cold compile of 260-370 s, `scripts/bench_compile.py`)."""
    if source_quiet(s_cfg, s_run, s_stubs, t):
        return carry_estimates(s_run, s_base, seen, t, covariance)
    return source_step(src[0], src[1], src[2], src[3], src[4], src[5], src[6], src[7], src[8], src[9], src[10],
                       src[11], rngs, t, own_p, own_v, int_p, int_v, seen, covariance)  # fmt: skip


@njit(cache=True, inline="always")
def ask_and_associate(src, s_cfg, s_run, s_stubs, s_base, rngs, t, own_p, own_v, int_p, int_v, seen, rec, row,
                      horizontal, covariance):  # fmt: skip
    """A kernel's guidance update on tracks: the source at ``t`` (the source's arrays ``src``, of which
    ``s_cfg``, ``s_run``, ``s_stubs`` and ``s_base`` are the 0th, 1st, 8th and 10th, taken out once by the
    kernel: on the quiet updates, most of them, only those are read, and a compiled call borrows its
    arrays where taking one out of a tuple or a slice counts a reference, atomically), and the
    evaluation's association there (:func:`pncag_fdm.sim.loop.associate_tracks` with one intruder: of the
    slots with an estimate, the nearest to the intruder, horizontally for the 2D law) written into row ``row``
    of ``rec``: the time, the associated slot (-1: none) and its estimate's position and velocity (``rec[row,
    1]``, the sample, is the caller's). Returns the number of slots."""
    nslot = source_ask(src, s_cfg, s_run, s_stubs, s_base, rngs, t, own_p, own_v, int_p, int_v, seen, covariance)
    best_d2 = np.inf
    rec[row, 0], rec[row, 2] = t, -1.0
    for slot in range(nslot):
        if seen[slot, 0] != 0.0:
            dx, dy, dz = seen[slot, 1] - int_p[0], seen[slot, 2] - int_p[1], seen[slot, 3] - int_p[2]
            d2 = dx * dx + dy * dy + (0.0 if horizontal else dz * dz)
            if d2 < best_d2:
                best_d2 = d2
                rec[row, 2] = slot
                for c in range(6):
                    rec[row, 3 + c] = seen[slot, 1 + c]
    return nslot


@njit(cache=True)
def track_along(cfg, run, info, xs, ps, mx, mp, mu, stubs, slot_of, base, bias_rows, rngs, t, own_p, own_v, int_p,
                int_v):  # fmt: skip
    """The source asked at each time of ``t`` with the ownship's and the intruder's states there (``(n, 3)``
    arrays): per time, the estimate of the first slot that has one (a row of :func:`source_step`'s ``seen``,
    all zeros where none has)."""
    seen = np.zeros((MAX_SLOTS, 45))
    out = np.zeros((t.shape[0], 45))
    src = (cfg, run, info, xs, ps, mx, mp, mu, stubs, slot_of, base, bias_rows)
    covariance = np.bool_(True)
    for k in range(t.shape[0]):  # as the kernels ask it
        nslot = source_ask(src, cfg, run, stubs, base, rngs, t[k], own_p[k], own_v[k], int_p[k], int_v[k], seen,
                           covariance)  # fmt: skip
        for slot in range(nslot):
            if seen[slot, 0] != 0.0:
                out[k] = seen[slot]
                break
    return out


class CompiledRadarSource:
    """:class:`~pncag_fdm.sim.sources.TrackedSource` for a radar and one intruder, on the compiled step.

    Same interface and the same estimates, to the bit (the tests' check); :func:`supported` says which runs
    it covers.
    """

    records_estimates = True

    def __init__(self, scenario, sensors, tracker, seeds):
        why = supported(sensors, tracker, scenario)
        if why is not None:
            raise ValueError(f"the compiled radar source does not fly {why}")
        self.intruder = scenario.intruders[0]
        dim = 3 if scenario.guidance.law == "3d" else 2
        radar, adsb = sensors_on(sensors)
        # each sensor that flies draws from its own stream; one that does not is never drawn from, so the
        # other's generator holds its place in the tuple (the compiled functions take two generators)
        radar_rng = seeds.generator("radar") if radar else None
        adsb_rng = seeds.generator("adsb") if adsb else radar_rng
        cooperative = bool(self.intruder.cooperative)
        if not radar:
            self.state = RadarSourceState.of_adsb(sensors, tracker, dim, cooperative)
            radar_rng = adsb_rng
        else:
            self.state = RadarSourceState.of(sensors, tracker, dim, radar_rng, cooperative)
        self._rngs = (radar_rng, adsb_rng)
        self._seen: np.ndarray | None = None  # the estimates by slot, for __call__ (made at its first call)

    def arrays(self) -> tuple:
        """The state's arrays and the generators (the radar's, the ADS-B receiver's), as the compiled functions
        take them."""
        st = self.state
        return (st.cfg, st.run, st.info, st.xs, st.ps, st.mx, st.mp, st.mu, st.stubs, st.slot_of, st.base,
                st.bias_rows, self._rngs)  # fmt: skip

    def _flight(self, t_s, own_p, own_v) -> tuple:
        """The times, the ownship's states there and the intruder's, as contiguous arrays."""
        t = np.ascontiguousarray(t_s, dtype=float)
        ip, iv = self.intruder.track(t)
        own_p, own_v = (np.ascontiguousarray(a, dtype=float) for a in (own_p, own_v))
        return t, own_p, own_v, np.ascontiguousarray(ip), np.ascontiguousarray(iv)

    def along(self, t_s, own_p, own_v) -> np.ndarray:
        """:func:`track_along` over the times ``t_s`` with the ownship's states there (``(n, 3)`` arrays)."""
        return track_along(*self.arrays(), *self._flight(t_s, own_p, own_v))

    def __call__(self, t_s: float, own):
        from ...guidance.types import ThreatEstimate

        intr = self.intruder.state_at(t_s)
        if self._seen is None:
            self._seen = np.zeros((MAX_SLOTS, 45))
        nslot = source_step(
            *self.arrays(), float(t_s), np.array(own.position_m, float), np.array(own.velocity_mps, float),
            np.array(intr.position_m, float), np.array(intr.velocity_mps, float), self._seen, True,
        )  # fmt: skip
        out = []
        for row in self._seen[:nslot].tolist():
            if row[0] == 0.0:
                out.append(None)
                continue
            cov = tuple(tuple(row[7 + 6 * a : 13 + 6 * a]) for a in range(6))
            out.append(ThreatEstimate(tuple(row[1:4]), tuple(row[4:7]), cov, int(row[43]), row[44]))
        return out
