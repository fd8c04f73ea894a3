"""MVP's float functions, compiled (:mod:`pncag_fdm.guidance.mvp`): the prediction, the intrusion test, the
plane, the velocity change of one conflict and the command that flies the summed change. The baseline
kernel (:mod:`.baseline`) flies them on perfect information, :func:`.aware.step_mvp` on tracks; each mirrors
the scalar function it names, operation for operation."""

from __future__ import annotations

import math

from numba import njit

from .common import hypot

_TWO_PI = 2.0 * math.pi
#: a predicted CPA closer than this fraction of R_p to the intruder's track is a tie (guidance.mvp)
_TIE_FRACTION = 1e-9
#: the planes of guidance.types.Plane
NONE, HORIZONTAL, VERTICAL = 0, 1, 2


@njit(cache=True, inline="always")
def remainder_2pi(a):
    """``math.remainder(a, 2 pi)`` for ``|a| < 3 pi`` (a difference of two ``atan2``): ``a - n 2 pi`` with ``n``
    the nearest integer to ``a / 2 pi``, ties to even, which is exact."""
    if a > math.pi:
        return a - _TWO_PI
    if a < -math.pi:
        return a + _TWO_PI
    return a


@njit(cache=True, inline="always")
def predict(dx, dy, dz, vx, vy, vz):
    """guidance.mvp.predict: ``(ok, t_cpa, cx, cy, cz, range_h, closing)`` (ok False: no horizontal motion)."""
    v2 = vx * vx + vy * vy
    rh = hypot(dx, dy)
    if v2 == 0.0:
        return False, 0.0, 0.0, 0.0, 0.0, rh, False
    t = -(dx * vx + dy * vy) / v2
    return True, t, dx + vx * t, dy + vy * t, dz + vz * t, rh, dx * vx + dy * vy < 0.0


@njit(cache=True, inline="always")
def vertical_target(t_cpa, cx, cy, dz, vx, vy, vz, radius, tau):
    """guidance.mvp._vertical_target (with horizontal_entry_s): the time and the vertical separation then."""
    dh = hypot(cx, cy)
    t = t_cpa
    if dh < radius:
        t = t_cpa - math.sqrt(radius * radius - dh * dh) / hypot(vx, vy)
    return max(t, tau), dz + vz * max(t, 0.0)


@njit(cache=True, inline="always")
def in_conflict(tc, cx, cy, dz, vx, vy, vz, radius, half_h, cylinder, lookahead):
    """MVP._in_conflict of a prediction (``ok``): intrusion_interval within the look-ahead."""
    dh = hypot(cx, cy)
    if not dh < radius:
        return False
    half = math.sqrt(radius**2 - dh * dh) / hypot(vx, vy)
    lo, hi = tc - half, tc + half
    if cylinder:
        if vz == 0.0:
            if abs(dz) >= half_h:
                return False
        else:
            ta, tb = (-half_h - dz) / vz, (half_h - dz) / vz
            lo, hi = max(lo, min(ta, tb)), min(hi, max(ta, tb))
    return lo < hi and hi > 0.0 and lo <= lookahead


@njit(cache=True, inline="always")
def choose_plane(tc, cx, cy, dz, vx, vy, vz, radius, half_h, margin, tau, directions):
    """guidance.mvp.choose_plane (``directions``: 0 horizontal, 1 vertical, 2 both)."""
    if directions == 0.0:
        return HORIZONTAL
    if directions == 1.0:
        return VERTICAL
    dv_h = (margin * radius - hypot(cx, cy)) / max(tc, tau)
    tt, dzt = vertical_target(tc, cx, cy, dz, vx, vy, vz, radius, tau)
    dv_z = (margin * half_h - abs(dzt)) / tt
    return VERTICAL if dv_z < dv_h else HORIZONTAL


@njit(cache=True, inline="always")
def velocity_change(plane, tc, cx, cy, dz, vx, vy, vz, radius, half_h, margin, tau, one_sided):
    """guidance.mvp.velocity_change of one conflict: ``(dvx, dvy, dvz)``."""
    floor = 0.0 if one_sided else -math.inf
    if plane == VERTICAL:
        tt, dzt = vertical_target(tc, cx, cy, dz, vx, vy, vz, radius, tau)
        s = 1.0 if dzt >= 0.0 else -1.0
        return 0.0, 0.0, max(margin * half_h - abs(dzt), floor) / tt * s
    tt = max(tc, tau)
    dh = hypot(cx, cy)
    if dh > _TIE_FRACTION * radius:
        nx, ny = cx / dh, cy / dh
    else:  # on the intruder's track: to the right of the relative motion
        vn0 = hypot(vx, vy)
        nx, ny = vy / vn0, -vx / vn0
    kk = max(margin * radius - dh, floor) / tt
    return kk * nx, kk * ny, 0.0


@njit(cache=True, inline="always")
def command(vx, vy, vz, dvx, dvy, dvz, nominal, speed_change, frac_v, tau, recovering):
    """The end of MVP.step: the summed change flown as heading, speed and climb: ``(a_h, a_v, a_along,
    recovering)``."""
    vh = hypot(vx, vy)
    hx, hy = vx + dvx, vy + dvy
    changed = dvx != 0.0 or dvy != 0.0
    if speed_change and changed:
        sh = min(max(hypot(hx, hy), nominal * (1.0 - frac_v)), nominal * (1.0 + frac_v))
        recovering = True
    else:
        sh = vh
    psi_err = 0.0
    if (hx != 0.0 or hy != 0.0) and vh > 0.0:
        psi_err = remainder_2pi(math.atan2(hy, hx) - math.atan2(vy, vx))
    a_h = vh * psi_err / tau
    vn = hypot(vh, vz)
    gamma_err = math.atan2(vz + dvz, sh) - math.atan2(vz, vh)
    a_v = vn * gamma_err / tau
    a_t = 0.0
    if speed_change and changed:
        a_t = (hypot(sh, vz + dvz) - vn) / tau
    return a_h, a_v, a_t, recovering
