"""The 2D law on tracks, compiled: :meth:`pncag_fdm.guidance.law.PNCAG.step` (2D) over the slots of a tracked
information source, with :mod:`pncag_fdm.guidance.uncertainty`'s treatment of a track.

What the 2D kernel (:mod:`.pncag2d`) calls at each guidance update of a flight on tracks, with the estimates
the compiled radar source (:mod:`.tracked`) wrote by slot: the threat's coasting, the release with
hysteresis, the latched region that only shrinks, the pending conflicts and their persistence, maturity and
track-quality gates, the threat ranking and its pre-emption, the side from the signed miss, Eq. (1) with the
well-clear gain or the escape inside the circle, the one-sided rule and the bound of an avoidance on a
track. Each function mirrors the scalar one it names, operation for operation on floats (the tests fly
both and demand the same rows).

A slot's estimate is a row of :func:`.tracked.source_step`'s ``seen``: present, position (3), velocity (3),
covariance (36, row-major, ``[x, y, z, vx, vy, vz]``), updates, age.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ...guidance.pncag2d import HORIZON_FLOOR
from ...guidance.uncertainty import UncertaintyParams
from .common import hypot, slots, wrap

#: the law's parameters on tracks, by name (the 2D kernel's ``PARAMS`` carries the rest)
UPARAMS = (
    "aware", "position_z_score", "velocity_z_score_min", "velocity_z_score_max", "velocity_z_distance_m",
    "inflation_horizon_s", "max_inflation_m", "persistence_s", "maturity_updates", "urgent_time_s", "release_s",
    "one_sided", "max_accel_mps2", "threat_coast_s", "preempt_ratio",
)  # fmt: skip
_U = slots(UPARAMS)

#: the law's memory between updates (:class:`~pncag_fdm.guidance.law.GuidanceMemory`), by slot: the threat
#: (-1: none), its side, the latched radius (NaN: the params'), the time it has been past since (NaN: not
#: past), whether and when it was last seen and its estimate then (45), then the time each slot's pending
#: conflict began (NaN: none)
M_THREAT, M_SIDE, M_RADIUS, M_PAST, M_HAS_LAST, M_LAST_T, M_LAST = range(7)
M_PENDING = M_LAST + 45
ROW = 45


def uncertainty_params(g) -> np.ndarray:
    """The vector :data:`UPARAMS` of a scenario's guidance parameters."""
    u: UncertaintyParams = g.uncertainty
    values = {
        "aware": 1.0 if u.aware else 0.0, "one_sided": 1.0 if u.one_sided else 0.0,
        "maturity_updates": float(u.maturity_updates), "threat_coast_s": g.threat_coast_s,
        "preempt_ratio": g.preempt_ratio,
    }  # fmt: skip
    return np.array([values[n] if n in values else float(getattr(u, n)) for n in UPARAMS])


def memory(max_slots: int) -> np.ndarray:
    """The memory at the start of an encounter (``GuidanceMemory()``)."""
    mem = np.full(M_PENDING + max_slots, np.nan)
    mem[M_THREAT], mem[M_SIDE], mem[M_HAS_LAST] = -1.0, 0.0, 0.0
    return mem


# ------------------------------------------------------------------------------ guidance.uncertainty
@njit(cache=True, inline="always")
def pymax(a, b):
    """Python's ``max(a, b)`` of two floats (the first unless the second is larger)."""
    return b if b > a else a


@njit(cache=True, inline="always")
def pymin(a, b):
    """Python's ``min(a, b)`` of two floats (the first unless the second is smaller)."""
    return b if b < a else a


@njit(cache=True)
def lever_arm_s(up, rx, ry, ux, uy):
    """:func:`~pncag_fdm.guidance.uncertainty.lever_arm_s`."""
    u2 = ux * ux + uy * uy
    t = (rx * ux + ry * uy) / u2 if u2 > 0.0 else 0.0
    return pymin(pymax(t, 0.0), up[_U.inflation_horizon_s])


