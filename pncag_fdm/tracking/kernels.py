"""The radar tracker's numerical steps as compiled functions (numba), one definition for both paths.

The scalar tracker (:mod:`.tracker`) calls these with its arrays, and the compiled information source
(:mod:`pncag_fdm.studies.compiled.tracked`) calls the same functions from its kernel, so a track is the
same floats whichever path computed it. The filter's steps are written as loops over the small matrices
(a radar track has 4 to 10 states and 2 to 4 channels), using the constant-velocity transition's structure,
with no BLAS call and no temporary beyond the results: a scan's update costs a few microseconds.

* :func:`cv_predict`: the constant-velocity prediction with bias states, ``F x`` and ``F P F' + Q`` in
  O(n^2) (what :func:`cv_matrices`' ``F`` and ``Q`` give, to rounding).
* :func:`innovation_cov`: ``H P H' + R``.
* :func:`ekf_update`: the EKF's Joseph-form update (filterpy's ``ExtendedKalmanFilter.update`` with the
  residual given, to rounding): ``K = P H' S^-1``, ``x + K y``, ``(I - K H) P (I - K H)' + K R K'``.
* :func:`spd_inverse`, :func:`spd_logdet`, :func:`gaussian_loglik`, :func:`quadratic_form`: a symmetric
  positive definite matrix's inverse and log-determinant, a Gaussian's log-likelihood and ``y' S^-1 y``, by
  Cholesky.
* :func:`imm_mix`, :func:`imm_combine`: the IMM's mixing and its mixture's moments.
* :func:`cv_matrices`: the constant-velocity transition and process noise with bias states.
* :func:`radar_h_and_jacobian`: the radar's predicted measurement and its Jacobian.
* :func:`largest_sigma`: the square root of a 2x2 or 3x3 symmetric block's largest eigenvalue.
* :func:`wrap_pi`: an angle wrapped to (-pi, pi] exactly.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = [
    "cv_matrices",
    "cv_predict",
    "ekf_update",
    "gaussian_loglik",
    "imm_combine",
    "imm_mix",
    "innovation_cov",
    "largest_sigma",
    "quadratic_form",
    "radar_h_and_jacobian",
    "spd_inverse",
    "spd_logdet",
    "wrap_pi",
]

TWO_PI = 2.0 * math.pi


@njit(cache=True)
def _cholesky(s):
    """The lower Cholesky factor of the symmetric positive definite ``s`` (its lower triangle read)."""
    m = s.shape[0]
    lo = np.zeros((m, m))
    for j in range(m):
        d = s[j, j]
        for k in range(j):
            d -= lo[j, k] * lo[j, k]
        d = math.sqrt(d) if d > 0.0 else math.nan  # not positive definite: NaN, as LAPACK's failure would be
        lo[j, j] = d
        for i in range(j + 1, m):
            v = s[i, j]
            for k in range(j):
                v -= lo[i, k] * lo[j, k]
            lo[i, j] = v / d
    return lo


@njit(cache=True)
def spd_inverse(s):
    """The inverse of the symmetric positive definite ``s`` (an innovation covariance), by Cholesky,
    symmetric by construction."""
    m = s.shape[0]
    lo = _cholesky(s)
    li = np.zeros((m, m))  # L^-1, lower triangular
    for j in range(m):
        li[j, j] = 1.0 / lo[j, j]
        for i in range(j + 1, m):
            v = 0.0
            for k in range(j, i):
                v -= lo[i, k] * li[k, j]
            li[i, j] = v / lo[i, i]
    out = np.empty((m, m))
    for i in range(m):
        for j in range(i + 1):
            v = 0.0
            for k in range(i, m):
                v += li[k, i] * li[k, j]
            out[i, j] = v
            out[j, i] = v
    return out


@njit(cache=True)
def _whitened_square(s, y):
    """``(|L^-1 y|^2, log det s)`` with ``L`` the Cholesky factor of ``s``."""
    m = y.shape[0]
    lo = _cholesky(s)
    w = np.empty(m)
    total, logdet = 0.0, 0.0
    for i in range(m):
        v = y[i]
        for k in range(i):
            v -= lo[i, k] * w[k]
        w[i] = v / lo[i, i]
        total += w[i] * w[i]
        logdet += 2.0 * math.log(lo[i, i])
    return total, logdet


@njit(cache=True)
def spd_logdet(s):
    """``log det s`` of the symmetric positive definite ``s``, by Cholesky."""
    lo = _cholesky(s)
    total = 0.0
    for i in range(s.shape[0]):
        total += 2.0 * math.log(lo[i, i])
    return total


@njit(cache=True)
def quadratic_form(s, y):
    """``y' S^-1 y`` for the symmetric positive definite ``s`` (the NIS of a residual ``y``)."""
    return _whitened_square(s, y)[0]


