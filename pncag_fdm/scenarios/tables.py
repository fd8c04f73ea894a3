"""A trajectory table's two computations, compiled (numba): integrating rates, and the Hermite cubic.

:func:`integrate_rates` turns piecewise-constant rates of speed, climb and turn into a table of times,
positions and velocities (Simpson's rule on the velocity over each substep; a speed that reaches zero stays
there). :func:`hermite_track` evaluates the cubic Hermite interpolant of such a table (positions and
velocities at the nodes) with straight flight beyond its ends. Both are plain loops over floats, with the
operations in the order SciPy's ``CubicHermiteSpline`` and its derivative evaluate them (coefficients
``(t / h, (s - v0) / h - t, v0, p0)`` with ``s`` the secant slope and ``t = (v0 + v1 - 2 s) / h``, powers of
the offset summed from the constant term up), so a table flies the same, bit for bit, as it did through
SciPy, at a few microseconds instead of a spline's construction (about 0.3 ms) per table.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["hermite_track", "integrate_rates"]


@njit(cache=True)
def _velocity(v, psi, hdot):
    vh = math.sqrt(max(v * v - hdot * hdot, 0.0))
    return vh * math.cos(psi), vh * math.sin(psi), hdot


@njit(cache=True)
def integrate_rates(x, y, z, v, psi, t, speed_rate, vertical_rate, turn_rate, substeps):
    """The table of :meth:`~pncag_fdm.scenarios.intruders.TrajectoryIntruder.from_rates`: ``(times, pos, vel)``.

    Over ``[t[k], t[k+1])`` the speed changes at ``speed_rate[k]`` (it stops at zero), the vertical rate is
    ``vertical_rate[k]`` and the heading turns at ``turn_rate[k]``; each interval is integrated in
    ``substeps`` Simpson steps, each recorded with its velocity. The first row's vertical rate is
    ``vertical_rate[0]``.
    """
    n = t.shape[0]
    m = (n - 1) * substeps
    times = np.empty(m + 1)
    pos = np.empty((m + 1, 3))
    vel = np.empty((m + 1, 3))
    times[0] = t[0]
    pos[0, 0], pos[0, 1], pos[0, 2] = x, y, z
    vx, vy, vz = _velocity(v, psi, vertical_rate[0])
    vel[0, 0], vel[0, 1], vel[0, 2] = vx, vy, vz
    i = 0
    for k in range(n - 1):
        a, hdot, w = speed_rate[k], vertical_rate[k], turn_rate[k]
        h = (t[k + 1] - t[k]) / substeps
        # no speed change and no turn: the three velocities of every substep are this one (v + 0 h a = v and
        # psi + 0 h w = psi), computed once
        steady = a == 0.0 and w == 0.0
        ux, uy, uz = _velocity(v, psi, hdot)
        for j in range(substeps):
            if steady:
                ax, ay, az = mx, my, mz = bx, by, bz = ux, uy, uz
            else:
                ax, ay, az = _velocity(v, psi, hdot)
                mx, my, mz = _velocity(max(v + 0.5 * h * a, 0.0), psi + 0.5 * h * w, hdot)
                v, psi = max(v + h * a, 0.0), psi + h * w
                bx, by, bz = _velocity(v, psi, hdot)
            x += h / 6.0 * (ax + 4.0 * mx + bx)
            y += h / 6.0 * (ay + 4.0 * my + by)
            z += h / 6.0 * (az + 4.0 * mz + bz)
            i += 1
            times[i] = t[k] + (j + 1) * h
            pos[i, 0], pos[i, 1], pos[i, 2] = x, y, z
            vel[i, 0], vel[i, 1], vel[i, 2] = bx, by, bz
    return times, pos, vel


@njit(cache=True)
def _interval(times, tq):
    """The node interval ``k`` with ``times[k] <= tq < times[k + 1]`` (the last one for ``tq`` at the end)."""
    n = times.shape[0]
    if tq >= times[n - 1]:
        return n - 2
    lo, hi = 0, n - 2
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if times[mid] <= tq:
            lo = mid
        else:
            hi = mid - 1
    return lo


@njit(cache=True)
def hermite_track(times, pos, vel, tq):
    """Positions and velocities at the times ``tq`` of the cubic Hermite interpolant of a table.

    Inside the table the cubic of the node interval; before its first time and after its last, straight
    flight at the velocity there (``p(end) + v(end) (t - end)``).
    """
    nq = tq.shape[0]
    out_p = np.empty((nq, 3))
    out_v = np.empty((nq, 3))
    t0, t1 = times[0], times[times.shape[0] - 1]
    for q in range(nq):
        t = tq[q]
        inside = min(max(t, t0), t1)
        k = _interval(times, inside)
        h = times[k + 1] - times[k]
        s = inside - times[k]
        s2 = s * s
        s3 = s2 * s
        for c in range(3):
            v0 = vel[k, c]
            slope = (pos[k + 1, c] - pos[k, c]) / h
            tt = (v0 + vel[k + 1, c] - 2.0 * slope) / h
            c0 = tt / h
            c1 = (slope - v0) / h - tt
            p = pos[k, c] + v0 * s + c1 * s2 + c0 * s3
            d = v0 + (2.0 * c1) * s + (3.0 * c0) * s2
            out_p[q, c] = p + d * (t - inside)
            out_v[q, c] = d
    return out_p, out_v
