r"""Motion and measurement models of the tracker.

State layout
------------
``x = [p (d), v (d), b (nb)]``: ENU position (m) and velocity (m/s) for ``d = 2`` (east,
north) or ``d = 3`` (east, north, up), followed by the radar bias states (one per biased
measurement channel, in the channel's unit) when bias states are used.

Motion model: nearly constant velocity (white-noise acceleration of spectral density ``q``
per axis, m^2/s^3), biases constant:

.. math::

    F = \begin{bmatrix} I & \Delta t I \\ 0 & I \end{bmatrix},\quad
    Q = q \begin{bmatrix} \Delta t^3/3\, I & \Delta t^2/2\, I \\ \Delta t^2/2\, I & \Delta t\, I
    \end{bmatrix}.

Radar measurement model (same definition as :mod:`pncag_fdm.sensors.radar`), from the ownship
position ``p_o`` and velocity ``v_o`` *at the scan time*, ``d = p - p_o``, ``w = v - v_o``:
``r = |d|``, ``az = atan2(d_y, d_x)``, ``el = atan2(d_z, |d_xy|)``, ``r_dot = d.w / r``; the
channels used are ``(r, az, el[, r_dot])`` in 3D and ``(r, az[, r_dot])`` in 2D (the 2D tracker
assumes coplanar aircraft, so the measured slant range is taken as horizontal). A bias state
adds to its channel. The azimuth innovation is wrapped to (-pi, pi].
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from pncag_fdm.sensors.geometry import polar_to_enu_jacobian
from pncag_fdm.tracking.kernels import radar_h_and_jacobian as _compiled_h_and_jacobian

__all__ = [
    "largest_sigma",
    "cv_transition",
    "cv_process_noise",
    "radar_channels",
    "radar_h",
    "radar_jacobian",
    "radar_h_and_jacobian",
    "radar_residual",
    "radar_mean",
    "converted_position",
]

AZ = 1  #: row of the azimuth in every radar measurement vector


@lru_cache(maxsize=64)
def _cv_blocks(dim: int, nb: int, dt: float, q: float) -> tuple[np.ndarray, np.ndarray]:
    n = 2 * dim + nb
    f = np.eye(n)
    f[:dim, dim : 2 * dim] = dt * np.eye(dim)
    qm = np.zeros((n, n))
    i = np.eye(dim)
    qm[:dim, :dim] = q * dt**3 / 3.0 * i
    qm[:dim, dim : 2 * dim] = qm[dim : 2 * dim, :dim] = q * dt**2 / 2.0 * i
    qm[dim : 2 * dim, dim : 2 * dim] = q * dt * i
    f.setflags(write=False)
    qm.setflags(write=False)
    return f, qm


def cv_transition(dim: int, dt: float, nb: int = 0) -> np.ndarray:
    """State transition ``F(dt)`` of the CV model with ``nb`` constant bias states (read-only)."""
    return _cv_blocks(dim, nb, float(dt), 1.0)[0]


def cv_process_noise(dim: int, dt: float, q: float, nb: int = 0) -> np.ndarray:
    """Discrete white-noise-acceleration process noise ``Q(dt)`` (read-only), zero on bias states."""
    return _cv_blocks(dim, nb, float(dt), float(q))[1]


def largest_sigma(p: np.ndarray, start: int, dim: int) -> float:
    """Square root of the largest eigenvalue of the symmetric block ``p[start:start+dim, start:start+dim]``.

    Closed form for ``dim`` 2 (quadratic) and 3 (trigonometric solution of the characteristic cubic),
    in Python floats: the tracker asks this of every track on every scan, where ``numpy.linalg.eigvalsh``
    costs several times more than the arithmetic. Other sizes fall back to ``eigvalsh``.
    """
    if dim == 2:
        a, b, d = float(p[start, start]), float(p[start, start + 1]), float(p[start + 1, start + 1])
        lam = 0.5 * (a + d) + math.hypot(0.5 * (a - d), b)
    elif dim == 3:
        i, j, k = start, start + 1, start + 2
        a00, a11, a22 = float(p[i, i]), float(p[j, j]), float(p[k, k])
        a01, a02, a12 = float(p[i, j]), float(p[i, k]), float(p[j, k])
        off = a01 * a01 + a02 * a02 + a12 * a12
        q = (a00 + a11 + a22) / 3.0
        b00, b11, b22 = a00 - q, a11 - q, a22 - q
        p2 = b00 * b00 + b11 * b11 + b22 * b22 + 2.0 * off
        if p2 <= 1e-30 * q * q:  # a multiple of the identity (to rounding)
            lam = max(a00, a11, a22)
        else:
            s = math.sqrt(p2 / 6.0)
            det = b00 * (b11 * b22 - a12 * a12) - a01 * (a01 * b22 - a12 * a02) + a02 * (a01 * a12 - b11 * a02)
            r = min(1.0, max(-1.0, det / (2.0 * s**3)))
            lam = q + 2.0 * s * math.cos(math.acos(r) / 3.0)
    else:
        block = np.asarray(p, float)[start : start + dim, start : start + dim]
        lam = float(np.linalg.eigvalsh(block)[-1])
    return math.sqrt(max(lam, 0.0))


def radar_channels(dim: int, with_range_rate: bool) -> tuple[int, ...]:
    """Indices into a scan's ``(range, azimuth, elevation, range_rate)`` channels used by a track."""
    base = (0, 1, 2) if dim == 3 else (0, 1)
    return base + ((3,) if with_range_rate else ())


