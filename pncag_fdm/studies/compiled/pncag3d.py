"""The 3D law's command and conflict test as compiled float functions, for the baseline kernel.

Mirrors of :func:`pncag_fdm.guidance.pncag3d.geometry.geometry_values`, ``in_conflict_3d`` (the ray-cylinder
span), :func:`pncag_fdm.guidance.pncag3d.command.avoidance_command_3d_lean` (the lean evaluation of
``_evaluate_3d``: Table 4's edge, the horizontal tangent, the well-clear gain, Eq. (73), the vertical phases)
and :func:`pncag_fdm.guidance.law.time_to_cpa_s`, operation for operation on plain floats. Edges, bands
and planes are integers here (:data:`UF` ..., :data:`ABOVE` ..., the values of
:class:`pncag_fdm.guidance.types.Plane`). Tested through the kernel against the scalar law
(``tests/studies/test_compiled_baseline.py``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ...guidance.pncag2d import HORIZON_FLOOR
from ...guidance.pncag3d.candidates import MAX_WEIGHT_EXPONENT, WEIGHT_GAIN, WEIGHT_SCALE_M
from .common import hypot, wrap

#: the edges (pncag3d.candidates.Edge)
UF, UR, DF, DR = 0, 1, 2, 3
#: the bands (pncag3d.candidates.Band)
ABOVE, MIDDLE, BELOW = 0, 1, 2
#: the planes (guidance.types.Plane)
HORIZONTAL, VERTICAL = 1, 2
#: the vertical phases (pncag3d.command.VerticalPhase)
REACH, BLIND, EDGE, HOLD, CLEAR = 0, 1, 2, 3, 4
_BIG = 1e300
_NO_EDGE = -1


@njit(cache=True, inline="always")
def time_to_cpa_3d(rx, ry, rz, ux, uy, uz):
    """guidance.law.time_to_cpa_s with ``vertical``: ``r`` intruder minus ownship, ``u`` ownship minus intruder."""
    u2 = ux * ux + uy * uy + uz * uz
    closing = rx * ux + ry * uy + rz * uz
    if u2 == 0.0 or closing <= 0.0:
        return np.inf
    return closing / u2


@njit(cache=True, inline="always")
def in_cylinder_conflict(rx, ry, rz, ux, uy, uz, radius, half_height):
    """geometry.in_conflict_3d (``_cylinder_span`` is not None)."""
    dx, dy = -rx, -ry
    a = ux * ux + uy * uy
    c = dx * dx + dy * dy - radius * radius
    if a == 0.0:
        if not c < 0.0:
            return False
        h0, h1 = -np.inf, np.inf
    else:
        b = dx * ux + dy * uy
        disc = b * b - a * c
        if disc <= 0.0:
            return False
        sq = math.sqrt(disc)
        q = -(b + math.copysign(sq, b))
        t1 = q / a
        t2 = c / q if q != 0.0 else -t1
        h0, h1 = (t1, t2) if t1 < t2 else (t2, t1)
    d = -rz
    if uz == 0.0:
        if not abs(d) < half_height:
            return False
        v0, v1 = -np.inf, np.inf
    else:
        t1, t2 = (-half_height - d) / uz, (half_height - d) / uz
        v0, v1 = (t1, t2) if t1 < t2 else (t2, t1)
    lo, hi = max(h0, v0), min(h1, v1)
    return lo < hi and hi > 0.0


@njit(cache=True, inline="always")
def _ray_circle(rx, ry, ex, ey, radius):
    dx, dy = -rx, -ry
    b = dx * ex + dy * ey
    c = -dx * ey + dy * ex
    s2 = radius * radius - c * c
    return b, c, (math.sqrt(s2) if s2 > 0.0 else 0.0), not s2 > 0.0


@njit(cache=True, inline="always")
def _edge_rate(edge, swept, z, z_t, half, b, sweep, c, s_ray, missed, vxy, psidot, dzdot):
    """The ``rate(e, swept)`` of ``_evaluate_3d`` (candidates.edge_values' theta_v_dot)."""
    dz = z_t + (half if (edge == UF or edge == UR) else -half) - z
    front = edge == UF or edge == DF
    sigma = -1.0 if front else 1.0
    bb = b + sweep if front and swept and sweep > 0.0 else b
    rbar = -bb + sigma * s_ray
    if missed or s_ray == 0.0:
        rbar_dot = -vxy - c * psidot
    else:
        rbar_dot = -vxy - sigma * c * rbar * psidot / s_ray
    den = rbar * rbar + dz * dz
    if not den > 0.0:
        return 0.0
    return (dzdot * rbar - dz * rbar_dot) / den


@njit(cache=True, inline="always")
def _weight(margin):
    return 1.0 + WEIGHT_GAIN * math.exp(min(-margin / WEIGHT_SCALE_M, MAX_WEIGHT_EXPONENT))


@njit(cache=True)
def command_3d(
    px, py, pz, vx, vy, vz, qx, qy, qz, wx, wy, wz, radius, half, horizon, n, tie, latch, plane, vertical_direction,
    side, alt_min, alt_max, blind_time, hold_time,
):  # fmt: skip
    """``avoidance_command_3d_lean`` on truth (no relative acceleration): ``(a_h, a_v, plane, side, sigma)``;
    ``plane`` is the kept plane (0 none), as the law passes it."""
    # geometry_values
    rx, ry = qx - px, qy - py
    ux, uy, uz = vx - wx, vy - wy, vz - wz
    rxy = hypot(rx, ry)
    vxy = hypot(ux, uy)
    phi = math.atan2(ry, rx)
    if vxy * vxy > 0.0:
        psi = math.atan2(uy, ux)
        delta = math.atan2(rx * uy - ry * ux, rx * ux + ry * uy)
    else:
        psi, delta = phi, 0.0
    if rxy * rxy > 0.0:
        rdot = -(rx * ux + ry * uy) / rxy
        phidot = -(rx * uy - ry * ux) / (rxy * rxy)
    else:
        rdot, phidot = -vxy, 0.0
    speed = math.sqrt(vxy * vxy + uz * uz)
    # vertical_frame (relative acceleration zero)
    if vxy * vxy > 0.0:
        ex, ey = ux / vxy, uy / vxy
        psidot = (ux * 0.0 - uy * 0.0) / (vxy * vxy)
        b, c, s_ray, missed = _ray_circle(rx, ry, ex, ey, radius)
    else:
        psidot = 0.0
        ex, ey = math.cos(psi), math.sin(psi)
        if vxy > 0.0:
            b, c, s_ray, missed = _ray_circle(rx, ry, ux / vxy, uy / vxy, radius)
        else:
            b, c, s_ray, missed = _ray_circle(rx, ry, ex, ey, radius)
    dzdot = -uz
    z, z_t = pz, qz
    if z > z_t + half:
        band = ABOVE
    elif z < z_t - half:
        band = BELOW
    else:
        band = MIDDLE
    inside = rxy < radius
    sweep = horizon * vxy
    # choose_edge_by_rate
    if inside:
        if band == ABOVE:
            up = True
        elif band == BELOW:
            up = False
        else:
            up = vertical_direction > 0 if vertical_direction != 0 else z >= z_t
        edge = UR if up else DR
    else:
        if band == ABOVE:
            first, second = UR, DF
        elif band == BELOW:
            first, second = UF, DR
        else:
            first, second = UF, DF
        if vertical_direction != 0:
            edge = first if (vertical_direction > 0) == (first == UF or first == UR) else second
        else:
            a1 = abs(_edge_rate(first, True, z, z_t, half, b, sweep, c, s_ray, missed, vxy, psidot, dzdot))
            a2 = abs(_edge_rate(second, True, z, z_t, half, b, sweep, c, s_ray, missed, vxy, psidot, dzdot))
            edge = second if a2 < a1 else first
    tvd = _edge_rate(edge, True, z, z_t, half, b, sweep, c, s_ray, missed, vxy, psidot, dzdot)
    upper = edge == UF or edge == UR
    s = side if side != 0 else (1 if delta > tie else -1)
    # horizontal_rate_values
    excess = rxy * rxy - radius * radius
    has_h = excess > 0.0
    thd = 0.0
    if has_h:
        tan_g = radius / math.sqrt(excess)
        gamma_dot = -(rdot / rxy) * tan_g
        thd = phidot + s * gamma_dot
    gain_h = 1.0
    if horizon > 0.0 and has_h:  # well_clear_gain_values
        if vxy != 0.0:
            t_go = math.sqrt(rxy * rxy - radius * radius) / vxy
            gain_h = t_go / max(t_go - horizon, HORIZON_FLOOR * horizon)
    escape = (not has_h) and band == MIDDLE and latch and plane == HORIZONTAL
    forced = (not has_h) and not escape
    latched = (not forced) and latch and (plane == HORIZONTAL or plane == VERTICAL)
    eta = 1.0
    if not (forced or latched) or not math.isfinite(z_t):
        if vxy <= 0.0:
            alt_est = z_t
        else:  # altitude_estimate_values
            t_front = max(-b - s_ray, 0.0) / vxy
            est = z_t + wz * t_front
            alt_est = max(-_BIG, min(_BIG, est)) if not math.isnan(est) else z_t
        eta_u = _weight(alt_max - alt_est - half)
        eta_d = _weight(alt_est - alt_min - half)
        eta = eta_u if upper else eta_d
    if forced:
        chosen = VERTICAL
    elif latched:
        chosen = plane
    else:  # select_plane
        chosen = VERTICAL if abs(thd * gain_h) > eta * abs(tvd) else HORIZONTAL
    sigma = 1 if upper else -1
    h = sigma * (z - (z_t + sigma * half))
    hdot = -sigma * dzdot
    a_v_vertical = 0.0
    if chosen == VERTICAL:
        blind = blind_time * vxy
        swept = False
        if sweep > 0.0 and not inside and not missed and h < 0.0 and -b - s_ray - sweep > blind:
            phase, pn_edge, swept = REACH, (UF if upper else DF), True
        elif inside:  # _vertical_phase
            phase, pn_edge = HOLD, _NO_EDGE
        elif missed or -b - s_ray <= 0.0:
            phase, pn_edge = CLEAR, _NO_EDGE
        elif h < 0.0:
            if -b - s_ray <= blind:
                phase, pn_edge = BLIND, _NO_EDGE
            else:
                phase, pn_edge = REACH, (UF if upper else DF)
        elif hdot < 0.0:
            phase, pn_edge = EDGE, (UR if upper else DR)
        else:
            phase, pn_edge = HOLD, _NO_EDGE
        pn = 0.0
        if pn_edge != _NO_EDGE:
            if pn_edge == edge and (swept or sweep == 0.0):
                pn = n * speed * tvd
            else:
                pn = (
                    n * speed * _edge_rate(pn_edge, swept, z, z_t, half, b, sweep, c, s_ray, missed, vxy, psidot, dzdot)
                )
        cos_el = vxy / speed if speed > 0.0 else 0.0
        # vertical_command
        if phase == CLEAR or phase == BLIND:
            a_v_vertical = 0.0
        elif phase == REACH:
            a_v_vertical = pn
        else:
            cg = cos_el if cos_el > 1e-6 else 1e-6
            barrier = -2.0 * (hdot + h / hold_time) / hold_time
            done = False
            if phase == EDGE:
                nominal = sigma * pn * cg
                if nominal >= barrier:
                    a_v_vertical = pn
                    done = True
            else:
                nominal = -hdot / hold_time
            if not done:
                a_v_vertical = sigma * max(nominal, barrier) / cg
    if escape:  # escape_accel
        err = wrap(phi + math.pi - psi)
        if abs(abs(err) - math.pi) < 1e-9:
            err = s * math.pi
        a_h, a_v = n * vxy * vxy * err / radius, 0.0
    elif chosen == HORIZONTAL:
        a_h, a_v = n * vxy * thd * gain_h, 0.0
    else:
        a_h, a_v = 0.0, a_v_vertical
    return a_h, a_v, chosen, s, sigma
