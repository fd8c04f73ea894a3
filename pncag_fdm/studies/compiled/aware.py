"""The laws on tracks, compiled: :meth:`pncag_fdm.guidance.law.PNCAG.step` (2D and 3D) and
:meth:`pncag_fdm.guidance.mvp.MVP.step` over the slots of a tracked information source, with
:mod:`pncag_fdm.guidance.uncertainty`'s treatment of a track.

What the kernels (:mod:`.pncag2d`, :mod:`.baseline`) call at each guidance update of a flight on tracks, with
the estimates the compiled radar source (:mod:`.tracked`) wrote by slot. PNCAG: the threat's coasting, the
release with hysteresis, the latched region that only shrinks, the pending conflicts and their persistence,
maturity and track-quality gates, the threat ranking and its pre-emption; in 2D the side from the signed
miss, Eq. (1) with the well-clear gain or the escape inside the circle and the one-sided rule; in 3D the
latched cylinder flown by :func:`.pncag3d.command_3d`; the bound of an avoidance on a track. MVP: its
active conflicts, each coasted on its last estimate, its zone grown by the track's error and latched, past
or kept, the new ones with their planes, the summed change (:mod:`.mvp`). Each function mirrors the scalar
one it names, operation for operation on floats (the tests fly both and demand the same rows).

A slot's estimate is a row of :func:`.tracked.source_step`'s ``seen``: present, position (3), velocity (3),
covariance (36, row-major, ``[x, y, z, vx, vy, vz]``), updates, age.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ...guidance.pncag2d import HORIZON_FLOOR
from ...guidance.uncertainty import LOOKAHEAD_TO, UncertaintyParams, time_to_loss_s
from . import mvp as mv
from .common import hypot, slots, wrap
from .pncag3d import command_3d, in_cylinder_conflict, time_to_cpa_3d
from .tracked import carry_covariance

_time_to_loss = njit(cache=True)(time_to_loss_s)

#: the law's parameters on tracks, by name (the 2D kernel's ``PARAMS`` carries the rest)
UPARAMS = (
    "aware", "position_z_score", "velocity_z_score_min", "velocity_z_score_max", "velocity_z_distance_m",
    "vertical_position_z_score", "vertical_velocity_z_score", "inflation_horizon_s", "max_inflation_m",
    "persistence_s", "maturity_updates", "lookahead_s", "lookahead_to", "far_lookahead_s",
    "urgent_time_s", "release_s", "side_z_score",
    "reversal", "reversal_z_score", "one_sided", "max_accel_mps2",
    "threat_coast_s", "preempt_ratio",
)  # fmt: skip
_U = slots(UPARAMS)
#: PNCAG's parameters for :func:`step_pncag`, by name (``dim3``: the 3D law)
LAW_PARAMS = (
    "dim3", "protected_radius", "protected_half_height", "max_accel", "navigation_constant", "horizon",
    "tie_tolerance", "lookahead", "latch_plane", "altitude_min", "altitude_max", "blind_time", "hold_time",
    "one_sided",
)  # fmt: skip
_L = slots(LAW_PARAMS)
#: MVP's parameters for :func:`step_mvp`, by name (``directions``: 0 horizontal, 1 vertical, 2 both)
MVP_PARAMS = (
    "radius", "half_height", "cylinder", "margin", "time_constant", "lookahead", "directions", "speed_change",
    "max_speed_change_fraction", "one_sided",
)  # fmt: skip
_V = slots(MVP_PARAMS)

#: PNCAG's memory between updates (:class:`~pncag_fdm.guidance.law.GuidanceMemory`), by slot: the threat (-1:
#: none), its side, the latched radius and half height (NaN: the params'), the time it has been past since
#: (NaN: not past), the plane and the vertical direction (3D), whether and when it was last seen and its
#: estimate then (45), then the time each slot's pending conflict began (NaN: none)
M_THREAT, M_SIDE, M_RADIUS, M_HALF, M_PAST, M_PLANE, M_VERTICAL, M_HAS_LAST, M_LAST_T, M_LAST = range(10)
M_PENDING = M_LAST + 45
ROW = 45
#: MVP's memory (:class:`~pncag_fdm.guidance.mvp.MVPMemory`' active conflicts; its nominal speed, start and
#: speed recovery are the kernel's): the number of active conflicts, then per conflict, in order, its slot,
#: plane, the time it was last seen, its zone's growth (radius, half height) and its estimate then
V_N, V_CONFLICTS = 0, 1
V_SLOT, V_PLANE, V_LAST_T, V_GROWN_R, V_GROWN_H, V_LAST = range(6)
V_WIDTH = V_LAST + 45
#: most active MVP conflicts at once
MAX_CONFLICTS = 16


def uncertainty_params(u: UncertaintyParams, threat_coast_s: float, preempt_ratio: float = 1.0) -> np.ndarray:
    """The vector :data:`UPARAMS` of a law's ``[uncertainty]``, its coasting time and its pre-emption ratio."""
    values = {
        "aware": 1.0 if u.aware else 0.0, "one_sided": 1.0 if u.one_sided else 0.0,
        "reversal": 1.0 if u.reversal else 0.0,
        "lookahead_to": float(LOOKAHEAD_TO.index(u.lookahead_to)),
        "maturity_updates": float(u.maturity_updates), "threat_coast_s": threat_coast_s,
        "preempt_ratio": preempt_ratio,
    }  # fmt: skip
    return np.array([values[n] if n in values else float(getattr(u, n)) for n in UPARAMS])