@njit(cache=True)
def gaussian_loglik(s, y):
    """The log-likelihood of the residual ``y`` under ``N(0, S)``: ``-(y' S^-1 y + log det(2 pi S)) / 2``."""
    d2, logdet = _whitened_square(s, y)
    return -0.5 * (d2 + logdet + y.shape[0] * math.log(2.0 * math.pi))


@njit(cache=True)
def _p_ht(p, hj):
    """``P H'`` for the ``(m, n)`` Jacobian ``hj``."""
    m, n = hj.shape[0], hj.shape[1]
    ph = np.zeros((n, m))
    for a in range(n):
        for j in range(m):
            v = 0.0
            for b in range(n):
                v += p[a, b] * hj[j, b]
            ph[a, j] = v
    return ph


@njit(cache=True)
def _h_ph_plus_r(hj, ph, r):
    """``H (P H') + R``."""
    m, n = hj.shape[0], hj.shape[1]
    s = np.empty((m, m))
    for i in range(m):
        for j in range(m):
            v = 0.0
            for b in range(n):
                v += hj[i, b] * ph[b, j]
            s[i, j] = v + r[i, j]
    return s


@njit(cache=True)
def innovation_cov(hj, p, r):
    """``S = H P H' + R``, the predicted measurement's covariance (for gating and the IMM's NIS)."""
    return _h_ph_plus_r(hj, _p_ht(p, hj), r)


@njit(cache=True)
def ekf_update(x, p, y, hj, r):
    """The EKF update of ``(x, P)`` with the residual ``y`` (measured minus predicted, wrapped), the Jacobian
    ``H`` and the noise ``R``: returns ``(x, P, S, S^-1)`` (Joseph form).

    ``A = I - K H`` is not formed: ``A P = P - K (P H')'`` and ``A P A' = A P - ((A P) H') K'``, so the
    update costs ``O(n^2 m)`` for ``n`` states and ``m`` channels.
    """
    n, m = x.shape[0], y.shape[0]
    pht = _p_ht(p, hj)
    s = _h_ph_plus_r(hj, pht, r)
    si = spd_inverse(s)
    k = np.zeros((n, m))
    for a in range(n):
        for j in range(m):
            v = 0.0
            for i in range(m):
                v += pht[a, i] * si[i, j]
            k[a, j] = v
    x_new = np.empty(n)
    for a in range(n):
        v = 0.0
        for j in range(m):
            v += k[a, j] * y[j]
        x_new[a] = x[a] + v
    ap = np.empty((n, n))  # A P = P - K (P H')'
    for a in range(n):
        for b in range(n):
            v = 0.0
            for j in range(m):
                v += k[a, j] * pht[b, j]
            ap[a, b] = p[a, b] - v
    aph = np.zeros((n, m))  # (A P) H'
    for a in range(n):
        for j in range(m):
            v = 0.0
            for b in range(n):
                v += ap[a, b] * hj[j, b]
            aph[a, j] = v
    kr = np.zeros((n, m))
    for a in range(n):
        for j in range(m):
            v = 0.0
            for i in range(m):
                v += k[a, i] * r[i, j]
            kr[a, j] = v
    p_new = np.empty((n, n))
    for a in range(n):
        for b in range(n):
            v = 0.0
            for j in range(m):
                v += (kr[a, j] - aph[a, j]) * k[b, j]
            p_new[a, b] = ap[a, b] + v
    return x_new, p_new, s, si


