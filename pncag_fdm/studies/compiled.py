"""Compiled point-mass flights for campaigns: the 2D law and the unequipped baseline, flown and scored in one loop.

A campaign on the point-mass model flies the same small problem 10^5 times: one ownship, one intruder,
perfect information, the 2D law (Section 2) or navigation only. :func:`fly` flies such a flight in a
loop compiled by numba and returns the row :func:`pncag_fdm.evaluation.metrics.summary_row` gives for
:func:`pncag_fdm.sim.loop.run` on the same scenario, computed in the same loop with no trajectory kept.

Why numba: the law is scalar control flow (mode switching, the avoidance side, the escape inside the
circle, the arc or the straight step of the model) that numpy over a batch of encounters would have to
mask at every one of 20,000 steps; compiled, the loop keeps the shape of the scalar code it mirrors and
runs at the speed of C on one core, and a campaign spreads its encounters over processes.

This is a second implementation of :class:`pncag_fdm.guidance.law.PNCAG` (2D, one intruder),
:class:`pncag_fdm.dynamics.point_mass.PointMass` (level turns), the simulation loop and the metrics
(:mod:`pncag_fdm.evaluation.metrics`). It mirrors them operation for operation, and
``tests/studies/test_compiled.py`` flies a thousand random encounters both ways and demands the same summaries
to 1e-9. What it does not cover
(:func:`unsupported` says why for a scenario) flies on the scalar path.
"""

from __future__ import annotations

import math

import numpy as np
from llvmlite import ir
from numba import njit
from numba.core import cgutils, types
from numba.extending import intrinsic

from ..evaluation.metrics import DO365, F3442, NMAC_HORIZONTAL_M, NMAC_VERTICAL_M

__all__ = ["fly", "fly_laws", "unsupported"]

_COS_FLOOR = 1e-9
_GUARD = 1.0 + 1e-9
_MISS_MARGIN = 1.0 + 1e-6
_TWO_PI = 2.0 * math.pi

# the kernel's output vector
_OUT = (
    "samples", "goal", "t_end", "x_end", "y_end", "z_end", "min_range", "t_cpa", "hmd", "vmd", "min_dh",
    "min_norm", "t_min_norm", "nmac", "lowc_do365", "t_first_do365", "time_do365", "lowc_f3442", "t_first_f3442",
    "time_f3442", "time_avoid", "t_first_avoid", "max_a", "max_a_avoid", "switches", "max_lat", "max_vert", "path",
    "time_total", "along_end", "v0", "triggered",
)  # fmt: skip
_I = {name: i for i, name in enumerate(_OUT)}


def unsupported(scenario, avoidance: str, sensor: str | None) -> str | None:
    """Why ``scenario`` cannot be flown by :func:`fly` (``None``: it can)."""
    from ..scenarios.intruders import Intruder, TrajectoryIntruder

    g = scenario.guidance
    if avoidance not in ("none", "pncag"):
        return f"avoidance {avoidance!r}"
    if g.law != "2d":
        return "the 3D law"
    if (sensor or (scenario.sensors.source if scenario.sensors else "truth")) != "truth":
        return "tracked intruders"
    if len(scenario.intruders) != 1:
        return "not one intruder"
    if not isinstance(scenario.intruders[0], Intruder | TrajectoryIntruder):
        return "an intruder of another kind"
    if scenario.ownship.gamma_rad != 0.0 or scenario.ownship.speed_mps <= 0.0:
        return "a climbing or resting ownship"
    return None


def fly(scenario, avoidance: str, *, seed: int = 0, spawn_key: tuple[int, ...] = ()) -> dict:
    """The summary row of ``scenario`` flown on the point-mass model with ``avoidance`` (see the module).

    ``seed`` and ``spawn_key`` are recorded as :func:`pncag_fdm.sim.loop.run` records them (perfect
    information draws no random number).
    """
    return fly_laws(scenario, (avoidance,), seed=seed, spawn_key=spawn_key)[0]


