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

from ..core.standards import DO365, F3442, NMAC_HORIZONTAL_M, NMAC_VERTICAL_M
from ..guidance.pncag2d import HORIZON_FLOOR

__all__ = ["fly", "fly_laws", "unsupported"]

_COS_FLOOR = 1e-9
_GUARD = 1.0 + 1e-9
_MISS_MARGIN = 1.0 + 1e-6
_TWO_PI = 2.0 * math.pi

#: the kernel's parameter vector, by name (:func:`fly_laws` fills it by name, the kernel reads ``_P.<name>``)
_PARAMS = (
    "dt", "total", "per_update", "x", "y", "z", "speed", "psi", "wind_x", "wind_y", "wind_z", "goal_x", "goal_y",
    "goal_z", "goal_radius", "equipped", "navigation_constant", "safety_radius", "navigation_gain", "tie_tolerance",
    "lookahead", "max_accel", "probe", "protected_radius", "horizon",
)  # fmt: skip
#: the kernel's output vector, by name (the kernel writes ``_O.<name>``, :func:`fly_laws` reads the names)
_OUT = (
    "samples", "goal", "t_end", "x_end", "y_end", "z_end", "min_range", "t_cpa", "hmd", "vmd", "min_dh",
    "min_norm", "t_min_norm", "nmac", "lowc_do365", "t_first_do365", "time_do365", "lowc_f3442", "t_first_f3442",
    "time_f3442", "time_avoid", "t_first_avoid", "max_a", "max_a_avoid", "switches", "max_lat", "max_vert", "path",
    "time_total", "along_end", "v0", "triggered",
)  # fmt: skip
#: the well-clear definitions' numbers, by name
_WELL_CLEAR = ("dmod1", "zthr1", "hmdstar1", "taumod1", "dmod2", "zthr2")
#: an intruder's motion for the kernel: its kind, then a straight line (position, velocity) or a steady turn
#: (position, speed, heading, flight-path angle, turn rate); ``_TABLE``: the track is given as arrays
_LINE = ("kind", "x", "y", "z", "a", "b", "c", "turn_rate")
_TABLE, _STRAIGHT, _TURNING = 0.0, 1.0, 2.0


def _slots(names: tuple[str, ...]):
    """The slot of each name in a vector laid out as ``names``: ``_slots(names).<name>`` (a tuple of
    integers, which numba compiles as constants)."""
    from collections import namedtuple

    return namedtuple("Slots", names)(*range(len(names)))


_P = _slots(_PARAMS)
_O = _slots(_OUT)
_W = _slots(_WELL_CLEAR)
_L = _slots(_LINE)
_N_OUT = len(_OUT)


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
        line = np.array([_STRAIGHT, *intr.position_m, *intr.velocity_mps, 0.0])
        ip = iv = np.empty((0, 3))
    else:
        line = np.zeros(len(_LINE))
        line[_L.kind] = _TABLE
        if isinstance(intr, Intruder):  # turning
            line[:] = (_TURNING, *intr.position_m, intr.speed_mps, intr.psi_rad, intr.gamma_rad, intr.turn_rate_rad_s)
        ip, iv = (np.ascontiguousarray(a) for a in intr.track(t))

    def kernel(avoidance: str, probe: bool) -> dict:
        values = {
            "dt": dt, "total": float(total), "per_update": float(per_update),
            "x": own.position_m[0], "y": own.position_m[1], "z": own.position_m[2],
            "speed": own.speed_mps, "psi": own.psi_rad,
            "wind_x": scenario.wind_mps[0], "wind_y": scenario.wind_mps[1], "wind_z": scenario.wind_mps[2],
            "goal_x": own.goal_m[0], "goal_y": own.goal_m[1], "goal_z": own.goal_m[2],
            "goal_radius": scenario.goal_radius_m, "equipped": 1.0 if avoidance == "pncag" else 0.0,
            "navigation_constant": g.navigation_constant, "safety_radius": g.safety_radius_m,
            "navigation_gain": g.navigation_gain, "tie_tolerance": g.tie_tolerance_rad, "lookahead": g.lookahead_s,
            "max_accel": g.max_accel_mps2, "probe": 1.0 if probe else 0.0,
            "protected_radius": g.protected_radius_m, "horizon": g.horizon_s,
        }  # fmt: skip
        params = np.array([values[name] for name in _PARAMS], dtype=float)
        out = _kernel(params, t, ip, iv, line, _WC)
        return {name: float(out[i]) for i, name in enumerate(_OUT)}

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


#: the well-clear definitions' numbers, laid out as _WELL_CLEAR
_WC = np.array([DO365.dmod_m, DO365.zthr_m, DO365.hmd_star_m, DO365.taumod_s, F3442.dmod_m, F3442.zthr_m])


def _opt(x: float) -> float | None:
    return None if math.isnan(x) else x