def _floats(a):
    """Python floats of a vector (element access on them is several times faster than on numpy)."""
    return a.tolist() if isinstance(a, np.ndarray) else a


def radar_h(x, own_p, own_v, dim: int, rr: bool, bias_rows=()) -> np.ndarray:
    """Predicted radar measurement ``h(x)`` for the channels of :func:`radar_channels`."""
    x, own_p, own_v = _floats(x), _floats(own_p), _floats(own_v)
    dx, dy = x[0] - own_p[0], x[1] - own_p[1]
    rh2 = dx * dx + dy * dy
    if dim == 3:
        dz = x[2] - own_p[2]
        r = math.sqrt(rh2 + dz * dz)
        z = [r, math.atan2(dy, dx), math.atan2(dz, math.sqrt(rh2))]
        if rr:
            z.append((dx * (x[3] - own_v[0]) + dy * (x[4] - own_v[1]) + dz * (x[5] - own_v[2])) / r)
    else:
        r = math.sqrt(rh2)
        z = [r, math.atan2(dy, dx)]
        if rr:
            z.append((dx * (x[2] - own_v[0]) + dy * (x[3] - own_v[1])) / r)
    out = np.array(z)
    for j, row in enumerate(bias_rows):
        if row < out.size:  # a range-rate bias row is absent when the range rate is not used
            out[row] += x[2 * dim + j]
    return out


def radar_jacobian(x, own_p, own_v, dim: int, rr: bool, bias_rows=()) -> np.ndarray:
    """Jacobian ``dh/dx`` of :func:`radar_h` (m x n), from :func:`radar_h_and_jacobian`."""
    return radar_h_and_jacobian(x, own_p, own_v, dim, rr, bias_rows)[1]


def radar_h_and_jacobian(x, own_p, own_v, dim: int, rr: bool, bias_rows=()) -> tuple[np.ndarray, np.ndarray]:
    """:func:`radar_h` and :func:`radar_jacobian` at one state, computed together (the EKF's hot path).

    The compiled :func:`pncag_fdm.tracking.kernels.radar_h_and_jacobian`, which the compiled information
    source calls too: the same values as the two functions.
    """
    return _compiled_h_and_jacobian(
        np.asarray(x, dtype=float), np.asarray(own_p, dtype=float), np.asarray(own_v, dtype=float), int(dim),
        bool(rr), np.asarray(bias_rows, dtype=np.int64).reshape(-1),
    )  # fmt: skip


def radar_residual(a, b) -> np.ndarray:
    """Measurement residual ``a - b`` with the azimuth wrapped to (-pi, pi]."""
    y = np.subtract(a, b)
    w = math.remainder(float(y[AZ]), 2.0 * math.pi)
    y[AZ] = math.pi if w <= -math.pi else w
    return y


def radar_mean(sigmas, weights) -> np.ndarray:
    """UKF ``z_mean_fn``: weighted mean with a circular mean for the azimuth."""
    sigmas = np.asarray(sigmas)
    z = np.dot(weights, sigmas)
    s = float(np.dot(weights, np.sin(sigmas[:, AZ])))
    c = float(np.dot(weights, np.cos(sigmas[:, AZ])))
    z[AZ] = math.atan2(s, c)
    return z


def converted_position(z_pos, own_p, dim: int) -> tuple[np.ndarray, np.ndarray]:
    """Cartesian position of a radar (range, azimuth[, elevation]) and its Jacobian.

    Returns
    -------
    (p, J)
        ENU position (``dim`` components, m) and ``dp/dz`` (``dim x dim``).
    """
    if dim == 3:
        r, az, el = z_pos
        ce = math.cos(el)
        rel = np.array([r * ce * math.cos(az), r * ce * math.sin(az), r * math.sin(el)])
        return np.asarray(own_p[:3], float) + rel, polar_to_enu_jacobian(r, az, el)
    r, az = z_pos
    ca, sa = math.cos(az), math.sin(az)
    return np.asarray(own_p[:2], float) + np.array([r * ca, r * sa]), np.array([[ca, -r * sa], [sa, r * ca]])