def fly_laws(scenario, laws, *, seed: int = 0, spawn_key: tuple[int, ...] = ()) -> list[dict]:
    """:func:`fly` for each of ``laws`` on the same scenario (the intruder's track evaluated once)."""
    from ..evaluation.metrics import flatten_summary
    from ..scenarios.intruders import Intruder

    for avoidance in laws:
        why = unsupported(scenario, avoidance, "truth")
        if why is not None:
            raise ValueError(f"the compiled point-mass path does not fly {why}")
    g = scenario.guidance
    own = scenario.ownship
    dt = float(scenario.dt_s)
    per_update = max(1, round(1.0 / (scenario.rate_hz * dt)))
    total = math.ceil(scenario.duration_s / dt - 1e-9)
    steps = np.full(total + 1, dt)
    steps[0] = 0.0
    t = np.cumsum(steps)  # sequential sums: the model's t += dt, to the bit
    intr = scenario.intruders[0]
    if isinstance(intr, Intruder) and intr.turn_rate_rad_s == 0.0:
        # straight: the kernel computes Intruder.track's p + t v itself, the same operations
        line = np.array([1.0, *intr.position_m, *intr.velocity_mps, 0.0])
        ip = iv = np.empty((0, 3))
    else:
        line = np.zeros(8)
        if isinstance(intr, Intruder):  # turning
            line[:] = (2.0, *intr.position_m, intr.speed_mps, intr.psi_rad, intr.gamma_rad, intr.turn_rate_rad_s)
        ip, iv = (np.ascontiguousarray(a) for a in intr.track(t))

    def kernel(avoidance: str, probe: bool) -> dict:
        params = np.array(
            [
                dt, float(total), float(per_update), *own.position_m, own.speed_mps, own.psi_rad, *scenario.wind_mps,
                *own.goal_m, scenario.goal_radius_m, 1.0 if avoidance == "pncag" else 0.0, g.navigation_constant,
                g.safety_radius_m, g.navigation_gain, g.tie_tolerance_rad, g.lookahead_s, g.max_accel_mps2,
                1.0 if probe else 0.0,
            ],
            dtype=float,
        )  # fmt: skip
        out = _kernel(params, t, ip, iv, line, _WC)
        return {name: float(out[i]) for name, i in _I.items()}

    flown: dict[str, dict] = {}
    if "none" in laws:
        # the unequipped flight also asks, at every update, whether the law would leave navigation there:
        # if it never would, the equipped flight is this flight, to the bit (the same commands from the
        # same states), and is not flown again
        flown["none"] = kernel("none", "pncag" in laws)
        if "pncag" in laws and flown["none"]["triggered"] == 0.0:
            flown["pncag"] = flown["none"]
    rows = []
    for avoidance in laws:
        o = flown[avoidance] if avoidance in flown else kernel(avoidance, False)
        summary = _summary(scenario, avoidance, o)
        summary.update(information="truth", seed=int(seed), spawn_key=[int(k) for k in spawn_key])
        rows.append(flatten_summary(summary))
    return rows


#: the well-clear definitions' numbers, in the kernel's order
_WC = np.array([DO365.dmod_m, DO365.zthr_m, DO365.hmd_star_m, DO365.taumod_s, F3442.dmod_m, F3442.zthr_m])


def _opt(x: float) -> float | None:
    return None if math.isnan(x) else x


