"""The 2D law's kernel: :class:`pncag_fdm.guidance.law.PNCAG` (2D, one intruder) and the unequipped ownship
on the point mass's level turns, flown and scored in one loop (see :mod:`pncag_fdm.studies.compiled`).

On perfect information the law is written into the loop; on tracks the loop asks the compiled radar
source (:func:`.tracked.source_step`) at each guidance update and flies :func:`.aware.step_pncag` on its
estimates, recording the evaluation's association of the tracks with the intruder."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ...core.standards import NMAC_HORIZONTAL_M, NMAC_VERTICAL_M
from ...guidance.pncag2d import HORIZON_FLOOR
from .aware import step_pncag
from .common import GUARD, LINE_AT, N_OUT, OUT_AT, STRAIGHT, TURNING, WC_AT, exact_minima, hypot, slots, wrap
from .tracked import MAX_SLOTS, ask_and_associate

_COS_FLOOR = 1e-9
_MISS_MARGIN = 1.0 + 1e-6

#: the kernel's parameter vector, by name (:func:`~pncag_fdm.studies.compiled.fly_laws` fills it by name, the
#: kernel reads ``_P.<name>``)
PARAMS = (
    "dt", "total", "per_update", "x", "y", "z", "speed", "psi", "wind_x", "wind_y", "wind_z", "goal_x", "goal_y",
    "goal_z", "goal_radius", "equipped", "navigation_constant", "safety_radius", "navigation_gain", "tie_tolerance",
    "lookahead", "max_accel", "probe", "protected_radius", "horizon", "one_sided",
)  # fmt: skip
_P = slots(PARAMS)


@njit(cache=True, error_model="numpy")
def kernel(params, t, ip, iv, line, wc, up, lp, mem, src, rngs, rec):  # compiled; tested against the scalar path
    # on tracks: ``rngs`` the source's generators (radar, ADS-B; None: perfect information), ``src`` its arrays
    # (tracked.RadarSourceState), ``up`` and ``lp`` the law's parameters on tracks (aware.UPARAMS, LAW_PARAMS),
    # ``mem`` its memory, ``rec`` a row per guidance update: t, sample, the associated slot, its estimate's p, v
    # a turning intruder: the law sees Intruder.state_at (math), the figures Intruder.track (numpy), as on
    # the scalar path
    turning = line[LINE_AT.kind] == TURNING
    t_psi, t_w = line[LINE_AT.b], line[LINE_AT.turn_rate]  # heading, turn rate
    t_vh = line[LINE_AT.a] * math.cos(line[LINE_AT.c])  # speed, flight-path angle
    t_vz = line[LINE_AT.a] * math.sin(line[LINE_AT.c])
    t_r = t_vh / t_w if turning else 0.0
    if line[LINE_AT.kind] == STRAIGHT:  # a straight intruder (position; velocity in a, b, c): its track here
        ip = np.empty((t.size, 3))
        iv = np.empty((t.size, 3))
        for jj in range(t.size):
            for c in range(3):
                ip[jj, c] = line[LINE_AT.x + c] + t[jj] * line[LINE_AT.a + c]
                iv[jj, c] = line[LINE_AT.a + c]
    h = params[_P.dt]
    total = int(params[_P.total])
    per_update = int(params[_P.per_update])
    x, y, z = params[_P.x], params[_P.y], params[_P.z]
    speed, psi0 = params[_P.speed], params[_P.psi]
    wx, wy, wz = params[_P.wind_x], params[_P.wind_y], params[_P.wind_z]
    gx, gy, gz = params[_P.goal_x], params[_P.goal_y], params[_P.goal_z]
    goal_r = params[_P.goal_radius]
    goal_r2 = goal_r * goal_r
    equipped = params[_P.equipped] > 0.0
    # the law's circle (R_p, or the well-clear region's radius) and the figures' R_p
    nav_n, rp, gain = params[_P.navigation_constant], params[_P.protected_radius], params[_P.navigation_gain]
    r_norm, horizon = params[_P.safety_radius], params[_P.horizon]
    tie, lookahead, amax = params[_P.tie_tolerance], params[_P.lookahead], params[_P.max_accel]
    one_sided = params[_P.one_sided] > 0.0
    dmod1, zthr1, hmdstar1, taumod1 = wc[WC_AT.dmod1], wc[WC_AT.zthr1], wc[WC_AT.hmdstar1], wc[WC_AT.taumod1]
    dmod2, zthr2 = wc[WC_AT.dmod2], wc[WC_AT.zthr2]
    nmac_h, nmac_v = NMAC_HORIZONTAL_M, NMAC_VERTICAL_M
    # the model's state (PointMass.reset): the reference frame is the air mass
    vtx, vty, vtz = wx, wy, wz
    U = speed
    upsi = psi0
    ugam = 0.0
    # course of the deviations
    x0, y0, z0 = x, y, z
    lx, ly = gx - x0, gy - y0
    length = hypot(lx, ly)
    # the last reference velocity and its polar form (NaN: none yet)
    m_ux = m_uy = m_uz = np.nan
    m_uxy = m_un = m_psi = m_gam = m_cg = m_sg = m_c0 = m_s0 = 0.0
    # the law's memory
    threat = -1
    side = 0
    # figures
    out = np.full(N_OUT, np.nan)
    probe = params[_P.probe] > 0.0
    triggered = 0.0
    nmac = 0.0
    lost1 = lost2 = 0.0
    t1 = t2 = np.nan
    time1 = time2 = 0.0
    time_avoid = 0.0
    first_avoid = np.nan
    max_a = 0.0
    max_a_avoid = 0.0
    switches = 0
    max_lat = 0.0
    max_lat_num = 0.0
    min_s2 = np.inf
    min_q = np.inf
    rel = np.empty((t.size, 3))
    level = gz == z0
    max_vert = 0.0
    path = 0.0
    time_total = 0.0
    along = np.nan  # the progress along the course at the end (none without a course)
    goal = 0.0
    # the initial sample's velocity
    cg = math.cos(ugam)
    vx = vtx + U * cg * math.cos(upsi)
    vy = vty + U * cg * math.sin(upsi)
    vz = vtz + U * math.sin(ugam)
    v0 = hypot(vx, vy)
    j = 0  # sample index
    k = 0  # steps flown
    prev_mode = -1
    px, py, pz = x, y, z
    seen = np.zeros((0, 45))
    if rngs is not None:  # on perfect information (None) numba compiles the kernel without this branch
        seen = np.zeros((MAX_SLOTS, 45))
    coast = np.zeros(45)
    own_p, own_v, int_p, int_v = np.empty(3), np.empty(3), np.empty(3), np.empty(3)
    s_cfg, s_run, s_stubs, s_base = src[0], src[1], src[8], src[10]  # the source's quiet updates read these
    n_up = np.int64(0)  # np.int64, np.bool_: typed as the callee's arguments at once (see .tracked)
    horizontal = np.bool_(True)  # the association's distance: horizontal, the 2D law's view
    covariance = np.bool_(True)  # the law reads the estimates' covariances at every update
    while k < total:
        # ---- the law (PNCAG._step, 2D, one intruder on perfect information) ----
        # each figure is computed only where the scalar law uses it, by the same operations
        if turning:  # Intruder.state_at, the same operations (math's sine and cosine, not numpy's)
            tj = t[j]
            psi_t = t_psi + t_w * tj
            lpx = line[LINE_AT.x] + t_r * (math.sin(psi_t) - math.sin(t_psi))
            lpy = line[LINE_AT.y] - t_r * (math.cos(psi_t) - math.cos(t_psi))
            ivx, ivy, ivz = t_vh * math.cos(psi_t), t_vh * math.sin(psi_t), t_vz
        else:
            lpx, lpy = ip[j, 0], ip[j, 1]
            ivx, ivy, ivz = iv[j, 0], iv[j, 1], iv[j, 2]
        mode = 0
        a_h = 0.0
        ux, uy, uz = vx, vy, vz
        limit = amax
        if rngs is not None:  # the radar source at this update (sim.loop.simulate), then PNCAG.step on its slots
            if turning:
                int_p[0], int_p[1], int_p[2] = lpx, lpy, line[LINE_AT.z] + t_vz * t[j]
                int_v[0], int_v[1], int_v[2] = ivx, ivy, ivz
            else:
                for c in range(3):
                    int_p[c], int_v[c] = ip[j, c], iv[j, c]
            own_p[0], own_p[1], own_p[2] = x, y, z
            own_v[0], own_v[1], own_v[2] = vx, vy, vz
            rec[n_up, 1] = j  # the evaluation's association, horizontally (the 2D law's view)
            nslot = ask_and_associate(src, s_cfg, s_run, s_stubs, s_base, rngs, t[j], own_p, own_v, int_p, int_v,
                                      seen, rec, n_up, horizontal, covariance)  # fmt: skip
            n_up += 1
            mode, a_h, _, ux, uy, uz, _, limit = step_pncag(up, lp, mem, seen, nslot, coast, t[j], x, y, z, vx, vy, vz)
        elif equipped or probe:
            rx = lpx - x
            ry = lpy - y
            vrx = vx - ivx
            vry = vy - ivy
            rng = hypot(rx, ry)
            ok = rng != 0.0
            rdot = 0.0
            if ok:
                rdot = -(rx * vrx + ry * vry) / rng
            if threat == 0 and ((not ok) or (rdot >= 0.0 and rng >= rp)):
                threat = -1
                side = 0
            angles = False
            phi = psi_rel = 0.0
            if threat == -1 and ok and rdot < 0.0:
                hit = rng <= rp
                # |angle(v_rel, r)| < asin(R_p / R_T) while closing is cross(r, v_rel) < R_p |v_rel|: where the
                # squares say no with a margin far beyond the angles' rounding, the angles are not needed
                cross = rx * vry - ry * vrx
                miss = cross * cross > rp * rp * (vrx * vrx + vry * vry) * _MISS_MARGIN
                if not hit and not miss:
                    phi = math.atan2(ry, rx)
                    psi_rel = math.atan2(vry, vrx)
                    angles = True
                    hit = abs(wrap(psi_rel - phi)) < math.asin(rp / rng)
                if hit:
                    cu2 = vrx * vrx + vry * vry
                    closing = rx * vrx + ry * vry
                    tc = np.inf if (cu2 == 0.0 or closing <= 0.0) else closing / cu2
                    if tc <= lookahead:
                        threat = 0
                        side = 0
            if not equipped:  # probing: the law would leave navigation here; the flight flies on unequipped
                if threat == 0:
                    triggered = 1.0
                threat = -1
            if threat == 0:
                mode = 1
                if not angles and (side == 0 or rng <= rp):  # PN outside the circle needs no angle
                    phi = math.atan2(ry, rx)
                    psi_rel = math.atan2(vry, vrx)
                vrel = hypot(vrx, vry)
                if side == 0:
                    rb = wrap(psi_rel - phi)
                    if abs(rb) <= tie:
                        side = -1
                    else:
                        side = 1 if rb > 0.0 else -1
                if rng > rp:
                    lx_u, ly_u = rx / rng, ry / rng
                    los = (lx_u * -vry - ly_u * -vrx) / rng
                    tan_lam = rp / math.sqrt(rng * rng - rp * rp)
                    lam_dot = -(rdot / rng) * tan_lam
                    a_h = nav_n * vrel * (los + side * lam_dot)
                    if horizon > 0.0 and vrel != 0.0:  # pncag2d.well_clear_gain
                        t_go = math.sqrt(rng * rng - rp * rp) / vrel
                        a_h *= t_go / max(t_go - horizon, HORIZON_FLOOR * horizon)
                    if one_sided and side * a_h < 0.0:  # never back toward the intruder (PNCAGParams.one_sided)
                        if side * wrap(math.atan2(vry, vrx) - math.atan2(ry, rx)) >= math.asin(rp / rng):
                            a_h = 0.0
                else:
                    err = wrap(phi + math.pi - psi_rel)
                    if abs(abs(err) - math.pi) < 1e-9:
                        err = side * math.pi
                    a_h = nav_n * vrel * vrel * err / rp
                ux, uy, uz = vx - ivx, vy - ivy, vz - ivz
        # the reference velocity's polar form, computed again only when it changed (a straight block in
        # navigation often leaves the velocity unchanged to the bit): the same inputs, the same outputs
        if ux != m_ux or uy != m_uy or uz != m_uz:
            m_ux, m_uy, m_uz = ux, uy, uz
            m_uxy = hypot(ux, uy)
            m_un = hypot(m_uxy, uz)
            m_psi = math.atan2(uy, ux)
            if uz == 0.0 and m_uxy > 0.0:  # atan2(+-0, x > 0) is +-0, whose cosine is 1 and sine +-0
                m_gam, m_cg, m_sg = uz, 1.0, uz
            else:
                m_gam = math.atan2(uz, m_uxy)
                m_cg, m_sg = math.cos(m_gam), math.sin(m_gam)
            m_c0, m_s0 = math.cos(m_psi), math.sin(m_psi)
        uxy = m_uxy
        if mode == 0:  # navigation_accel, 2D (u is the ownship's velocity: |v_xy| is uxy)
            grx = gx - x
            gry = gy - y
            rxy2 = grx * grx + gry * gry
            if rxy2 == 0.0:
                a_h = 0.0
            else:
                sigma_dot = (grx * -vy - gry * -vx) / rxy2
                a_h = gain * uxy * sigma_dot
        mag = abs(a_h)
        if mag > limit:
            a_h = a_h * (limit / mag)
        # ---- the magnitude of the command's ENU vector (normal_accel_enu): |a_h| times a unit vector's norm,
        # |a_h| to rounding (a figure, not fed back)
        a_mag = abs(a_h)
        # ---- PointMass.set_command ----
        vtx, vty, vtz = vx - ux, vy - uy, vz - uz
        U = m_un
        upsi = m_psi
        cos_g, sin_g = m_cg, m_sg
        if U <= 0.0:
            kh = 0.0
            U = 0.0
        else:
            kh = a_h / U
        n = min(per_update, total - k)
        ucg = U * cos_g
        vz_new = vtz + U * sin_g
        dz = h * vz_new
        cgf = max(cos_g, _COS_FLOOR)
        kk = kh / cgf
        straight = abs(kk * h) < 1e-9
        r = 0.0 if straight else ucg / kk
        c0, s0 = m_c0, m_s0
        seg = 0.0
        if straight:
            sdx, sdy = h * (vtx + ucg * c0), h * (vty + ucg * s0)
            seg = math.sqrt(sdx * sdx + sdy * sdy + dz * dz)
        if j == 0:  # the initial sample carries the first command
            prev_mode = mode
        # the goal can only be reached in this block if it is within the distance flown (as the loop's gate)
        reach = goal_r + n * h * (abs(vx) + abs(vy) + abs(vz)) * 2.0
        near_goal = (x - gx) ** 2 + (y - gy) ** 2 + (z - gz) ** 2 <= reach * reach
        # ---- PointMass._advance_level_turn, one step at a time, each sample scored ----
        for it in range(n + (1 if j == 0 else 0)):
            if j > 0 or it > 0:
                if straight:
                    x += h * (vtx + ucg * c0)
                    y += h * (vty + ucg * s0)
                    vx, vy = vtx + ucg * c0, vty + ucg * s0
                else:
                    upsi += kk * h
                    c1, s1 = math.cos(upsi), math.sin(upsi)
                    x += h * vtx + r * (s1 - s0)
                    y += h * vty - r * (c1 - c0)
                    c0, s0 = c1, s1
                    vx, vy = vtx + ucg * c1, vty + ucg * s1
                z += dz
                vz = vz_new
                k += 1
                j += 1
                w = t[j] - t[j - 1]
                # the step's length: on a straight block the increments' (the same every step; the positions'
                # differences to rounding: a figure, not fed back)
                path += seg if straight else math.sqrt((x - px) ** 2 + (y - py) ** 2 + (z - pz) ** 2)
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
            # the minima by their squares here, by the exact (hypot) distances after the flight, on the
            # samples whose squares come within a margin far wider than hypot's rounding
            rel[j, 0], rel[j, 1], rel[j, 2] = sx, sy, sz
            if s2 < min_s2:
                min_s2 = s2
            q = s2 + sz * sz
            if q < min_q:
                min_q = q
            if abs(sz) < nmac_v and s2 <= nmac_h * nmac_h * GUARD and hypot(sx, sy) < nmac_h:
                nmac = 1.0
            rvx = iv[j, 0] - vx
            rvy = iv[j, 1] - vy
            # DO-365: horizontal cylinder or modified tau with HMD, within ZTHR
            if abs(sz) <= zthr1:
                lost = s2 <= dmod1 * dmod1
                sv = sx * rvx + sy * rvy
                # tau <= TAUMOD only if the numerator is at least TAUMOD sv (sv < 0), checked with a margin
                # before the division
                if not lost and sv < 0.0 and dmod1 * dmod1 - s2 >= taumod1 * sv * GUARD:
                    tau = (dmod1 * dmod1 - s2) / sv
                    if tau >= 0.0 and tau <= taumod1:
                        v2 = rvx * rvx + rvy * rvy
                        tcp = -sv / v2 if v2 > 0.0 else 0.0
                        hx, hy = sx + rvx * tcp, sy + rvy * tcp
                        lost = hx * hx + hy * hy <= hmdstar1 * hmdstar1 * GUARD and hypot(hx, hy) <= hmdstar1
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
                # max |lat| = max |numerator| / length: a correctly rounded division keeps the order
                lat_num = abs(lx * ey - ly * ex)
                if lat_num > max_lat_num:
                    max_lat_num = lat_num
                if level:  # frac * (gz - z0) is 0 exactly
                    vert = abs(z - z0)
                else:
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
        if straight:  # the heading turns by the whole block at its end (the model's first-order chord)
            upsi += n * kk * h
            vx = vtx + ucg * math.cos(upsi)
            vy = vty + ucg * math.sin(upsi)
    min_dh, min_norm, t_min_norm, min_range, t_cpa, hmd, vmd = exact_minima(rel, j, t, min_s2, min_q, r_norm)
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
    out[OUT_AT.time_total], out[OUT_AT.along_end] = time_total, along
    out[OUT_AT.v0], out[OUT_AT.triggered] = v0, triggered
    return out