@njit(cache=True)
def cv_predict(x, p, dim, nb, dt, q):
    """``(F x, F P F' + Q)`` of the constant-velocity model with ``nb`` bias states over ``dt`` (the ``F``
    and ``Q`` of :func:`cv_matrices`), using ``F = [[I, dt I, 0], [0, I, 0], [0, 0, I]]``: O(n^2)."""
    n = x.shape[0]
    xn = x.copy()
    for i in range(dim):
        xn[i] = x[i] + dt * x[dim + i]
    fp = p.copy()  # F P: the position rows gain dt times the velocity rows
    for i in range(dim):
        for b in range(n):
            fp[i, b] = p[i, b] + dt * p[dim + i, b]
    pn = fp.copy()  # (F P) F': the position columns gain dt times the velocity columns
    for a in range(n):
        for i in range(dim):
            pn[a, i] = fp[a, i] + dt * fp[a, dim + i]
    q3 = q * math.pow(dt, 3.0) / 3.0
    q2 = q * math.pow(dt, 2.0) / 2.0
    q1 = q * dt
    for i in range(dim):
        pn[i, i] += q3
        pn[i, dim + i] += q2
        pn[dim + i, i] += q2
        pn[dim + i, dim + i] += q1
    return xn, pn


@njit(cache=True)
def imm_mix(xs, ps, mu, trans):
    """The IMM's mixing (Blom and Bar-Shalom): each model's starting estimate ``(x0j, P0j)`` from the models'
    ``xs`` (k, n) and ``ps`` (k, n, n) with the weights ``mu_{i|j}`` of the probabilities ``mu`` through the
    Markov matrix ``trans``, symmetrised; returns ``(x0s, p0s, c)`` with ``c`` the predicted probabilities
    (not normalised)."""
    k, n = xs.shape[0], xs.shape[1]
    c = np.zeros(k)
    for j in range(k):
        for i in range(k):
            c[j] += trans[i, j] * mu[i]
    x0s = np.zeros((k, n))
    p0s = np.zeros((k, n, n))
    for j in range(k):
        cj = c[j] if c[j] > 0.0 else 1.0
        for i in range(k):
            w = trans[i, j] * mu[i] / cj
            for a in range(n):
                x0s[j, a] += w * xs[i, a]
        for i in range(k):
            w = trans[i, j] * mu[i] / cj
            for a in range(n):
                da = xs[i, a] - x0s[j, a]
                for b in range(a + 1):
                    p0s[j, a, b] += w * (ps[i, a, b] + ps[i, b, a] + 2.0 * da * (xs[i, b] - x0s[j, b])) * 0.5
        for a in range(n):
            for b in range(a):
                p0s[j, b, a] = p0s[j, a, b]
    return x0s, p0s, c


@njit(cache=True)
def imm_combine(xs, ps, mu):
    """The mixture's mean and covariance (the spread of the means included), symmetrised."""
    k, n = xs.shape[0], xs.shape[1]
    x = np.zeros(n)
    for j in range(k):
        for a in range(n):
            x[a] += mu[j] * xs[j, a]
    p = np.zeros((n, n))
    for j in range(k):
        for a in range(n):
            da = xs[j, a] - x[a]
            for b in range(a + 1):
                p[a, b] += mu[j] * (ps[j, a, b] + ps[j, b, a] + 2.0 * da * (xs[j, b] - x[b])) * 0.5
    for a in range(n):
        for b in range(a):
            p[b, a] = p[a, b]
    return x, p


@njit(cache=True)
def cv_matrices(dim, nb, dt, q):
    """``F(dt)`` and ``Q(dt)`` of the constant-velocity model with ``nb`` constant bias states (see
    :func:`.models.cv_transition` and :func:`.models.cv_process_noise`, which these equal to rounding: the
    powers of ``dt`` are ``math.pow``'s here, Python's ``**`` there, which differ by an ulp about once in a
    thousand). The UKF's prediction uses these; the EKF's and the ADS-B tracks' use :func:`cv_predict`."""
    n = 2 * dim + nb
    f = np.eye(n)
    qm = np.zeros((n, n))
    q3 = q * math.pow(dt, 3.0) / 3.0
    q2 = q * math.pow(dt, 2.0) / 2.0
    q1 = q * dt
    for i in range(dim):
        f[i, dim + i] = dt
        qm[i, i] = q3
        qm[i, dim + i] = qm[dim + i, i] = q2
        qm[dim + i, dim + i] = q1
    return f, qm