def _summary(scenario, avoidance: str, o: dict) -> dict:
    """The nested summary of :func:`pncag_fdm.evaluation.metrics.summarize`, from the kernel's figures."""
    g = scenario.guidance
    own = scenario.ownship
    goal = own.goal_m
    t_cpa = o["t_cpa"]
    first_avoid = _opt(o["t_first_avoid"])
    well_clear = {}
    for name in ("do365", "f3442"):
        lost = o[f"lowc_{name}"] > 0.0
        well_clear.update(
            {
                f"lowc_{name}": lost,
                f"t_first_lowc_{name}_s": o[f"t_first_{name}"] if lost else None,
                f"time_in_lowc_{name}_s": o[f"time_{name}"],
            }
        )
    per = {
        "name": scenario.intruders[0].name,
        "track_position_error_at_cpa_m": None,
        "track_velocity_error_at_cpa_mps": None,
        "min_range_m": o["min_range"],
        "t_cpa_s": t_cpa,
        "min_horizontal_range_m": o["min_dh"],
        "vertical_separation_at_cpa_m": o["vmd"],
        "hmd_m": o["hmd"],
        "vmd_m": o["vmd"],
        "min_normalized_separation": o["min_norm"],
        "t_min_normalized_separation_s": o["t_min_norm"],
        "time_as_threat_s": o["time_avoid"],
        "tracks": None,
        "first_track_time_s": 0.0,
        "time_tracked_s": o["time_total"],
        "time_to_cpa_at_first_track_s": t_cpa,
        "time_to_cpa_at_first_avoidance_s": None if first_avoid is None else t_cpa - first_avoid,
        "nmac": o["nmac"] > 0.0,
        **well_clear,
    }
    x0, y0, _ = own.position_m
    length = math.hypot(goal[0] - x0, goal[1] - y0)
    end = "goal" if o["goal"] > 0.0 else "duration"
    summary = {
        "scenario": scenario.name,
        "model": "point-mass",
        "law": g.law,
        "safety_radius_m": g.safety_radius_m,
        "safety_half_height_m": g.safety_half_height_m,
        "origin_lat_deg": scenario.origin_lat_deg,
        "origin_lon_deg": scenario.origin_lon_deg,
        "goal_m": list(goal),
        "start_m": list(own.position_m),
        "end_reason": end,
        "flight_time_s": o["t_end"],
        "reached_goal": end == "goal",
        "goal_miss_m": math.dist((o["x_end"], o["y_end"], o["z_end"]), goal),
        "min_range_m": o["min_range"],
        "min_horizontal_range_m": o["min_dh"],
        "min_normalized_separation": o["min_norm"],
        "t_cpa_s": t_cpa,
        "hmd_m": o["hmd"],
        "vmd_m": o["vmd"],
        "nmac": per["nmac"],
        "max_accel_cmd_mps2": o["max_a"],
        "max_accel_cmd_avoidance_mps2": o["max_a_avoid"],
        "mode_switches": int(o["switches"]),
        "time_in_avoidance_s": o["time_avoid"],
        "time_avoiding_horizontally_s": o["time_avoid"],
        "time_avoiding_vertically_s": 0.0,
        "max_lateral_deviation_m": o["max_lat"],
        "max_vertical_deviation_m": o["max_vert"],
        "path_length_m": o["path"],
        "goal_delay_s": o["t_end"] - o["along_end"] / o["v0"] if length > 0.0 and o["v0"] > 0.0 else None,
        "intruders": [per],
    }
    summary.update(well_clear)  # one intruder: the union of the losses is its own
    summary["avoidance"] = avoidance
    return summary