def _summary(scenario, avoidance: str, o: dict) -> dict:
    """The nested summary of :func:`pncag_fdm.evaluation.metrics.summarize`, from the kernel's figures, built
    by the same functions (:func:`~pncag_fdm.evaluation.metrics.intruder_entry`,
    :func:`~pncag_fdm.evaluation.metrics.flight_entry`)."""
    from ..evaluation.metrics import flight_entry, intruder_entry, loss_entry

    t_cpa = o["t_cpa"]
    well_clear = {}
    for name in ("do365", "f3442"):  # the first time of a loss is NaN where there was none
        well_clear.update(loss_entry(name, _opt(o[f"t_first_{name}"]), o[f"time_{name}"]))
    per = intruder_entry(
        scenario.intruders[0].name,
        min_range_m=o["min_range"],
        t_cpa_s=t_cpa,
        min_horizontal_range_m=o["min_dh"],
        hmd_m=o["hmd"],
        vmd_m=o["vmd"],
        min_normalized_separation=o["min_norm"],
        t_min_normalized_separation_s=o["t_min_norm"],
        time_as_threat_s=o["time_avoid"],
        time_tracked_s=o["time_total"],
        first_avoidance_time_s=_opt(o["t_first_avoid"]),
        nmac=o["nmac"] > 0.0,
        well_clear=well_clear,
    )
    end = "goal" if o["goal"] > 0.0 else "duration"
    summary = flight_entry(
        scenario,
        model="point-mass",
        end_reason=end,
        flight_time_s=o["t_end"],
        end_m=(o["x_end"], o["y_end"], o["z_end"]),
        max_accel_cmd_mps2=o["max_a"],
        max_accel_cmd_avoidance_mps2=o["max_a_avoid"],
        mode_switches=int(o["switches"]),
        time_in_avoidance_s=o["time_avoid"],
        time_avoiding_horizontally_s=o["time_avoid"],  # the 2D law avoids in the horizontal plane only
        time_avoiding_vertically_s=0.0,
        max_lateral_deviation_m=o["max_lat"],
        max_vertical_deviation_m=o["max_vert"],
        path_length_m=o["path"],
        along_end_m=_opt(o["along_end"]),  # NaN without a course
        v0_mps=o["v0"],
        intruders=[per],
        well_clear=well_clear,  # one intruder: the union of the losses is its own
    )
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
    turning = line[_L.kind] == _TURNING
    t_psi, t_w = line[_L.b], line[_L.turn_rate]  # heading, turn rate
    t_vh = line[_L.a] * math.cos(line[_L.c])  # speed, flight-path angle
    t_vz = line[_L.a] * math.sin(line[_L.c])
    t_r = t_vh / t_w if turning else 0.0
    if line[_L.kind] == _STRAIGHT:  # a straight intruder (position; velocity in a, b, c): its track here
        ip = np.empty((t.size, 3))
        iv = np.empty((t.size, 3))
        for jj in range(t.size):
            for c in range(3):
                ip[jj, c] = line[_L.x + c] + t[jj] * line[_L.a + c]
                iv[jj, c] = line[_L.a + c]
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
    dmod1, zthr1, hmdstar1, taumod1 = wc[_W.dmod1], wc[_W.zthr1], wc[_W.hmdstar1], wc[_W.taumod1]
    dmod2, zthr2 = wc[_W.dmod2], wc[_W.zthr2]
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
    out = np.full(_N_OUT, np.nan)
    probe = params[_P.probe] > 0.0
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
    along = np.nan  # the progress along the course at the end (none without a course)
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
            lpx = line[_L.x] + t_r * (math.sin(psi_t) - math.sin(t_psi))
            lpy = line[_L.y] - t_r * (math.cos(psi_t) - math.cos(t_psi))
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
                    if horizon > 0.0 and vrel != 0.0:  # pncag2d.well_clear_gain
                        t_go = math.sqrt(rng * rng - rp * rp) / vrel
                        a_h *= t_go / max(t_go - horizon, HORIZON_FLOOR * horizon)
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
                nr = dh / r_norm
                if nr < min_norm:
                    min_norm, t_min_norm = nr, t[jj]
            if near_r:
                rg = _hypot(dh, sz)
                if rg < min_range:
                    min_range, t_cpa, hmd, vmd = rg, t[jj], dh, abs(sz)
    if length > 0.0:
        max_lat = max_lat_num / length
        along = ((x - x0) * lx + (y - y0) * ly) / length
    out[_O.samples] = j + 1
    out[_O.goal] = goal
    out[_O.t_end] = t[j]
    out[_O.x_end], out[_O.y_end], out[_O.z_end] = x, y, z
    out[_O.min_range], out[_O.t_cpa], out[_O.hmd], out[_O.vmd] = min_range, t_cpa, hmd, vmd
    out[_O.min_dh], out[_O.min_norm], out[_O.t_min_norm], out[_O.nmac] = min_dh, min_norm, t_min_norm, nmac
    out[_O.lowc_do365], out[_O.t_first_do365], out[_O.time_do365] = lost1, t1, time1
    out[_O.lowc_f3442], out[_O.t_first_f3442], out[_O.time_f3442] = lost2, t2, time2
    out[_O.time_avoid], out[_O.t_first_avoid] = time_avoid, first_avoid
    out[_O.max_a], out[_O.max_a_avoid] = max_a, max_a_avoid
    out[_O.switches], out[_O.max_lat], out[_O.max_vert], out[_O.path] = switches, max_lat, max_vert, path
    out[_O.time_total], out[_O.along_end], out[_O.v0], out[_O.triggered] = time_total, along, v0, triggered
    return out