def law_params(g) -> np.ndarray:
    """The vector :data:`LAW_PARAMS` of a scenario's ``[guidance]`` (:class:`~pncag_fdm.guidance.law.PNCAGParams`)."""
    values = {
        "dim3": float(g.law == "3d"), "protected_radius": g.protected_radius_m,
        "protected_half_height": g.protected_half_height_m, "max_accel": g.max_accel_mps2,
        "navigation_constant": g.navigation_constant, "horizon": g.horizon_s, "tie_tolerance": g.tie_tolerance_rad,
        "lookahead": g.lookahead_s, "latch_plane": float(g.latch_plane), "altitude_min": g.altitude_min_m,
        "altitude_max": g.altitude_max_m, "blind_time": g.blind_time_s, "hold_time": g.vertical_hold_time_s,
        "one_sided": float(g.one_sided_untracked),
    }  # fmt: skip
    return np.array([values[n] for n in LAW_PARAMS])


def mvp_params(m) -> np.ndarray:
    """The vector :data:`MVP_PARAMS` of a scenario's ``[mvp]`` (:class:`~pncag_fdm.guidance.mvp.MVPParams`)."""
    values = {
        "radius": m.safety_radius_m, "half_height": m.safety_half_height_m, "cylinder": float(m.cylinder),
        "margin": m.margin, "time_constant": m.time_constant_s, "lookahead": m.lookahead_s,
        "directions": {"horizontal": 0.0, "vertical": 1.0, "both": 2.0}[m.directions],
        "speed_change": float(m.speed), "max_speed_change_fraction": m.max_speed_change_fraction,
        "one_sided": float(m.one_sided),
    }  # fmt: skip
    return np.array([values[n] for n in MVP_PARAMS])


def memory(max_slots: int) -> np.ndarray:
    """PNCAG's memory at the start of an encounter (``GuidanceMemory()``)."""
    mem = np.full(M_PENDING + max_slots, np.nan)
    mem[M_THREAT], mem[M_SIDE], mem[M_PLANE], mem[M_VERTICAL], mem[M_HAS_LAST] = -1.0, 0.0, 0.0, 0.0, 0.0
    return mem


