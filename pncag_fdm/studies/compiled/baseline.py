"""Compiled point-mass flights of the baseline law (MVP) and of the unequipped ownship, in 2D and 3D.

The second kernel of :mod:`pncag_fdm.studies.compiled`: one ownship, one intruder, perfect information,
flown by :class:`pncag_fdm.guidance.mvp.MVP` (horizontal, vertical or both, with or without speed changes,
back to the goal or to the route) or by :class:`pncag_fdm.guidance.unequipped.Unequipped` with the 3D
law's vertical navigation. Where the 2D law's kernel needs only level turns, these laws climb, descend
and change speed, so this kernel carries every integrator of :class:`pncag_fdm.dynamics.point_mass.PointMass`
(the level arc, the vertical arc, RK4 with both components, RK4 with the along-track channel), each
mirrored operation for operation, and scores each sample as :mod:`pncag_fdm.evaluation.metrics` does.
``tests/studies/test_compiled_baseline.py`` flies random encounters both ways and demands the same rows
to 1e-9 (a thousand per law in the slow run), with wind, a finite look-ahead and the route.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ...core.standards import NMAC_HORIZONTAL_M, NMAC_VERTICAL_M
from .aware import LAW_PARAMS, step_mvp, step_pncag
from .common import GUARD, LINE_AT, N_OUT, OUT_AT, STRAIGHT, TURNING, WC_AT, exact_minima, hypot, slots
from .mvp import choose_plane, in_conflict, velocity_change
from .mvp import command as mvp_command
from .mvp import predict as _predict
from .navigation import RESUMES, accel_enu, navigation_accel, route_point, speed_recovery
from .navigation import bounded as bounded_command
from .pncag3d import command_3d, in_cylinder_conflict, time_to_cpa_3d
from .tracked import MAX_SLOTS, ask_and_associate

__all__ = ["BASELINE_PARAMS", "baseline_params", "kernel"]

_COS_FLOOR = 1e-9

#: the kernel's parameters, by name (``law``: 0 unequipped, 1 MVP, 2 the 3D law; ``directions``: 0 horizontal,
#: 1 vertical, 2 both; ``resume``: 0 direct, 1 route)
BASELINE_PARAMS = (
    "dt", "total", "per_update", "x", "y", "z", "speed", "psi", "gamma", "wind_x", "wind_y", "wind_z", "goal_x",
    "goal_y", "goal_z", "goal_radius", "law", "vertical_navigation", "navigation_gain", "max_accel", "safety_radius",
    "radius", "half_height", "cylinder", "lookahead", "margin", "directions", "speed_change", "time_constant",
    "max_speed_change_fraction", "resume", "route_lookahead", "norm_3d", "safety_half_height",
    "navigation_constant", "protected_radius", "protected_half_height", "horizon", "tie_tolerance", "latch_plane",
    "hold_time", "blind_time", "altitude_min", "altitude_max", "conflict_lookahead", "one_sided",
)  # fmt: skip
_B = slots(BASELINE_PARAMS)
_LA = slots(LAW_PARAMS)
_DIRECTIONS = {"horizontal": 0.0, "vertical": 1.0, "both": 2.0}
#: the planes of guidance.types.Plane
_NONE, _HORIZONTAL, _VERTICAL = 0, 1, 2


def baseline_params(scenario, avoidance: str, dt: float, total: int, per_update: int) -> np.ndarray:
    """The kernel's parameter vector for ``scenario`` flown with ``avoidance`` (``none``, ``mvp``, or
    ``pncag`` with the 3D law)."""
    own, g, m = scenario.ownship, scenario.guidance, scenario.mvp
    law = {"none": 0.0, "mvp": 1.0, "pncag": 2.0}[avoidance]
    values = {
        "dt": dt, "total": float(total), "per_update": float(per_update),
        "x": own.position_m[0], "y": own.position_m[1], "z": own.position_m[2],
        "speed": own.speed_mps, "psi": own.psi_rad, "gamma": own.gamma_rad,
        "wind_x": scenario.wind_mps[0], "wind_y": scenario.wind_mps[1], "wind_z": scenario.wind_mps[2],
        "goal_x": own.goal_m[0], "goal_y": own.goal_m[1], "goal_z": own.goal_m[2],
        "goal_radius": scenario.goal_radius_m, "safety_radius": g.safety_radius_m,
        "law": law,
        # Unequipped flies the 3D law's vertical navigation with the 3D law; MVP when it may climb or descend
        "vertical_navigation": float(m.vertical_navigation if avoidance == "mvp" else g.law == "3d"),
        "navigation_gain": m.navigation_gain if avoidance == "mvp" else g.navigation_gain,
        "max_accel": m.max_accel_mps2 if avoidance == "mvp" else g.max_accel_mps2,
        "radius": m.safety_radius_m, "half_height": m.safety_half_height_m,
        "cylinder": float(m.cylinder), "lookahead": m.lookahead_s, "margin": m.margin,
        "directions": _DIRECTIONS[m.directions], "speed_change": float(m.speed), "time_constant": m.time_constant_s,
        "max_speed_change_fraction": m.max_speed_change_fraction, "resume": RESUMES[m.resume],
        "route_lookahead": m.route_lookahead_s,
        # metrics.normalized_separation: the cylinder's with the 3D law
        "norm_3d": float(g.law == "3d"), "safety_half_height": g.safety_half_height_m,
        # the 3D law (PNCAG, its 3D parameters as PNCAG.__post_init__ builds them)
        "navigation_constant": g.navigation_constant, "protected_radius": g.protected_radius_m,
        "protected_half_height": g.protected_half_height_m, "horizon": g.horizon_s,
        "tie_tolerance": g.tie_tolerance_rad, "latch_plane": float(g.latch_plane),
        "hold_time": g.vertical_hold_time_s, "blind_time": g.blind_time_s, "altitude_min": g.altitude_min_m,
        "altitude_max": g.altitude_max_m, "conflict_lookahead": g.lookahead_s, "one_sided": float(m.one_sided),
    }  # fmt: skip
    return np.array([values[name] for name in BASELINE_PARAMS], dtype=float)


@njit(cache=True, inline="always")
def _cylinder_minimum(rel, j, t, radius, half_height):
    """The least ``max(d_h / R_p, |d_z| / R_h)`` over samples ``0..j`` and its time (first of equals): the exact
    figure on the samples whose squares come within a margin of the least squares."""
    r2, h2 = radius * radius, half_height * half_height
    least = np.inf
    for jj in range(j + 1):
        sx, sy, sz = rel[jj, 0], rel[jj, 1], rel[jj, 2]
        q = max((sx * sx + sy * sy) / r2, sz * sz / h2)
        if q < least:
            least = q
    best, when = np.inf, 0.0
    for jj in range(j + 1):
        sx, sy, sz = rel[jj, 0], rel[jj, 1], rel[jj, 2]
        if max((sx * sx + sy * sy) / r2, sz * sz / h2) <= least * GUARD:
            nr = max(hypot(sx, sy) / radius, abs(sz) / half_height)
            if nr < best:
                best, when = nr, t[jj]
    return best, when


@njit(cache=True, error_model="numpy")
def kernel(params, t, ip, iv, line, wc, up, lp, mp, mem, src, rngs, rec):  # compiled; tested: the scalar path
    """The flight's figures, laid out as :data:`pncag_fdm.studies.compiled._OUT`, plus the times avoiding
    horizontally and vertically (the two last slots).

    On tracks ``rngs`` are the source's generators, the radar's and the ADS-B receiver's (``None``: perfect
    information, and numba compiles the kernel without the tracked branch), ``src`` its arrays
    (:class:`.tracked.RadarSourceState`), ``up``, ``lp`` and ``mp`` the laws' parameters on tracks
    (:data:`.aware.UPARAMS`, ``LAW_PARAMS``, ``MVP_PARAMS``), ``mem`` the law's memory (:func:`.aware.memory`
    or :func:`.aware.mvp_memory`) and ``rec`` one row per guidance update to fill with the evaluation's
    association there (the time, the
    sample's index, the associated slot, -1 for none, and its estimate's position and velocity)."""
    turning = line[LINE_AT.kind] == TURNING
    t_psi, t_w = line[LINE_AT.b], line[LINE_AT.turn_rate]
    t_vh = line[LINE_AT.a] * math.cos(line[LINE_AT.c])
    t_vz = line[LINE_AT.a] * math.sin(line[LINE_AT.c])
    t_r = t_vh / t_w if turning else 0.0
    if line[LINE_AT.kind] == STRAIGHT:
        ip = np.empty((t.size, 3))
        iv = np.empty((t.size, 3))
        for jj in range(t.size):
            for c in range(3):
                ip[jj, c] = line[LINE_AT.x + c] + t[jj] * line[LINE_AT.a + c]
                iv[jj, c] = line[LINE_AT.a + c]
    h = params[_B.dt]
    total = int(params[_B.total])
    per_update = int(params[_B.per_update])
    x, y, z = params[_B.x], params[_B.y], params[_B.z]
    gx, gy, gz = params[_B.goal_x], params[_B.goal_y], params[_B.goal_z]
    goal_r = params[_B.goal_radius]
    goal_r2 = goal_r * goal_r
    mvp = params[_B.law] == 1.0
    pncag = params[_B.law] == 2.0
    nav_n, rp, rh = params[_B.navigation_constant], params[_B.protected_radius], params[_B.protected_half_height]
    horizon, tie, latch = params[_B.horizon], params[_B.tie_tolerance], params[_B.latch_plane] > 0.0
    hold_time, blind_time = params[_B.hold_time], params[_B.blind_time]
    alt_min, alt_max, conflict_lookahead = (
        params[_B.altitude_min],
        params[_B.altitude_max],
        params[_B.conflict_lookahead],
    )
    vertical_nav = params[_B.vertical_navigation] > 0.0
    gain, amax = params[_B.navigation_gain], params[_B.max_accel]
    r_norm = params[_B.safety_radius]
    radius, half_h, cylinder = params[_B.radius], params[_B.half_height], params[_B.cylinder] > 0.0
    lookahead, margin, directions = params[_B.lookahead], params[_B.margin], params[_B.directions]
    one_sided = params[_B.one_sided] > 0.0
    speed_change, tau = params[_B.speed_change] > 0.0, params[_B.time_constant]
    frac_v = params[_B.max_speed_change_fraction]
    route, route_ahead = params[_B.resume] > 0.0, params[_B.route_lookahead]
    dmod1, zthr1, hmdstar1, taumod1 = wc[WC_AT.dmod1], wc[WC_AT.zthr1], wc[WC_AT.hmdstar1], wc[WC_AT.taumod1]
    dmod2, zthr2 = wc[WC_AT.dmod2], wc[WC_AT.zthr2]
    nmac_h, nmac_v = NMAC_HORIZONTAL_M, NMAC_VERTICAL_M
    # PointMass.reset: the reference frame is the air mass
    vtx, vty, vtz = params[_B.wind_x], params[_B.wind_y], params[_B.wind_z]
    U, upsi, ugam = params[_B.speed], params[_B.psi], params[_B.gamma]
    a_h = a_v = a_t = 0.0
    # the course of the deviations
    x0, y0, z0 = x, y, z
    lx, ly = gx - x0, gy - y0
    length = hypot(lx, ly)
    # MVP's memory
    nominal = np.nan
    sx0 = sy0 = sz0 = 0.0
    active = False
    plane = np.int64(_NONE)  # np.int64, np.bool_: typed as the callees' arguments at once (see .tracked)
    recovering = np.bool_(False)
    # the 3D law's memory
    threat = False
    side = np.int64(0)
    vertical = np.int64(0)
    # figures
    out = np.full(N_OUT + 2, np.nan)
    min_q = min_s2 = np.inf
    nmac = lost1 = lost2 = 0.0
    t1 = t2 = np.nan
    time1 = time2 = time_avoid = time_h = time_v = 0.0
    first_avoid = np.nan
    max_a = max_a_avoid = 0.0
    switches = 0
    max_lat = max_lat_num = max_vert = 0.0
    path = time_total = 0.0
    along = np.nan
    goal = 0.0
    rel = np.empty((t.size, 3))
    # the state's velocity (PointMass.velocity) and the last sample's (the loop's goal gate reads the rows)
    cg = math.cos(ugam)
    vx = vtx + U * cg * math.cos(upsi)
    vy = vty + U * cg * math.sin(upsi)
    vz = vtz + U * math.sin(ugam)
    rvx, rvy, rvz = vx, vy, vz
    v0 = hypot(vx, vy)
    j = 0
    k = 0
    prev_mode = -1
    px, py, pz = x, y, z
    seen = np.zeros((0, 45))
    if rngs is not None:
        seen = np.zeros((MAX_SLOTS, 45))
    coast = np.zeros(45)
    own_p, own_v, int_p, int_v = np.empty(3), np.empty(3), np.empty(3), np.empty(3)
    s_cfg, s_run, s_stubs, s_base = src[0], src[1], src[8], src[10]  # the source's quiet updates read these
    horizontal = lp[_LA.dim3] == 0.0  # the association's distance: horizontal for the 2D law
    covariance = pncag or mvp  # a law reads the estimates' covariances; the unequipped flight does not
    update = np.int64(0)
    while k < total:
        # ---- the law's view of the intruder (Intruder.state_at, or the track) ----
        if turning:
            tj = t[j]
            psi_t = t_psi + t_w * tj
            lpx = line[LINE_AT.x] + t_r * (math.sin(psi_t) - math.sin(t_psi))
            lpy = line[LINE_AT.y] - t_r * (math.cos(psi_t) - math.cos(t_psi))
            lpz = line[LINE_AT.z] + t_vz * tj
            ivx, ivy, ivz = t_vh * math.cos(psi_t), t_vh * math.sin(psi_t), t_vz
        else:
            lpx, lpy, lpz = ip[j, 0], ip[j, 1], ip[j, 2]
            ivx, ivy, ivz = iv[j, 0], iv[j, 1], iv[j, 2]
        mode = 0
        plane_now = _NONE
        a_h = a_v = a_t = 0.0
        bounded = False
        rux, ruy, ruz = vx, vy, vz  # the command's reference velocity: the ownship's own, or v_rel
        limit = amax
        if rngs is not None:  # the radar source at this update (sim.loop.simulate), then the law on its slots
            int_p[0], int_p[1], int_p[2] = lpx, lpy, lpz
            int_v[0], int_v[1], int_v[2] = ivx, ivy, ivz
            own_p[0], own_p[1], own_p[2] = x, y, z
            own_v[0], own_v[1], own_v[2] = vx, vy, vz
            rec[update, 1] = j
            nslot = ask_and_associate(src, s_cfg, s_run, s_stubs, s_base, rngs, t[j], own_p, own_v, int_p, int_v,
                                      seen, rec, update, horizontal, covariance)  # fmt: skip
            update += 1
            if pncag:
                mode, a_h, a_v, rux, ruy, ruz, plane_now, limit = step_pncag(up, lp, mem, seen, nslot, coast, t[j], x,
                                                                             y, z, vx, vy, vz)  # fmt: skip
                bounded = True
            elif mvp:
                if math.isnan(nominal):
                    nominal = hypot(vx, vy)
                    sx0, sy0, sz0 = x, y, z
                mode, a_h, a_v, a_t, plane_now, recovering = step_mvp(up, mp, mem, seen, nslot, coast, t[j], x, y, z,
                                                                      vx, vy, vz, nominal, recovering)  # fmt: skip
                bounded = True
        elif pncag:
            # ---- PNCAG._step, the 3D law, one intruder on perfect information ----
            rx, ry, rz = lpx - x, lpy - y, lpz - z
            wrx, wry, wrz = vx - ivx, vy - ivy, vz - ivz
            rng = hypot(rx, ry)
            if threat:  # pncag2d.geometry_2d, then PNCAG._is_past
                if rng == 0.0:
                    threat = False
                elif -(rx * wrx + ry * wry) / rng >= 0.0 and rng >= rp:
                    threat = False
                if not threat:
                    side, plane, vertical = np.int64(0), np.int64(_NONE), np.int64(0)
            # PNCAG._in_conflict (the cylinder and the look-ahead), then taken if its time to CPA is finite
            if not threat and rng != 0.0 and in_cylinder_conflict(rx, ry, rz, wrx, wry, wrz, rp, rh):
                tc3 = time_to_cpa_3d(rx, ry, rz, wrx, wry, wrz)
                if tc3 <= conflict_lookahead and tc3 < np.inf:
                    threat = True
                    side, plane, vertical = np.int64(0), np.int64(_NONE), np.int64(0)
            if threat:
                mode = 1
                kept = plane if latch and plane != _NONE else _NONE
                a_h, a_v, plane, side, vertical = command_3d(
                    x, y, z, vx, vy, vz, lpx, lpy, lpz, ivx, ivy, ivz, rp, rh, horizon, nav_n, tie, latch, kept,
                    vertical, side, alt_min, alt_max, blind_time, hold_time,
                )  # fmt: skip
                plane_now = plane
                rux, ruy, ruz = wrx, wry, wrz
            bounded = True
        elif mvp:
            # ---- MVP.step, one intruder on perfect information ----
            vh = hypot(vx, vy)
            if math.isnan(nominal):
                nominal = vh
                sx0, sy0, sz0 = x, y, z
            dx, dy, dz = x - lpx, y - lpy, z - lpz
            dvx0, dvy0, dvz0 = vx - ivx, vy - ivy, vz - ivz
            ok, tc, cx, cy, cz, rh, closing = _predict(dx, dy, dz, dvx0, dvy0, dvz0)
            if active:  # MVP._is_past
                inside = rh < radius and ((not cylinder) or abs(z - lpz) < half_h)
                if (not ok) or (not closing and not inside):
                    active = False
            if not active and ok and in_conflict(tc, cx, cy, dz, dvx0, dvy0, dvz0, radius, half_h, cylinder, lookahead):
                active = True
                plane = choose_plane(tc, cx, cy, dz, dvx0, dvy0, dvz0, radius, half_h, margin, tau, directions)
            if active:
                mode = 1
                plane_now = plane
                dvx = dvy = dvz = 0.0
                if ok:  # velocity_change, added to the sum
                    ddx, ddy, ddz = velocity_change(plane, tc, cx, cy, dz, dvx0, dvy0, dvz0, radius, half_h, margin,
                                                    tau, one_sided)  # fmt: skip
                    dvx, dvy, dvz = dvx + ddx, dvy + ddy, dvz + ddz
                a_h, a_v, a_t, recovering = mvp_command(vx, vy, vz, dvx, dvy, dvz, nominal, speed_change, frac_v,
                                                        tau, recovering)  # fmt: skip
            bounded = True
        if mode == 0:
            # ---- navigation: MVP._navigate (direct or route), PNCAG's or Unequipped.step ----
            tx, ty, tz = gx, gy, gz
            if mvp and route:
                tx, ty, tz = route_point(gx, gy, gz, sx0, sy0, sz0, x, y, z, vx, vy, vz, route_ahead)
            a_h, a_v = navigation_accel(gain, vertical_nav, tx, ty, tz, x, y, z, vx, vy, vz)
            if mvp and recovering:
                a_t, recovering = speed_recovery(nominal, vx, vy, tau)
        if bounded:
            a_h, a_v, a_t = bounded_command(a_h, a_v, a_t, limit)
        # ---- the command's ENU vector (accel_enu, reference u = the ownship's velocity): a figure ----
        ax, ay, az = accel_enu(rux, ruy, ruz, a_h, a_v, a_t)
        a_mag = math.sqrt(ax * ax + ay * ay + az * az)
        # ---- PointMass.set_command: the reference frame moves at v - u ----
        vtx, vty, vtz = vx - rux, vy - ruy, vz - ruz
        uxy = hypot(rux, ruy)
        U = hypot(uxy, ruz)
        upsi = math.atan2(ruy, rux)
        ugam = math.atan2(ruz, uxy)
        n = min(per_update, total - k)
        if j == 0:
            prev_mode = mode
        reach = goal_r + n * h * (abs(rvx) + abs(rvy) + abs(rvz)) * 2.0
        near_goal = (x - gx) ** 2 + (y - gy) ** 2 + (z - gz) ** 2 <= reach * reach
        # ---- PointMass.advance: which integrator ----
        if a_t != 0.0:
            kind = 3
            kh = kv = 0.0
        else:
            if U <= 0.0:
                kh = kv = 0.0
            else:
                kh, kv = a_h / U, a_v / U
            kind = 0 if kv == 0.0 else (1 if kh == 0.0 else 2)
        # level turn's constants
        ucg = U * math.cos(ugam)
        uz = U * math.sin(ugam)
        dzl = h * (vtz + uz)
        vzl = vtz + uz
        kl = kh / max(math.cos(ugam), _COS_FLOOR)
        straight = kind == 0 and abs(kl * h) < 1e-9
        rl_turn = 0.0 if (straight or kind != 0) else ucg / kl
        c0, s0 = math.cos(upsi), math.sin(upsi)
        # vertical arc's constants
        r_pull = U / kv if kind == 1 else 0.0
        cg0, sg0 = math.cos(ugam), math.sin(ugam)
        for it in range(n + (1 if j == 0 else 0)):
            if j > 0 or it > 0:
                if kind == 0:
                    if straight:
                        x += h * (vtx + ucg * c0)
                        y += h * (vty + ucg * s0)
                        z += dzl
                        rvx, rvy, rvz = vtx + ucg * c0, vty + ucg * s0, vzl
                    else:
                        upsi += kl * h
                        c1, s1 = math.cos(upsi), math.sin(upsi)
                        x += h * vtx + rl_turn * (s1 - s0)
                        y += h * vty - rl_turn * (c1 - c0)
                        z += dzl
                        c0, s0 = c1, s1
                        rvx, rvy, rvz = vtx + ucg * c1, vty + ucg * s1, vzl
                elif kind == 1:
                    ugam += kv * h
                    cg1, sg1 = math.cos(ugam), math.sin(ugam)
                    d = r_pull * (sg1 - sg0)
                    x += h * vtx + d * c0
                    y += h * vty + d * s0
                    z += h * vtz - r_pull * (cg1 - cg0)
                    cg0, sg0 = cg1, sg1
                    rvx, rvy, rvz = vtx + U * cg1 * c0, vty + U * cg1 * s0, vtz + U * sg1
                elif kind == 2:  # RK4 of both components (PointMass.advance)
                    h2 = 0.5 * h
                    h6 = h / 6.0
                    g2 = ugam + h2 * kv
                    g4 = ugam + h * kv
                    cg1, sg1 = math.cos(ugam), math.sin(ugam)
                    cg2, sg2 = math.cos(g2), math.sin(g2)
                    cg4, sg4 = math.cos(g4), math.sin(g4)
                    k1 = kh / max(cg1, _COS_FLOOR)
                    k2 = kh / max(cg2, _COS_FLOOR)
                    k4 = kh / max(cg4, _COS_FLOOR)
                    p2 = upsi + h2 * k1
                    p3 = upsi + h2 * k2
                    p4 = upsi + h * k2
                    cc1, ss1 = math.cos(upsi), math.sin(upsi)
                    cc2, ss2 = math.cos(p2), math.sin(p2)
                    cc3, ss3 = math.cos(p3), math.sin(p3)
                    cc4, ss4 = math.cos(p4), math.sin(p4)
                    x += h * vtx + h6 * U * (cg1 * cc1 + 2.0 * cg2 * (cc2 + cc3) + cg4 * cc4)
                    y += h * vty + h6 * U * (cg1 * ss1 + 2.0 * cg2 * (ss2 + ss3) + cg4 * ss4)
                    z += h * vtz + h6 * U * (sg1 + 4.0 * sg2 + sg4)
                    upsi += h6 * (k1 + 4.0 * k2 + k4)
                    ugam = g4
                    cgn = math.cos(ugam)
                    rvx, rvy = vtx + U * cgn * math.cos(upsi), vty + U * cgn * math.sin(upsi)
                    rvz = vtz + U * math.sin(ugam)
                else:  # RK4 with the along-track channel (PointMass._advance_general)
                    ua, pa, ga = U, upsi, ugam
                    i1 = i2 = i3 = i4 = i5 = i6 = 0.0
                    kx = ky = kz = ku = kp = kg = 0.0
                    for stage in range(4):
                        if stage == 0:
                            uu, pp, gg = ua, pa, ga
                        elif stage == 3:
                            uu, pp, gg = ua + h * ku, pa + h * kp, ga + h * kg
                        else:
                            uu, pp, gg = ua + 0.5 * h * ku, pa + 0.5 * h * kp, ga + 0.5 * h * kg
                        cgs = math.cos(gg)
                        uu = max(uu, 1e-9)
                        kx = vtx + uu * cgs * math.cos(pp)
                        ky = vty + uu * cgs * math.sin(pp)
                        kz = vtz + uu * math.sin(gg)
                        ku = a_t
                        kp = a_h / (uu * max(cgs, _COS_FLOOR))
                        kg = a_v / uu
                        wgt = 1.0 if (stage == 0 or stage == 3) else 2.0
                        if stage == 0:
                            i1, i2, i3, i4, i5, i6 = kx, ky, kz, ku, kp, kg
                        else:
                            i1, i2, i3 = i1 + wgt * kx, i2 + wgt * ky, i3 + wgt * kz
                            i4, i5, i6 = i4 + wgt * ku, i5 + wgt * kp, i6 + wgt * kg
                    x, y, z = x + h / 6.0 * i1, y + h / 6.0 * i2, z + h / 6.0 * i3
                    U, upsi, ugam = max(U + h / 6.0 * i4, 0.0), upsi + h / 6.0 * i5, ugam + h / 6.0 * i6
                    cgn = math.cos(ugam)
                    rvx, rvy = vtx + U * cgn * math.cos(upsi), vty + U * cgn * math.sin(upsi)
                    rvz = vtz + U * math.sin(ugam)
                k += 1
                j += 1
                w = t[j] - t[j - 1]
                path += math.sqrt((x - px) ** 2 + (y - py) ** 2 + (z - pz) ** 2)
                px, py, pz = x, y, z
                if mode != prev_mode:
                    switches += 1
                prev_mode = mode
            else:
                w = 0.0
            # ---- the sample's figures (metrics.summarize) ----
            time_total += w
            if mode == 1:
                time_avoid += w
                if plane_now == _HORIZONTAL:
                    time_h += w
                elif plane_now == _VERTICAL:
                    time_v += w
                if np.isnan(first_avoid):
                    first_avoid = t[j]
                if a_mag > max_a_avoid:
                    max_a_avoid = a_mag
            if a_mag > max_a:
                max_a = a_mag
            sx = ip[j, 0] - x
            sy = ip[j, 1] - y
            sz = ip[j, 2] - z
            s2 = sx * sx + sy * sy
            rel[j, 0], rel[j, 1], rel[j, 2] = sx, sy, sz
            if s2 < min_s2:
                min_s2 = s2
            q = s2 + sz * sz
            if q < min_q:
                min_q = q
            if abs(sz) < nmac_v and s2 <= nmac_h * nmac_h * GUARD and hypot(sx, sy) < nmac_h:
                nmac = 1.0
            wvx = iv[j, 0] - rvx
            wvy = iv[j, 1] - rvy
            if abs(sz) <= zthr1:
                lost = s2 <= dmod1 * dmod1
                sv = sx * wvx + sy * wvy
                if not lost and sv < 0.0 and dmod1 * dmod1 - s2 >= taumod1 * sv * GUARD:
                    tau_m = (dmod1 * dmod1 - s2) / sv
                    if tau_m >= 0.0 and tau_m <= taumod1:
                        v2 = wvx * wvx + wvy * wvy
                        tcp = -sv / v2 if v2 > 0.0 else 0.0
                        hx_, hy_ = sx + wvx * tcp, sy + wvy * tcp
                        lost = hx_ * hx_ + hy_ * hy_ <= hmdstar1 * hmdstar1 * GUARD and hypot(hx_, hy_) <= hmdstar1
                if lost:
                    if lost1 == 0.0:
                        t1 = t[j]
                    lost1 = 1.0
                    time1 += w
            if abs(sz) <= zthr2 and s2 <= dmod2 * dmod2:
                if lost2 == 0.0:
                    t2 = t[j]
                lost2 = 1.0
                time2 += w
            ex, ey = x - x0, y - y0
            if length > 0.0:
                lat_num = abs(lx * ey - ly * ex)
                if lat_num > max_lat_num:
                    max_lat_num = lat_num
                frac = min(max(((ex * lx + ey * ly) / length) / length, 0.0), 1.0)
                vert = abs(z - (z0 + frac * (gz - z0)))
            else:
                lat = hypot(ex, ey)
                if lat > max_lat:
                    max_lat = lat
                vert = abs(z - (z0 + 0.0 * (gz - z0)))
            if vert > max_vert:
                max_vert = vert
            if j > 0 and near_goal:
                ddx, ddy, ddz = x - gx, y - gy, z - gz
                if ddx * ddx + ddy * ddy + ddz * ddz <= goal_r2:
                    goal = 1.0
                    break
        if goal > 0.0:
            break
        if kind == 0 and straight:  # the heading turns by the whole block at its end
            upsi += n * kl * h
        # PointMass.velocity: the state the law sees next
        cgn = math.cos(ugam)
        vx = vtx + U * cgn * math.cos(upsi)
        vy = vty + U * cgn * math.sin(upsi)
        vz = vtz + U * math.sin(ugam)
    min_dh, min_norm, t_min_norm, min_range, t_cpa, hmd, vmd = exact_minima(rel, j, t, min_s2, min_q, r_norm)
    if params[_B.norm_3d] > 0.0:
        min_norm, t_min_norm = _cylinder_minimum(rel, j, t, r_norm, params[_B.safety_half_height])
    if length > 0.0:
        max_lat = max_lat_num / length
        along = ((x - x0) * lx + (y - y0) * ly) / length
    out[OUT_AT.samples] = j + 1
    out[OUT_AT.goal] = goal
    out[OUT_AT.t_end] = t[j]
    out[OUT_AT.x_end], out[OUT_AT.y_end], out[OUT_AT.z_end] = x, y, z
    out[OUT_AT.min_range], out[OUT_AT.t_cpa], out[OUT_AT.hmd], out[OUT_AT.vmd] = min_range, t_cpa, hmd, vmd
    out[OUT_AT.min_dh], out[OUT_AT.min_norm] = min_dh, min_norm
    out[OUT_AT.t_min_norm], out[OUT_AT.nmac] = t_min_norm, nmac
    out[OUT_AT.lowc_do365], out[OUT_AT.t_first_do365], out[OUT_AT.time_do365] = lost1, t1, time1
    out[OUT_AT.lowc_f3442], out[OUT_AT.t_first_f3442], out[OUT_AT.time_f3442] = lost2, t2, time2
    out[OUT_AT.time_avoid], out[OUT_AT.t_first_avoid] = time_avoid, first_avoid
    out[OUT_AT.max_a], out[OUT_AT.max_a_avoid] = max_a, max_a_avoid
    out[OUT_AT.switches], out[OUT_AT.max_lat] = switches, max_lat
    out[OUT_AT.max_vert], out[OUT_AT.path] = max_vert, path
    out[OUT_AT.time_total], out[OUT_AT.along_end], out[OUT_AT.v0], out[OUT_AT.triggered] = time_total, along, v0, 0.0
    out[N_OUT], out[N_OUT + 1] = time_h, time_v
    return out