@intrinsic
def _fma(typingctx, a, b, c):
    """``a * b + c`` with one rounding (LLVM's fma: the instruction, or the C library's exact one)."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(ir.DoubleType(), [ir.DoubleType()] * 3)
        return builder.call(cgutils.get_or_insert_function(builder.module, fnty, "llvm.fma.f64"), args)

    return sig, codegen


@intrinsic
def _bits(typingctx, x):
    """The IEEE 754 bits of a float64, as an int64."""

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return types.int64(types.float64), codegen


@intrinsic
def _from_bits(typingctx, n):
    """The float64 of IEEE 754 bits given as an int64."""

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return types.float64(types.int64), codegen


@njit(cache=True, inline="always")
def _hypot(a, b):
    """``math.hypot`` to the bit: CPython's algorithm (a sum of squares scaled by a power of two, with exact
    products and a differential correction), since the platform's ``hypot``, which numba calls, rounds
    otherwise in about one case in a hundred and the law's mode switches can turn such a difference into a
    different flight. The products' errors come from a fused multiply-add, the scale from the exponent's bits."""
    x = abs(a)
    y = abs(b)
    if y == 0.0:  # one coordinate zero: the other, exactly (as CPython's)
        return x
    if x == 0.0:
        return y
    mx = max(x, y)
    if math.isinf(mx):
        return mx
    if math.isnan(x) or math.isnan(y):
        return math.nan
    e = ((_bits(mx) >> 52) & 0x7FF) - 1022  # frexp's exponent of a normal number
    if e < -1021:  # subnormal: outside any flight's numbers
        return math.sqrt(x * x + y * y)
    scale = _from_bits((1023 - e) << 52) if e < 1023 else math.ldexp(1.0, -e)  # 2 ** -e
    csum = 1.0
    f1 = 0.0
    f2 = 0.0
    for v in (x * scale, y * scale):
        hi = v * v
        s = csum + hi
        f2 += (csum - s) + hi
        csum = s
        f1 += _fma(v, v, -hi)
    h = math.sqrt(csum - 1.0 + (f1 + f2))
    hi = -h * h
    lo = _fma(-h, h, -hi)
    s = csum + hi
    f2 += (csum - s) + hi
    csum = s
    f1 += lo
    h += (csum - 1.0 + (f1 + f2)) / (2.0 * h)
    return h / scale


@njit(cache=True, inline="always")
def _wrap(a):
    """``wrap_pi`` of a number: IEEE remainder by 2 pi (exact), then (-pi, pi]."""
    w = np.fmod(a, _TWO_PI)
    if w > math.pi:
        w -= _TWO_PI
    elif w < -math.pi:
        w += _TWO_PI
    return math.pi if w <= -math.pi else w


@njit(cache=True, error_model="numpy")
def _kernel(params, t, ip, iv, line, wc):  # compiled; tested against the scalar path
    # a turning intruder: the law sees Intruder.state_at (math), the figures Intruder.track (numpy), as on
    # the scalar path
    turning = line[0] == 2.0
    t_psi, t_w = line[5], line[7]
    t_vh = line[4] * math.cos(line[6])
    t_vz = line[4] * math.sin(line[6])
    t_r = t_vh / t_w if turning else 0.0
    if line[0] == 1.0:  # a straight intruder: its track here
        ip = np.empty((t.size, 3))
        iv = np.empty((t.size, 3))
        for jj in range(t.size):
            for c in range(3):
                ip[jj, c] = line[1 + c] + t[jj] * line[4 + c]
                iv[jj, c] = line[4 + c]
    h = params[0]
    total = int(params[1])
    per_update = int(params[2])
    x, y, z = params[3], params[4], params[5]
    speed, psi0 = params[6], params[7]
    wx, wy, wz = params[8], params[9], params[10]
    gx, gy, gz = params[11], params[12], params[13]
    goal_r = params[14]
    goal_r2 = goal_r * goal_r
    equipped = params[15] > 0.0
    nav_n, rp, gain, tie, lookahead, amax = params[16], params[17], params[18], params[19], params[20], params[21]
    dmod1, zthr1, hmdstar1, taumod1, dmod2, zthr2 = wc[0], wc[1], wc[2], wc[3], wc[4], wc[5]
    nmac_h, nmac_v = NMAC_HORIZONTAL_M, NMAC_VERTICAL_M
    # the model's state (PointMass.reset): the reference frame is the air mass
    vtx, vty, vtz = wx, wy, wz
    U = speed
    upsi = psi0
    ugam = 0.0
    # course of the deviations
    x0, y0, z0 = x, y, z
    lx, ly = gx - x0, gy - y0
    length = _hypot(lx, ly)
    # the last reference velocity and its polar form (NaN: none yet)
    m_ux = m_uy = m_uz = np.nan
    m_uxy = m_un = m_psi = m_gam = m_cg = m_sg = m_c0 = m_s0 = 0.0
    # the law's memory
    threat = -1
    side = 0
    # figures
    out = np.full(32, np.nan)
    probe = params[22] > 0.0
    triggered = 0.0
    min_range = np.inf
    t_cpa = hmd = vmd = 0.0
    min_dh = np.inf
    min_norm = np.inf
    t_min_norm = 0.0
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
    along = 0.0
    goal = 0.0
    # the initial sample's velocity
    cg = math.cos(ugam)
    vx = vtx + U * cg * math.cos(upsi)
    vy = vty + U * cg * math.sin(upsi)
    vz = vtz + U * math.sin(ugam)
    v0 = _hypot(vx, vy)
    j = 0  # sample index
    k = 0  # steps flown
    prev_mode = -1
    px, py, pz = x, y, z
    while k < total:
        # ---- the law (PNCAG._step, 2D, one intruder on perfect information) ----
        # each figure is computed only where the scalar law uses it, by the same operations
        if turning:  # Intruder.state_at, the same operations (math's sine and cosine, not numpy's)
            tj = t[j]
            psi_t = t_psi + t_w * tj
            lpx = line[1] + t_r * (math.sin(psi_t) - math.sin(t_psi))
            lpy = line[2] - t_r * (math.cos(psi_t) - math.cos(t_psi))
            ivx, ivy, ivz = t_vh * math.cos(psi_t), t_vh * math.sin(psi_t), t_vz
        else:
            lpx, lpy = ip[j, 0], ip[j, 1]
            ivx, ivy, ivz = iv[j, 0], iv[j, 1], iv[j, 2]
        mode = 0
        a_h = 0.0
        ux, uy, uz = vx, vy, vz
        if equipped or probe:
            rx = lpx - x
            ry = lpy - y
            vrx = vx - ivx
            vry = vy - ivy
            rng = _hypot(rx, ry)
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
                    hit = abs(_wrap(psi_rel - phi)) < math.asin(rp / rng)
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
                vrel = _hypot(vrx, vry)
                if side == 0:
                    rb = _wrap(psi_rel - phi)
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
                else:
                    err = _wrap(phi + math.pi - psi_rel)
                    if abs(abs(err) - math.pi) < 1e-9:
                        err = side * math.pi
                    a_h = nav_n * vrel * vrel * err / rp
                ux, uy, uz = vx - ivx, vy - ivy, vz - ivz
        # the reference velocity's polar form, computed again only when it changed (a straight block in
        # navigation often leaves the velocity unchanged to the bit): the same inputs, the same outputs
        if ux != m_ux or uy != m_uy or uz != m_uz:
            m_ux, m_uy, m_uz = ux, uy, uz
            m_uxy = _hypot(ux, uy)
            m_un = _hypot(m_uxy, uz)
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
        if mag > amax:
            a_h = a_h * (amax / mag)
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
            if abs(sz) < nmac_v and s2 <= nmac_h * nmac_h * _GUARD and _hypot(sx, sy) < nmac_h:
                nmac = 1.0
            rvx = iv[j, 0] - vx
            rvy = iv[j, 1] - vy
            # DO-365: horizontal cylinder or modified tau with HMD, within ZTHR
            if abs(sz) <= zthr1:
                lost = s2 <= dmod1 * dmod1
                sv = sx * rvx + sy * rvy
                # tau <= TAUMOD only if the numerator is at least TAUMOD sv (sv < 0), checked with a margin
                # before the division
                if not lost and sv < 0.0 and dmod1 * dmod1 - s2 >= taumod1 * sv * _GUARD:
                    tau = (dmod1 * dmod1 - s2) / sv
                    if tau >= 0.0 and tau <= taumod1:
                        v2 = rvx * rvx + rvy * rvy
                        tcp = -sv / v2 if v2 > 0.0 else 0.0
                        hx, hy = sx + rvx * tcp, sy + rvy * tcp
                        lost = hx * hx + hy * hy <= hmdstar1 * hmdstar1 * _GUARD and _hypot(hx, hy) <= hmdstar1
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
                lat = _hypot(ex, ey)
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
    for jj in range(j + 1):  # the exact minima, first of equals as numpy's argmin
        sx, sy, sz = rel[jj, 0], rel[jj, 1], rel[jj, 2]
        s2 = sx * sx + sy * sy
        near_h = s2 <= min_s2 * _GUARD
        near_r = s2 + sz * sz <= min_q * _GUARD
        if near_h or near_r:
            dh = _hypot(sx, sy)
            if near_h:
                if dh < min_dh:
                    min_dh = dh
                nr = dh / rp
                if nr < min_norm:
                    min_norm, t_min_norm = nr, t[jj]
            if near_r:
                rg = _hypot(dh, sz)
                if rg < min_range:
                    min_range, t_cpa, hmd, vmd = rg, t[jj], dh, abs(sz)
    if length > 0.0:
        max_lat = max_lat_num / length
        along = ((x - x0) * lx + (y - y0) * ly) / length
    out[0] = j + 1
    out[1] = goal
    out[2] = t[j]
    out[3], out[4], out[5] = x, y, z
    out[6], out[7], out[8], out[9] = min_range, t_cpa, hmd, vmd
    out[10], out[11], out[12], out[13] = min_dh, min_norm, t_min_norm, nmac
    out[14], out[15], out[16] = lost1, t1, time1
    out[17], out[18], out[19] = lost2, t2, time2
    out[20], out[21], out[22], out[23] = time_avoid, first_avoid, max_a, max_a_avoid
    out[24], out[25], out[26], out[27] = switches, max_lat, max_vert, path
    out[28], out[29], out[30], out[31] = time_total, along, v0, triggered
    return out