def mvp_memory() -> np.ndarray:
    """MVP's active conflicts at the start of an encounter (none)."""
    mem = np.full(V_CONFLICTS + MAX_CONFLICTS * V_WIDTH, np.nan)
    mem[V_N] = 0.0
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
def half_height_inflation_m(up, e, rx, ry, ux, uy):
    """:func:`~pncag_fdm.guidance.uncertainty.half_height_inflation_m` of a tracked estimate."""
    t = lever_arm_s(up, rx, ry, ux, uy)
    grow = (up[_U.vertical_position_z_score] * math.sqrt(pymax(e[7 + 14], 0.0))
            + up[_U.vertical_velocity_z_score] * math.sqrt(pymax(e[7 + 35], 0.0)) * t)  # fmt: skip
    return pymin(grow, up[_U.max_inflation_m] / 3.0)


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
    if abs(m) <= up[_U.side_z_score] * hypot(s_p, s_v) or m == 0.0:
        return -1
    return 1 if m > 0.0 else -1


@njit(cache=True)
def reversed_side(up, e, rx, ry, ux, uy, side, relative_bearing_rad, range_m):
    """:func:`~pncag_fdm.guidance.uncertainty.reversed_side`."""
    if up[_U.reversal] <= 0.0:
        return side
    m = range_m * math.sin(relative_bearing_rad)
    s_p, s_v = miss_sigmas(up, e, rx, ry, ux, uy)
    if side * m < 0.0 and abs(m) > up[_U.reversal_z_score] * hypot(s_p, s_v):
        return -side
    return side


# -------------------------------------------------------------------------------------- the law's step
@njit(cache=True)
def _in_cone(rx, ry, vrx, vry, rng, r):
    """:func:`~pncag_fdm.guidance.pncag2d.in_obstacle_cone` of the circle of radius ``r`` (``rng > 0``)."""
    if -(rx * vrx + ry * vry) / rng >= 0.0:  # not closing
        return False
    return rng <= r or abs(wrap(math.atan2(vry, vrx) - math.atan2(ry, rx))) < math.asin(r / rng)


@njit(cache=True)
def coasted(last, last_t, t, out):
    """:func:`~pncag_fdm.guidance.types.coasted` of the estimate row ``last`` seen at ``last_t``, into ``out``."""
    dt = t - last_t
    out[0] = 1.0
    for a in range(3):
        out[1 + a] = last[1 + a] + last[4 + a] * dt
        out[4 + a] = last[4 + a]
    carry_covariance(last, dt, out)
    out[43] = last[43]
    out[44] = last[44] + dt


@njit(cache=True)
def _region(up, rp, rh, aware, dim3, e, x, y, vx, vy):
    """``PNCAG._region``: the radius and half height of ``e`` (NaN untracked; the half height NaN in 2D) and
    the radius's uncapped growth."""
    if not aware:
        return np.nan, np.nan, 0.0
    rx, ry, ux, uy = e[1] - x, e[2] - y, vx - e[4], vy - e[5]
    growth = radius_growth_m(up, e, rx, ry, ux, uy)
    radius = rp + pymin(growth, up[_U.max_inflation_m])
    if not dim3:
        return radius, np.nan, growth
    return radius, rh + half_height_inflation_m(up, e, rx, ry, ux, uy), growth


@njit(cache=True)
def _time_to_cpa(dim3, e, x, y, z, vx, vy, vz):
    """``time_to_cpa_s(own, e, vertical=dim3)``."""
    if dim3:
        return time_to_cpa_3d(e[1] - x, e[2] - y, e[3] - z, vx - e[4], vy - e[5], vz - e[6])
    return time_to_cpa_3d(e[1] - x, e[2] - y, 0.0, vx - e[4], vy - e[5], 0.0)  # horizontal: rz = uz = 0