@njit(cache=True)
def miss_sigmas(up, e, rx, ry, ux, uy):
    """:func:`~pncag_fdm.guidance.uncertainty.miss_sigmas` of the estimate row ``e`` (``r``: its relative
    position, ``u``: the ownship's velocity less its own)."""
    un = hypot(ux, uy)
    if un == 0.0:
        return math.sqrt(pymax(e[7], e[7 + 7])), 0.0
    nx, ny = -uy / un, ux / un
    t = lever_arm_s(up, rx, ry, ux, uy)
    # ThreatEstimate.horizontal_miss_variance
    pp = nx * nx * e[7] + 2.0 * nx * ny * e[7 + 1] + ny * ny * e[7 + 7]
    vv = nx * nx * e[7 + 21] + 2.0 * nx * ny * e[7 + 22] + ny * ny * e[7 + 28]
    return math.sqrt(pymax(pp, 0.0)), math.sqrt(pymax(vv, 0.0) * t * t)


@njit(cache=True)
def velocity_z_score(up, range_m):
    """:func:`~pncag_fdm.guidance.uncertainty.velocity_z_score`."""
    f = pymin(pymax(range_m / up[_U.velocity_z_distance_m], 0.0), 1.0)
    lo = up[_U.velocity_z_score_min]
    return lo + f * (up[_U.velocity_z_score_max] - lo)


@njit(cache=True)
def radius_growth_m(up, e, rx, ry, ux, uy):
    """:func:`~pncag_fdm.guidance.uncertainty.radius_growth_m` of a tracked estimate."""
    s_p, s_v = miss_sigmas(up, e, rx, ry, ux, uy)
    return up[_U.position_z_score] * s_p + velocity_z_score(up, hypot(rx, ry)) * s_v


@njit(cache=True)
def gates_pass(up, updates, conflict_for_s, t_cpa_s, growth_m):
    """:func:`~pncag_fdm.guidance.uncertainty.gates_pass`."""
    if t_cpa_s <= up[_U.urgent_time_s]:
        return True
    return (
        updates >= up[_U.maturity_updates]
        and conflict_for_s >= up[_U.persistence_s] - 1e-9
        and growth_m <= up[_U.max_inflation_m]
    )


@njit(cache=True)
def side_from_miss(up, e, rx, ry, ux, uy, relative_bearing_rad, range_m):
    """:func:`~pncag_fdm.guidance.uncertainty.side_from_miss`."""
    s_p, s_v = miss_sigmas(up, e, rx, ry, ux, uy)
    m = range_m * math.sin(relative_bearing_rad)
    if abs(m) <= up[_U.position_z_score] * hypot(s_p, s_v) or m == 0.0:
        return -1
    return 1 if m > 0.0 else -1


# -------------------------------------------------------------------------------------- the law's step
@njit(cache=True)
def time_to_cpa_2d(rx, ry, ux, uy):
    """:func:`~pncag_fdm.guidance.law.time_to_cpa_s`, horizontal (``r``: the intruder less the ownship,
    ``u``: the ownship's velocity less the intruder's)."""
    rz = uz = 0.0
    u2 = ux * ux + uy * uy + uz * uz
    closing = rx * ux + ry * uy + rz * uz
    if u2 == 0.0 or closing <= 0.0:
        return np.inf
    return closing / u2


@njit(cache=True)
def coasted(mem, t, out):
    """:func:`~pncag_fdm.guidance.types.coasted` of the last-seen estimate in ``mem``, written into ``out``."""
    last = mem[M_LAST : M_LAST + ROW]
    dt = t - mem[M_LAST_T]
    out[0] = 1.0
    for a in range(3):
        out[1 + a] = last[1 + a] + last[4 + a] * dt
        out[4 + a] = last[4 + a]
    fp = np.empty((6, 6))  # constant_velocity_covariance: (F P) F'
    for a in range(6):
        for b in range(6):
            fp[a, b] = last[7 + 6 * a + b] + dt * last[7 + 6 * (a + 3) + b] if a < 3 else last[7 + 6 * a + b]
    for a in range(6):
        for b in range(6):
            out[7 + 6 * a + b] = fp[a, b] + dt * fp[a, b + 3] if b < 3 else fp[a, b]
    out[43] = last[43]
    out[44] = last[44] + dt