@njit(cache=True)
def largest_sigma(p, start, dim):
    """Square root of the largest eigenvalue of ``p[start:start+dim, start:start+dim]`` (``dim`` 2 or 3),
    in closed form: the same operations as :func:`.models.largest_sigma`."""
    if dim == 2:
        a, b, d = p[start, start], p[start, start + 1], p[start + 1, start + 1]
        lam = 0.5 * (a + d) + math.hypot(0.5 * (a - d), b)
    else:
        i, j, k = start, start + 1, start + 2
        a00, a11, a22 = p[i, i], p[j, j], p[k, k]
        a01, a02, a12 = p[i, j], p[i, k], p[j, k]
        off = a01 * a01 + a02 * a02 + a12 * a12
        q = (a00 + a11 + a22) / 3.0
        b00, b11, b22 = a00 - q, a11 - q, a22 - q
        p2 = b00 * b00 + b11 * b11 + b22 * b22 + 2.0 * off
        if p2 <= 1e-30 * q * q:
            lam = max(a00, a11, a22)
        else:
            s = math.sqrt(p2 / 6.0)
            det = b00 * (b11 * b22 - a12 * a12) - a01 * (a01 * b22 - a12 * a02) + a02 * (a01 * a12 - b11 * a02)
            r = min(1.0, max(-1.0, det / (2.0 * math.pow(s, 3.0))))
            lam = q + 2.0 * s * math.cos(math.acos(r) / 3.0)
    return math.sqrt(max(lam, 0.0))


@njit(cache=True)
def wrap_pi(a):
    """``a`` wrapped to (-pi, pi]: ``math.remainder(a, 2 pi)`` (exact), with -pi taken to pi.

    ``fmod`` is exact, and so is one subtraction of ``2 pi`` from a remainder past half a turn (Sterbenz: the
    two are within a factor of two); at exactly half a turn either quotient gives pi once -pi is taken to pi.
    """
    w = np.fmod(a, TWO_PI)
    if w > math.pi:
        w -= TWO_PI
    elif w < -math.pi:
        w += TWO_PI
    return math.pi if w <= -math.pi else w


@njit(cache=True)
def radar_h_and_jacobian(x, own_p, own_v, dim, rr, bias_rows):
    """The radar's predicted measurement ``h(x)`` and its Jacobian (see :mod:`.models`): the channels range,
    azimuth[, elevation][, range rate], each bias state added to its channel's row (a range-rate bias row is
    absent when the range rate is not used)."""
    n = x.shape[0]
    m = dim + (1 if rr else 0)
    z = np.zeros(m)
    hj = np.zeros((m, n))
    dx, dy = x[0] - own_p[0], x[1] - own_p[1]
    rh2 = dx * dx + dy * dy
    rh = math.sqrt(rh2)
    if dim == 3:
        dz = x[2] - own_p[2]
        r2 = rh2 + dz * dz
        r = math.sqrt(r2)
        z[0], z[1], z[2] = r, math.atan2(dy, dx), math.atan2(dz, rh)
        c = dz / (r2 * rh)
        hj[0, 0], hj[0, 1], hj[0, 2] = dx / r, dy / r, dz / r
        hj[1, 0], hj[1, 1] = -dy / rh2, dx / rh2
        hj[2, 0], hj[2, 1], hj[2, 2] = -dx * c, -dy * c, rh / r2
        if rr:
            wx, wy, wz = x[3] - own_v[0], x[4] - own_v[1], x[5] - own_v[2]
            rdot = (dx * wx + dy * wy + dz * wz) / r
            z[3] = rdot
            k = rdot / r
            hj[3, 0], hj[3, 1], hj[3, 2] = (wx - k * dx) / r, (wy - k * dy) / r, (wz - k * dz) / r
            hj[3, 3], hj[3, 4], hj[3, 5] = dx / r, dy / r, dz / r
    else:
        z[0], z[1] = rh, math.atan2(dy, dx)
        hj[0, 0], hj[0, 1] = dx / rh, dy / rh
        hj[1, 0], hj[1, 1] = -dy / rh2, dx / rh2
        if rr:
            wx, wy = x[2] - own_v[0], x[3] - own_v[1]
            rdot = (dx * wx + dy * wy) / rh
            z[2] = rdot
            k = rdot / rh
            hj[2, 0], hj[2, 1], hj[2, 2], hj[2, 3] = (wx - k * dx) / rh, (wy - k * dy) / rh, dx / rh, dy / rh
    for j in range(bias_rows.shape[0]):
        row = bias_rows[j]
        if row < m:
            z[row] += x[2 * dim + j]
            hj[row, 2 * dim + j] = 1.0
    return z, hj