@njit(cache=True)
def step_pncag(up, lp, mem, seen, nslot, coast, t, x, y, z, vx, vy, vz):
    """:meth:`~pncag_fdm.guidance.law.PNCAG.step` at time ``t`` on the estimates ``seen[:nslot]`` (rows;
    ``seen[i, 0] == 0``: no track in slot ``i``) with the ownship's state; ``lp`` the law's parameters
    (:data:`LAW_PARAMS`), ``mem`` its memory (updated in place), ``coast`` scratch for a coasted threat's
    estimate. Returns the mode (0 navigation, 1 avoidance), the avoidance's ``a_h`` and ``a_v`` (navigation's
    are the kernel's), the reference velocity of an avoidance, its plane and the bound on the command."""
    dim3 = lp[_L.dim3] > 0.0
    rp, rh, amax = lp[_L.protected_radius], lp[_L.protected_half_height], lp[_L.max_accel]
    aware = up[_U.aware] > 0.0
    threat0 = int(mem[M_THREAT])
    ci = -1  # the slot whose entry is the coasted threat's
    if threat0 >= 0:
        if threat0 < nslot and seen[threat0, 0] != 0.0:
            mem[M_LAST : M_LAST + ROW] = seen[threat0]
            mem[M_LAST_T] = t
            mem[M_HAS_LAST] = 1.0
        elif mem[M_HAS_LAST] > 0.0 and t - mem[M_LAST_T] <= up[_U.threat_coast_s]:
            coasted(mem[M_LAST : M_LAST + ROW], mem[M_LAST_T], t, coast)
            ci = threat0
    n = nslot if nslot > ci + 1 else ci + 1
    # ---- PNCAG._step
    threat = threat0
    side, plane, vertical = int(mem[M_SIDE]), int(mem[M_PLANE]), int(mem[M_VERTICAL])
    radius, half, past = mem[M_RADIUS], mem[M_HALF], mem[M_PAST]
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
            side, plane, vertical = np.int64(0), np.int64(mv.NONE), np.int64(0)  # typed int64 at once (see .tracked)
            radius, half, past = np.nan, np.nan, np.nan
        elif not math.isnan(radius):  # the latched region may shrink as the track improves, never grow
            now_r, now_h, _ = _region(up, rp, rh, aware, dim3, e, x, y, vx, vy)
            radius = pymin(radius, now_r)
            half = half if math.isnan(half) else pymin(half, now_h)
    best, best_t, best_r, best_h = -1, np.inf, np.nan, np.nan
    # the largest radius _region can give (rp plus the capped growth, rp where the growth is NaN), widened far
    # beyond the rounding of the cylinder test's squares; a NaN cap: no track is skipped on it
    r_out = (rp + pymax(up[_U.max_inflation_m], 0.0) if aware else rp) * (1.0 + 1e-6)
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
        if -(rx * vrx + ry * vry) / rng >= 0.0 and (not dim3 or rng > r_out):
            # not closing: in 2D the cone's first test fails whatever the region (_in_cone's own expression);
            # in 3D, outside the largest region the law can draw, the cylinder's span of times lies in the past
            # (both roots negative); the answer the tests below would give, before the region is reckoned
            mem[M_PENDING + i] = np.nan
            continue
        r_i, h_i, growth = _region(up, rp, rh, aware, dim3, e, x, y, vx, vy)
        r_c = rp if math.isnan(r_i) else r_i
        if dim3:  # in_conflict_3d with the region's cylinder
            h_c = rh if math.isnan(r_i) else h_i
            hit = in_cylinder_conflict(rx, ry, e[3] - z, vrx, vry, vz - e[6], r_c, h_c)
        else:
            hit = _in_cone(rx, ry, vrx, vry, rng, r_c)
        if not hit:  # no conflict: nothing below is needed
            mem[M_PENDING + i] = np.nan
            continue
        tc = _time_to_cpa(dim3, e, x, y, z, vx, vy, vz)
        t_u = tc
        if aware and up[_U.lookahead_to] > 0.0:  # the tracks' times count to the predicted loss
            h_u = rh if not dim3 or math.isnan(h_i) else h_i
            t_u = _time_to_loss(rx, ry, e[3] - z, vrx, vry, vz - e[6], r_c, h_u, lp[_L.horizon], dim3)
        far = False  # a track beyond the tracks' look-ahead, within the far one, whose estimate is in conflict
        if aware and t_u > up[_U.lookahead_s] and t_u <= up[_U.far_lookahead_s]:
            if dim3:
                far = in_cylinder_conflict(rx, ry, e[3] - z, vrx, vry, vz - e[6], rp, rh)
            else:
                far = _in_cone(rx, ry, vrx, vry, rng, rp)
        if not tc <= lp[_L.lookahead] or (aware and t_u > up[_U.lookahead_s] and not far):
            mem[M_PENDING + i] = np.nan  # no conflict, or (a track) beyond the tracks' look-ahead
            continue
        if aware:  # a tracked conflict: taken once confirmed
            since = mem[M_PENDING + i]
            since = t if math.isnan(since) else since
            if not gates_pass(up, e[43], t - since, tc, growth):
                mem[M_PENDING + i] = since
                continue
        mem[M_PENDING + i] = np.nan
        if tc < best_t:
            best, best_t, best_r, best_h = i, tc, r_i, h_i
    # the slots from n on hold no pending conflict (GuidanceMemory's pending has the entries above only): n is
    # the slots opened so far, which never falls, and a threat is always one of them, so none was ever set
    if best >= 0:
        take = threat == -1
        if not take:
            e = coast if threat == ci else seen[threat]
            take = best_t < up[_U.preempt_ratio] * _time_to_cpa(dim3, e, x, y, z, vx, vy, vz)
        if take:
            threat, side, plane, vertical = best, np.int64(0), np.int64(mv.NONE), np.int64(0)
            past, radius, half = np.nan, best_r, best_h
    if threat == -1:  # navigation: GuidanceMemory(pending=...)
        mem[M_THREAT], mem[M_SIDE], mem[M_PLANE], mem[M_VERTICAL] = -1.0, 0.0, 0.0, 0.0
        mem[M_RADIUS], mem[M_HALF], mem[M_PAST], mem[M_HAS_LAST] = np.nan, np.nan, np.nan, 0.0
        return 0, 0.0, 0.0, vx, vy, vz, mv.NONE, amax
    e = coast if threat == ci else seen[threat]
    ux, uy, uz = vx - e[4], vy - e[5], vz - e[6]
    a_h = a_v = 0.0
    out_plane = plane if dim3 else mv.HORIZONTAL  # past, held for the release: the command's plane
    if math.isnan(past) and dim3:  # avoidance_command_3d_lean on the latched cylinder
        r = rp if math.isnan(radius) else radius
        hh = rh if math.isnan(radius) else half
        kept = plane if lp[_L.latch_plane] > 0.0 and plane != mv.NONE else mv.NONE
        a_h, a_v, plane, side, vertical = command_3d(
            x, y, z, vx, vy, vz, e[1], e[2], e[3], e[4], e[5], e[6], r, hh, lp[_L.horizon],
            lp[_L.navigation_constant], lp[_L.tie_tolerance], lp[_L.latch_plane] > 0.0, kept, vertical, side,
            lp[_L.altitude_min], lp[_L.altitude_max], lp[_L.blind_time], lp[_L.hold_time],
        )  # fmt: skip
        out_plane = plane
    elif math.isnan(past):  # 2D: pncag2d.avoidance_accel on the latched circle
        nav_n, horizon = lp[_L.navigation_constant], lp[_L.horizon]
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
            elif abs(rb) <= lp[_L.tie_tolerance]:  # choose_side
                side = -1
            else:
                side = 1 if rb > 0.0 else -1
        elif aware and up[_U.reversal] > 0.0:
            side = reversed_side(up, e, rx, ry, vrx, vry, side, rb, rng)
        if rng > r:  # Eq. (1), the well-clear gain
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
        one_sided = up[_U.one_sided] > 0.0 if aware else lp[_L.one_sided] > 0.0  # the track's rule, or the law's
        if one_sided and rng > r and side * a_h < 0.0:  # never back toward the intruder
            if side * rb >= math.asin(r / rng):
                a_h = 0.0
        plane = mv.HORIZONTAL
    # the memory; a new threat is seen now (PNCAG.step), a kept one keeps its last estimate
    if not (threat == threat0 and mem[M_HAS_LAST] > 0.0):
        mem[M_LAST : M_LAST + ROW] = e
        mem[M_LAST_T] = t
        mem[M_HAS_LAST] = 1.0
    mem[M_THREAT], mem[M_SIDE], mem[M_PLANE], mem[M_VERTICAL] = threat, side, plane, vertical
    mem[M_RADIUS], mem[M_HALF], mem[M_PAST] = radius, half, past
    limit = amax
    if aware:
        limit = pymin(limit, up[_U.max_accel_mps2])
    return 1, a_h, a_v, ux, uy, uz, out_plane, limit


