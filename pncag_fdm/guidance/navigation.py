r"""Navigation mode: proportional navigation on the goal's line of sight.

The paper only says that in navigation mode the aircraft flies its designated
course (Table 1). Here the ownship homes on its goal with PN on the goal's line of
sight, the same law family as the avoidance law, acting normal to the ownship's
own velocity:

.. math::

    a_h = N_g |v_{xy}| \dot\sigma, \qquad a_v = N_g |v| \dot\varepsilon,

with ``sigma`` the horizontal angle and ``epsilon`` the elevation of
``r_g = goal - p``. For a fixed goal :math:`\dot\sigma = |v_{xy}| \sin(e)/|r_{g,xy}|`
with ``e`` the heading error, whose sign is that of ``e`` for every ``|e| < pi``: the
law turns toward the goal from any heading and gives a course that converges on the
goal without oscillating (PN against a stationary target). In a 2D law the vertical
component is zero.
"""

from __future__ import annotations

import math

from .types import AircraftState, Vec3


def navigation_accel(own: AircraftState, goal_m: Vec3, gain: float, vertical: bool) -> tuple[float, float]:
    """PN on the goal's line of sight: ``(a_h, a_v)`` normal to the ownship velocity, m/s^2.

    Returns ``(0, 0)`` at the goal itself (no line of sight).
    """
    px, py, pz = own.position_m
    vx, vy, vz = own.velocity_mps
    rx = goal_m[0] - px
    ry = goal_m[1] - py
    rz = goal_m[2] - pz
    rxy2 = rx * rx + ry * ry
    if rxy2 == 0.0:
        return 0.0, 0.0
    # r_dot = -v for a fixed goal
    sigma_dot = (rx * -vy - ry * -vx) / rxy2
    vxy = math.hypot(vx, vy)
    a_h = gain * vxy * sigma_dot
    if not vertical:
        return a_h, 0.0
    rxy = math.sqrt(rxy2)
    rxy_dot = -(rx * vx + ry * vy) / rxy
    eps_dot = (rxy * -vz - rz * rxy_dot) / (rxy2 + rz * rz)
    return a_h, gain * math.hypot(vxy, vz) * eps_dot
