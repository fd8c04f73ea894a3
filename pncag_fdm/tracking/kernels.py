"""The radar tracker's numerical steps as compiled functions (numba), one definition for both paths.

The scalar tracker (:mod:`.tracker`) calls these with its arrays, and the compiled information source
(:mod:`pncag_fdm.studies.compiled.tracked`) calls the same functions from its kernel, so a track is the
same floats whichever path computed it. Each step is written with NumPy's operations in NumPy's order
(matrix products go to the same BLAS; an inverse is ``solve(S, I)``, which is what ``numpy.linalg.inv``
computes).

* :func:`ekf_update`: the EKF's Joseph-form update (filterpy's ``ExtendedKalmanFilter.update`` with the
  residual given): ``K = P H' S^-1``, ``x + K y``, ``(I - K H) P (I - K H)' + K R K'``.
* :func:`cv_matrices`: the constant-velocity transition and process noise with bias states.
* :func:`radar_h_and_jacobian`: the radar's predicted measurement and its Jacobian.
* :func:`largest_sigma`: the square root of a 2x2 or 3x3 symmetric block's largest eigenvalue.
* :func:`wrap_pi`: an angle wrapped to (-pi, pi] exactly.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["cv_matrices", "ekf_update", "inverse", "largest_sigma", "radar_h_and_jacobian", "wrap_pi"]

TWO_PI = 2.0 * math.pi


@njit(cache=True)
def inverse(s):
    """``numpy.linalg.inv(s)``, to the bit: LAPACK's solve of ``s X = I``."""
    return np.linalg.solve(s, np.eye(s.shape[0]))


@njit(cache=True)
def ekf_update(x, p, y, hj, r):
    """The EKF update of ``(x, P)`` with the residual ``y`` (measured minus predicted, wrapped), the Jacobian
    ``H`` and the noise ``R``: returns ``(x, P, S, S^-1)`` (Joseph form)."""
    pht = p @ np.ascontiguousarray(hj.T)
    s = hj @ pht + r
    si = inverse(s)
    k = pht @ si
    x_new = x + k @ y
    i_kh = np.eye(x.shape[0]) - k @ hj
    p_new = (i_kh @ p) @ np.ascontiguousarray(i_kh.T) + (k @ r) @ np.ascontiguousarray(k.T)
    return x_new, p_new, s, si


@njit(cache=True)
def cv_matrices(dim, nb, dt, q):
    """``F(dt)`` and ``Q(dt)`` of the constant-velocity model with ``nb`` constant bias states (see
    :func:`.models.cv_transition` and :func:`.models.cv_process_noise`, which these equal to rounding: the
    powers of ``dt`` are ``math.pow``'s here, Python's ``**`` there, which differ by an ulp about once in a
    thousand). The tracker's radar and ADS-B tracks both use these, as the compiled source does."""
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