@njit(cache=True)
def _region(up, rp, aware, e, rx, ry, ux, uy):
    """``PNCAG._region`` (2D): the radius of ``e`` (NaN untracked) and its uncapped growth."""
    if not aware:
        return np.nan, 0.0
    growth = radius_growth_m(up, e, rx, ry, ux, uy)
    return rp + pymin(growth, up[_U.max_inflation_m]), growth


@njit(cache=True)
def step_2d(up, mem, seen, nslot, coast, t, x, y, vx, vy, vz, nav_n, rp, tie, lookahead, horizon, amax):
    """:meth:`~pncag_fdm.guidance.law.PNCAG.step` (2D) at time ``t`` on the estimates ``seen[:nslot]`` (rows,
    ``seen[i, 0] == 0``: no track in slot ``i``), the ownship at ``(x, y)`` with velocity ``v``; ``mem`` is
    updated in place, ``coast`` is scratch for a coasted threat's estimate. Returns the mode (0 navigation,
    1 avoidance), the avoidance's ``a_h`` (navigation's is the kernel's), the reference velocity of an
    avoidance and the bound on the command."""
    aware = up[_U.aware] > 0.0
    threat0 = int(mem[M_THREAT])
    ci = -1  # the slot whose entry is the coasted threat's
    if threat0 >= 0:
        if threat0 < nslot and seen[threat0, 0] != 0.0:
            mem[M_LAST : M_LAST + ROW] = seen[threat0]
            mem[M_LAST_T] = t
            mem[M_HAS_LAST] = 1.0
        elif mem[M_HAS_LAST] > 0.0 and t - mem[M_LAST_T] <= up[_U.threat_coast_s]:
            coasted(mem, t, coast)
            ci = threat0
    n = nslot if nslot > ci + 1 else ci + 1
    # ---- PNCAG._step
    threat = threat0
    side = int(mem[M_SIDE])
    radius, past = mem[M_RADIUS], mem[M_PAST]
    if threat >= 0:
        present = threat == ci or (threat < nslot and seen[threat, 0] != 0.0)
        e = coast if threat == ci else seen[threat]
        rx, ry = e[1] - x, e[2] - y
        rng = hypot(rx, ry)
        if not present or rng == 0.0:  # no entry, or no line of sight (geometry_2d refuses it)
            threat = -1
        else:
            vrx, vry = vx - e[4], vy - e[5]
            rdot = -(rx * vrx + ry * vry) / rng
            r_past = rp if math.isnan(radius) else radius
            if rdot >= 0.0 and rng >= r_past:  # _is_past
                if aware:  # release with hysteresis
                    past = t if math.isnan(past) else past
                    if t - past >= up[_U.release_s] - 1e-9:
                        threat = -1
                else:
                    threat = -1
            else:
                past = np.nan
        if threat == -1:
            side, radius, past = 0, np.nan, np.nan
        elif not math.isnan(radius):  # the latched region may shrink as the track improves, never grow
            now, _ = _region(up, rp, aware, e, rx, ry, vx - e[4], vy - e[5])
            radius = pymin(radius, now)
    best, best_t, best_r = -1, np.inf, np.nan
    for i in range(n):
        if i == threat:
            mem[M_PENDING + i] = np.nan
            continue
        if not (i == ci or (i < nslot and seen[i, 0] != 0.0)):
            mem[M_PENDING + i] = np.nan
            continue
        e = coast if i == ci else seen[i]
        rx, ry = e[1] - x, e[2] - y
        vrx, vry = vx - e[4], vy - e[5]
        rng = hypot(rx, ry)
        if rng == 0.0:  # no line of sight: geometry_2d refuses it
            mem[M_PENDING + i] = np.nan
            continue
        r_i, growth = _region(up, rp, aware, e, rx, ry, vrx, vry)
        r_c = rp if math.isnan(r_i) else r_i
        # in_obstacle_cone and the look-ahead
        rdot = -(rx * vrx + ry * vry) / rng
        hit = False
        if rdot < 0.0:
            if rng <= r_c:
                hit = True
            else:
                hit = abs(wrap(math.atan2(vry, vrx) - math.atan2(ry, rx))) < math.asin(r_c / rng)
        tc = time_to_cpa_2d(rx, ry, vrx, vry)
        if not (hit and tc <= lookahead):
            mem[M_PENDING + i] = np.nan
            continue
        if aware:  # a tracked conflict: taken once confirmed
            since = mem[M_PENDING + i]
            since = t if math.isnan(since) else since
            if not gates_pass(up, e[43], t - since, tc, growth):
                mem[M_PENDING + i] = since
                continue
        mem[M_PENDING + i] = np.nan
        if tc < best_t:
            best, best_t, best_r = i, tc, r_i
    for i in range(n, mem.shape[0] - M_PENDING):
        mem[M_PENDING + i] = np.nan
    if best >= 0:
        take = threat == -1
        if not take:
            e = coast if threat == ci else seen[threat]
            take = best_t < up[_U.preempt_ratio] * time_to_cpa_2d(e[1] - x, e[2] - y, vx - e[4], vy - e[5])
        if take:
            threat, side, past, radius = best, 0, np.nan, best_r
    if threat == -1:  # navigation: GuidanceMemory(pending=...)
        mem[M_THREAT], mem[M_SIDE], mem[M_RADIUS], mem[M_PAST], mem[M_HAS_LAST] = -1.0, 0.0, np.nan, np.nan, 0.0
        return 0, 0.0, vx, vy, vz, amax
    e = coast if threat == ci else seen[threat]
    ux, uy, uz = vx - e[4], vy - e[5], vz - e[6]
    a_h = 0.0
    if math.isnan(past):  # past, held for the release: no avoidance command (straight flight)
        rx, ry = e[1] - x, e[2] - y
        vrx, vry = ux, uy
        rng = hypot(rx, ry)
        rdot = -(rx * vrx + ry * vry) / rng
        phi = math.atan2(ry, rx)
        psi_rel = math.atan2(vry, vrx)
        vrel = hypot(vrx, vry)
        rb = wrap(psi_rel - phi)
        r = rp if math.isnan(radius) else radius
        if side == 0:
            if aware:
                side = side_from_miss(up, e, rx, ry, vrx, vry, rb, rng)
            elif abs(rb) <= tie:  # choose_side
                side = -1
            else:
                side = 1 if rb > 0.0 else -1
        if rng > r:  # avoidance_accel: Eq. (1), the well-clear gain
            lx_u, ly_u = rx / rng, ry / rng
            los = (lx_u * -vry - ly_u * -vrx) / rng
            tan_lam = r / math.sqrt(rng * rng - r * r)
            lam_dot = -(rdot / rng) * tan_lam
            a_h = nav_n * vrel * (los + side * lam_dot)
            if horizon > 0.0 and vrel != 0.0:
                t_go = math.sqrt(rng * rng - r * r) / vrel
                a_h *= t_go / pymax(t_go - horizon, HORIZON_FLOOR * horizon)
        else:  # escape_accel
            err = wrap(phi + math.pi - psi_rel)
            if abs(abs(err) - math.pi) < 1e-9:
                err = side * math.pi
            a_h = nav_n * vrel * vrel * err / r
        if aware and up[_U.one_sided] > 0.0 and rng > r and side * a_h < 0.0:  # never back toward the intruder
            half = 0.5 * math.pi if rng <= r else math.asin(r / rng)
            if side * rb >= half:
                a_h = 0.0
    # the memory; a new threat is seen now (PNCAG.step), a kept one keeps its last estimate
    if not (threat == threat0 and mem[M_HAS_LAST] > 0.0):
        mem[M_LAST : M_LAST + ROW] = e
        mem[M_LAST_T] = t
        mem[M_HAS_LAST] = 1.0
    mem[M_THREAT], mem[M_SIDE], mem[M_RADIUS], mem[M_PAST] = threat, side, radius, past
    limit = amax
    if aware:
        limit = pymin(limit, up[_U.max_accel_mps2])
    return 1, a_h, ux, uy, uz, limit