@njit(cache=True)
def _mvp_growth(up, aware, cylinder, e, x, y, vx, vy):
    """``MVP._growth``: what the radius and the half height grow by for ``e`` (0 untracked)."""
    if not aware:
        return 0.0, 0.0
    rx, ry, ux, uy = e[1] - x, e[2] - y, vx - e[4], vy - e[5]
    vertical = half_height_inflation_m(up, e, rx, ry, ux, uy) if cylinder else 0.0
    return pymin(radius_growth_m(up, e, rx, ry, ux, uy), up[_U.max_inflation_m]), vertical


@njit(cache=True)
def step_mvp(up, mp, mem, seen, nslot, coast, t, x, y, z, vx, vy, vz, nominal, recovering):
    """:meth:`~pncag_fdm.guidance.mvp.MVP.step` at time ``t`` on the estimates ``seen[:nslot]``; ``mp`` MVP's
    parameters (:data:`MVP_PARAMS`), ``mem`` its active conflicts (updated in place), ``nominal`` and
    ``recovering`` the kernel's. Returns the mode, the avoidance's ``a_h``, ``a_v`` and ``a_along``, the most
    urgent conflict's plane and the speed recovery."""
    aware = up[_U.aware] > 0.0
    one_sided = up[_U.one_sided] > 0.0 if aware else mp[_V.one_sided] > 0.0  # the tracks' rule, or MVP's own
    radius, half_h, cylinder = mp[_V.radius], mp[_V.half_height], mp[_V.cylinder] > 0.0
    margin, tau = mp[_V.margin], mp[_V.time_constant]
    count = int(mem[V_N])
    kept = 0
    # the active conflicts, in order, each with its entry now: fresh, coasted on its last estimate, or released
    for c in range(count):
        row = mem[V_CONFLICTS + c * V_WIDTH : V_CONFLICTS + (c + 1) * V_WIDTH]
        slot = int(row[V_SLOT])
        if slot < nslot and seen[slot, 0] != 0.0:
            row[V_LAST : V_LAST + ROW] = seen[slot]
            row[V_LAST_T] = t
            e = seen[slot]
        elif t - row[V_LAST_T] <= up[_U.threat_coast_s]:
            coasted(row[V_LAST : V_LAST + ROW], row[V_LAST_T], t, coast)
            e = coast
        else:
            continue
        if not (row[V_GROWN_R] == 0.0 and row[V_GROWN_H] == 0.0):  # the latched growth may shrink, never grow
            g_r, g_h = _mvp_growth(up, aware, cylinder, e, x, y, vx, vy)
            row[V_GROWN_R], row[V_GROWN_H] = pymin(row[V_GROWN_R], g_r), pymin(row[V_GROWN_H], g_h)
        r_c, h_c = radius + row[V_GROWN_R], half_h + row[V_GROWN_H]
        ok, tc, cx, cy, cz, rng_h, closing = mv.predict(x - e[1], y - e[2], z - e[3], vx - e[4], vy - e[5], vz - e[6])
        past = True  # MVP._is_past
        if ok:
            inside = rng_h < r_c and ((not cylinder) or abs(z - e[3]) < h_c)
            past = not closing and not inside
        if not past:
            if kept != c:
                mem[V_CONFLICTS + kept * V_WIDTH : V_CONFLICTS + (kept + 1) * V_WIDTH] = row
            kept += 1
    # new conflicts, in slot order
    for i in range(nslot):
        if seen[i, 0] == 0.0:
            continue
        known = False
        for c in range(kept):
            if int(mem[V_CONFLICTS + c * V_WIDTH + V_SLOT]) == i:
                known = True
        if known:
            continue
        e = seen[i]
        ok, tc, cx, cy, cz, rng_h, closing = mv.predict(x - e[1], y - e[2], z - e[3], vx - e[4], vy - e[5], vz - e[6])
        if not ok:
            continue
        g_r, g_h = _mvp_growth(up, aware, cylinder, e, x, y, vx, vy)
        r_c, h_c = radius + g_r, half_h + g_h
        dz, dvx0, dvy0, dvz0 = z - e[3], vx - e[4], vy - e[5], vz - e[6]
        if mv.in_conflict(tc, cx, cy, dz, dvx0, dvy0, dvz0, r_c, h_c, cylinder, mp[_V.lookahead]):
            if kept >= MAX_CONFLICTS:
                raise ValueError("the compiled MVP ran out of room for its active conflicts")
            row = mem[V_CONFLICTS + kept * V_WIDTH : V_CONFLICTS + (kept + 1) * V_WIDTH]
            row[V_SLOT] = i
            row[V_PLANE] = mv.choose_plane(tc, cx, cy, dz, dvx0, dvy0, dvz0, r_c, h_c, margin, tau,
                                           mp[_V.directions])  # fmt: skip
            row[V_LAST_T] = t
            row[V_GROWN_R], row[V_GROWN_H] = g_r, g_h
            row[V_LAST : V_LAST + ROW] = e
            kept += 1
    mem[V_N] = kept
    if kept == 0:
        return 0, 0.0, 0.0, 0.0, mv.NONE, recovering
    dvx = dvy = dvz = 0.0
    urgent_plane, urgent_t = int(mem[V_CONFLICTS + V_PLANE]), np.inf
    for c in range(kept):
        row = mem[V_CONFLICTS + c * V_WIDTH : V_CONFLICTS + (c + 1) * V_WIDTH]
        e = row[V_LAST : V_LAST + ROW]
        if row[V_LAST_T] != t:  # coasted: its entry now is its last estimate carried forward
            coasted(e, row[V_LAST_T], t, coast)
            e = coast
        ok, tc, cx, cy, cz, rng_h, closing = mv.predict(x - e[1], y - e[2], z - e[3], vx - e[4], vy - e[5], vz - e[6])
        if not ok:
            continue
        ddx, ddy, ddz = mv.velocity_change(int(row[V_PLANE]), tc, cx, cy, z - e[3], vx - e[4], vy - e[5], vz - e[6],
                                           radius + row[V_GROWN_R], half_h + row[V_GROWN_H], margin, tau,
                                           one_sided)  # fmt: skip
        dvx, dvy, dvz = dvx + ddx, dvy + ddy, dvz + ddz
        if tc < urgent_t:
            urgent_plane, urgent_t = int(row[V_PLANE]), tc
    a_h, a_v, a_t, recovering = mv.command(vx, vy, vz, dvx, dvy, dvz, nominal, mp[_V.speed_change] > 0.0,
                                           mp[_V.max_speed_change_fraction], tau, recovering)  # fmt: skip
    return 1, a_h, a_v, a_t, urgent_plane, recovering
