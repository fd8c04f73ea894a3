"""What the baseline kernel (:mod:`.baseline`) and the per-update steps (:mod:`.steps`) share around a law's
step: the navigation toward the goal or MVP's route, MVP's speed recovery, the command's bound and its ENU
vector, each one compiled function inlined into both, the scalar code's operations in its order (so the
floats are the scalar path's: ``tests/studies/test_compiled_baseline.py`` and
``tests/studies/test_compiled_steps.py``)."""

from __future__ import annotations

import math

from numba import njit

from ...guidance.mvp import SPEED_RECOVERED_MPS
from .common import hypot, hypot3

__all__ = ["RESUMES", "accel_enu", "bounded", "navigation_accel", "route_point", "speed_recovery"]

#: MVP's resumption (:attr:`pncag_fdm.guidance.mvp.MVPParams.resume`) as the kernels' parameter
RESUMES = {"direct": 0.0, "route": 1.0}


@njit(cache=True, inline="always")
def navigation_accel(gain, vertical, tx, ty, tz, x, y, z, vx, vy, vz):
    """:func:`pncag_fdm.guidance.navigation.navigation_accel` toward ``(tx, ty, tz)``, in the vertical too when
    ``vertical``: ``(a_h, a_v)``."""
    rx, ry, rz = tx - x, ty - y, tz - z
    rxy2 = rx * rx + ry * ry
    if rxy2 == 0.0:
        return 0.0, 0.0
    sigma_dot = (rx * -vy - ry * -vx) / rxy2
    vxy = hypot(vx, vy)
    a_h = gain * vxy * sigma_dot
    if not vertical:
        return a_h, 0.0
    rxy = math.sqrt(rxy2)
    rxy_dot = -(rx * vx + ry * vy) / rxy
    eps_dot = (rxy * -vz - rz * rxy_dot) / (rxy2 + rz * rz)
    return a_h, gain * hypot(vxy, vz) * eps_dot


@njit(cache=True, inline="always")
def route_point(gx, gy, gz, sx0, sy0, sz0, x, y, z, vx, vy, vz, lookahead):
    """:meth:`pncag_fdm.guidance.mvp.MVP._route_point`: the point ``lookahead`` seconds of the present speed
    ahead of the ownship's projection on the line from its start ``(sx0, sy0, sz0)`` to the goal, the goal
    beyond it."""
    ex, ey, ez = gx - sx0, gy - sy0, gz - sz0
    length = math.sqrt(ex * ex + ey * ey + ez * ez)
    if length == 0.0:
        return gx, gy, gz
    ex, ey, ez = ex / length, ey / length, ez / length
    s_on = (x - sx0) * ex + (y - sy0) * ey + (z - sz0) * ez
    speed = math.sqrt(vx * vx + vy * vy + vz * vz)
    s_aim = max(s_on, 0.0) + lookahead * speed
    if s_aim < length:
        return sx0 + s_aim * ex, sy0 + s_aim * ey, sz0 + s_aim * ez
    return gx, gy, gz


@njit(cache=True, inline="always")
def speed_recovery(nominal, vx, vy, tau):
    """MVP's speed recovery after a conflict (:meth:`pncag_fdm.guidance.mvp.MVP._navigate`): the along-track
    command back to the ``nominal`` horizontal speed with time constant ``tau``, and whether it goes on (within
    :data:`~pncag_fdm.guidance.mvp.SPEED_RECOVERED_MPS` it ends, with no command)."""
    err = nominal - hypot(vx, vy)
    if abs(err) <= SPEED_RECOVERED_MPS:
        return 0.0, False
    return err / tau, True


@njit(cache=True, inline="always")
def bounded(a_h, a_v, a_t, limit):
    """:func:`pncag_fdm.guidance.types.bounded_command`: the three parts scaled to the limit, direction kept."""
    mag = hypot3(a_h, a_v, a_t)
    if mag <= limit:
        return a_h, a_v, a_t
    k = limit / mag
    return a_h * k, a_v * k, a_t * k


@njit(cache=True, inline="always")
def accel_enu(ux, uy, uz, a_h, a_v, a_t):
    """:meth:`pncag_fdm.guidance.types.GuidanceCommand.accel_enu`: the components normal to the reference
    velocity ``u`` (and along it) as one ENU vector."""
    uxy = hypot(ux, uy)
    un = hypot(uxy, uz)
    if uxy <= 1e-12 * un or uxy == 0.0:
        ax, ay, az = a_h, a_v, 0.0
    else:
        cx, cy = ux / uxy, uy / uxy
        sg, cg = uz / un, uxy / un
        ax, ay, az = -a_h * cy - a_v * sg * cx, a_h * cx - a_v * sg * cy, a_v * cg
    if a_t == 0.0:
        return ax, ay, az
    un3 = math.sqrt(ux * ux + uy * uy + uz * uz)
    if un3 == 0.0:
        return ax, ay, az
    k = a_t / un3
    return ax + k * ux, ay + k * uy, az + k * uz
