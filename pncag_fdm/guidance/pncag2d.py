r"""The 2D PNCAG law of Section 2 (Eqs. 1-2, Table 1, Appendix A).

Geometry (Fig. 1), in the horizontal plane of the local ENU frame:

* ``r = p_T - p`` is the line of sight (LOS) from the ownship to the intruder,
  ``R_T = |r|`` and ``phi = atan2(r_y, r_x)`` its angle;
* ``v_rel = v - v_T`` the relative velocity, ``psi_rel`` its direction;
* ``lambda = asin(R_p / R_T)`` the half angle of the obstacle cone, the cone of
  directions from the ownship that meet the safety circle of radius ``R_p``;
* the collision avoidance vector points to the tangent of the safety circle:
  ``theta = phi + s lambda``, with side ``s = +1`` (left, counter-clockwise of
  the LOS) or ``s = -1`` (right).

The command is Eq. (1), :math:`a = N v_{rel} \dot\theta`, acting normal to
``v_rel`` (positive turns ``v_rel`` counter-clockwise, so that
:math:`\dot\psi_{rel} = a / v_{rel}`). With
:math:`\dot\theta = \dot\phi + s\dot\lambda` (Appendix A):

.. math::

    \dot\phi = \frac{(\mathbf r \times \dot{\mathbf r})_z}{|\mathbf r|^2},\qquad
    \dot\lambda = -\frac{\dot R_T}{R_T}\tan\lambda,\qquad \dot{\mathbf r} = -\mathbf v_{rel}.

The LOS rate is computed in this singularity-free form; Eq. (2) as printed divides
by ``R_T cos(phi)`` and is singular whenever the LOS lies along the y axis, which
is the paper's own geometry. :func:`theta_rate_eq2` keeps the printed form for the
tests that check the two agree wherever Eq. (2) is defined. Eq. (2) is the left
side, ``s = +1``.

Side (Section 6.5): if ``psi_rel > phi`` (the relative velocity already points to
the left of the LOS) the avoidance goes left, else right. The comparison uses the
wrapped difference ``wrap(psi_rel - phi)``. A near-tie, ``|wrap(psi_rel - phi)|``
within ``tie_tolerance_rad``, turns right, as the right-of-way rule for aircraft
approaching head-on says (14 CFR 91.113(e)). The caller keeps the side for the rest
of one avoidance.

Inside the safety circle (``R_T <= R_p``) the cone is undefined. The law then
escapes: it turns ``v_rel`` toward the direction straight away from the intruder,
``theta_esc = phi + pi``, through the kept side, with
:math:`a = N v_{rel}^2\, \mathrm{wrap}(\theta_{esc} - \psi_{rel}) / R_p`, i.e. a
heading-error law whose time constant is the time ``R_p / v_rel`` to cross the
safety radius. This is not in the paper.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..core.frames import wrap_pi
from .types import DEFAULT_TIE_TOLERANCE_RAD, AircraftState


@dataclass(frozen=True, slots=True)
class Geometry2D:
    """Horizontal relative geometry of one intruder (Fig. 1).

    Attributes
    ----------
    rx_m, ry_m:
        Line of sight ``r = p_T - p`` (horizontal), m.
    vrx_mps, vry_mps:
        Relative velocity ``v_rel = v - v_T`` (horizontal), m/s.
    range_m:
        ``R_T = |r|``, m.
    range_rate_mps:
        ``R_T_dot = r . r_dot / R_T`` with ``r_dot = -v_rel``, m/s (negative when closing).
    los_angle_rad:
        ``phi = atan2(r_y, r_x)``.
    v_rel_mps:
        ``|v_rel|``, m/s.
    psi_rel_rad:
        Direction of ``v_rel``.
    los_rate_radps:
        ``phi_dot = (r x r_dot)_z / R_T^2``, rad/s.
    """

    rx_m: float
    ry_m: float
    vrx_mps: float
    vry_mps: float
    range_m: float
    range_rate_mps: float
    los_angle_rad: float
    v_rel_mps: float
    psi_rel_rad: float
    los_rate_radps: float

    @property
    def relative_bearing_rad(self) -> float:
        """``wrap(psi_rel - phi)``: angle of ``v_rel`` from the LOS, positive to the left."""
        return wrap_pi(self.psi_rel_rad - self.los_angle_rad)

    def cone_half_angle(self, safety_radius_m: float) -> float:
        """``lambda = asin(R_p / R_T)`` (pi/2 on or inside the safety circle)."""
        if self.range_m <= safety_radius_m:
            return 0.5 * math.pi
        return math.asin(safety_radius_m / self.range_m)


def los_rate(rx: float, ry: float, rdx: float, rdy: float) -> float:
    """Singularity-free LOS rate ``(r x r_dot)_z / |r|^2`` (Appendix A, Eq. A4 in vector form)."""
    rng = math.hypot(rx, ry)
    ux, uy = rx / rng, ry / rng  # unit LOS first, so that a tiny range cannot underflow to 0 / 0
    return (ux * rdy - uy * rdx) / rng


def geometry_2d(own: AircraftState, intruder: AircraftState) -> Geometry2D:
    """Horizontal relative geometry of ``intruder`` seen from ``own``.

    Raises ``ValueError`` when the two positions coincide horizontally (no line of sight).
    """
    rx = intruder.position_m[0] - own.position_m[0]
    ry = intruder.position_m[1] - own.position_m[1]
    vrx = own.velocity_mps[0] - intruder.velocity_mps[0]
    vry = own.velocity_mps[1] - intruder.velocity_mps[1]
    rng = math.hypot(rx, ry)
    if rng == 0.0:
        raise ValueError("ownship and intruder coincide horizontally: no line of sight")
    return Geometry2D(
        rx_m=rx,
        ry_m=ry,
        vrx_mps=vrx,
        vry_mps=vry,
        range_m=rng,
        range_rate_mps=-(rx * vrx + ry * vry) / rng,
        los_angle_rad=math.atan2(ry, rx),
        v_rel_mps=math.hypot(vrx, vry),
        psi_rel_rad=math.atan2(vry, vrx),
        los_rate_radps=los_rate(rx, ry, -vrx, -vry),
    )


def in_obstacle_cone(geom: Geometry2D, safety_radius_m: float) -> bool:
    """Table 1's test: ``v_rel`` points into the obstacle cone and the range is closing.

    Inside the safety circle the test is true while the range is closing.
    """
    if geom.range_rate_mps >= 0.0:
        return False
    if geom.range_m <= safety_radius_m:
        return True
    return abs(geom.relative_bearing_rad) < math.asin(safety_radius_m / geom.range_m)


def choose_side(geom: Geometry2D, tie_tolerance_rad: float = DEFAULT_TIE_TOLERANCE_RAD) -> int:
    """Avoidance side of Section 6.5: +1 left if ``psi_rel > phi``, -1 right; a near-tie turns right."""
    rb = geom.relative_bearing_rad
    if abs(rb) <= tie_tolerance_rad:
        return -1
    return 1 if rb > 0.0 else -1


def avoidance_rate(geom: Geometry2D, safety_radius_m: float, side: int) -> float:
    """``theta_dot = phi_dot + s lambda_dot`` of Eq. (2), singularity-free (outside the circle)."""
    tan_lam = safety_radius_m / math.sqrt(geom.range_m * geom.range_m - safety_radius_m * safety_radius_m)
    lam_dot = -(geom.range_rate_mps / geom.range_m) * tan_lam
    return geom.los_rate_radps + side * lam_dot


def theta_rate_eq2(geom: Geometry2D, safety_radius_m: float) -> float:
    """Eq. (2) exactly as printed (left side), singular where ``cos(phi) = 0``.

    .. math:: \\dot\\theta = -\\left(\\frac{v_{rel}\\sin\\psi_{rel}}{R_T\\cos\\phi}
              + \\frac{\\dot R_T}{R_T}(\\tan\\phi + \\tan\\lambda)\\right)

    Kept for tests; the law uses :func:`avoidance_rate`.
    """
    phi = geom.los_angle_rad
    tan_lam = safety_radius_m / math.sqrt(geom.range_m**2 - safety_radius_m**2)
    return -(
        geom.v_rel_mps * math.sin(geom.psi_rel_rad) / (geom.range_m * math.cos(phi))
        + geom.range_rate_mps / geom.range_m * (math.tan(phi) + tan_lam)
    )


def avoidance_accel(
    geom: Geometry2D, navigation_constant: float, safety_radius_m: float, side: int, horizon_s: float = 0.0
) -> float:
    """Eq. (1), ``a = N v_rel theta_dot`` normal to ``v_rel``; the escape law inside the circle.

    With a ``horizon_s`` (the well-clear region) the command is Eq. (1) times :func:`well_clear_gain`,
    which reaches the cone's edge that long before the tangent point.

    Parameters
    ----------
    geom:
        Relative geometry of the threat.
    navigation_constant:
        ``N``.
    safety_radius_m:
        ``R_p``, m.
    side:
        +1 left, -1 right.
    horizon_s:
        ``T``, s; 0 (the paper's law) leaves Eq. (1) as it is.

    Returns
    -------
    float
        Acceleration normal to ``v_rel``, m/s^2, positive turning ``v_rel`` counter-clockwise.
    """
    if geom.range_m > safety_radius_m:
        a = navigation_constant * geom.v_rel_mps * avoidance_rate(geom, safety_radius_m, side)
        if horizon_s > 0.0:
            a *= well_clear_gain(geom, safety_radius_m, horizon_s)
        return a
    return escape_accel(
        geom.los_angle_rad, geom.psi_rel_rad, geom.v_rel_mps, navigation_constant, safety_radius_m, side
    )


#: the well-clear gain's time-to-go floor, as a fraction of the horizon (see :func:`well_clear_gain`)
HORIZON_FLOOR = 0.25


def well_clear_gain(geom: Geometry2D, radius_m: float, horizon_s: float) -> float:
    r"""The factor that makes Eq. (1) reach the cone's edge ``T = horizon_s`` before the tangent point.

    The paper's law reaches the edge of the cone at the tangent point: with ``eps`` the angle of
    ``v_rel`` from the collision avoidance vector and ``t_go = sqrt(R_T^2 - R^2) / v_rel`` the time to
    the tangent point, the linearized law (small ``eps``, constant ``v_rel``; the rate of the vector is
    ``eps / t_go``) gives :math:`\dot\varepsilon = (1 - N)\,\varepsilon / t_{go}`, so
    :math:`\varepsilon = \varepsilon_0 (t_{go}/t_{go,0})^{N-1}`: the edge is met only at the circle.
    DO-365's well clear is lost as soon as the modified tau falls under its threshold with the miss
    under HMD*: on a course tangent to the circle of radius ``R >= HMD*`` that time is about
    ``TAUMOD`` before the tangent point, when the paper's law still has the error
    :math:`\varepsilon_0 (T / t_{go,0})^{N-1}` left. Eq. (1) times ``k = t_go / (t_go - T)`` gives
    :math:`\dot\varepsilon = \varepsilon\,(1/t_{go} - N/(t_{go} - T))`, whose solution

    .. math:: \varepsilon = \varepsilon_0\,\frac{t_{go,0}}{t_{go}}\left(\frac{t_{go} - T}{t_{go,0} - T}\right)^{N}

    vanishes at ``t_go = T``, with the command :math:`a = N v_{rel} \varepsilon / (t_{go} - T)
    \propto (t_{go} - T)^{N-1}`, which vanishes there for ``N > 1`` (the paper's ``N > 2`` holds a
    fortiori). At ``T = 0`` it is the paper's law and its solution. The paper's final time becomes the
    horizon: the manoeuvre ends ``T`` before the tangent point. The gain's time to go is floored at
    ``HORIZON_FLOOR * T``, so that a conflict found inside the horizon is flown at a bounded gain
    (``k <= t_go / (HORIZON_FLOOR T)``) rather than an infinite one.
    """
    return well_clear_gain_values(geom.range_m, radius_m, geom.v_rel_mps, horizon_s)


def well_clear_gain_values(range_m: float, radius_m: float, v_rel_mps: float, horizon_s: float) -> float:
    """:func:`well_clear_gain` from plain floats (horizontal range, radius, ``|v_rel|``, horizon); the 3D law's too."""
    if v_rel_mps == 0.0:  # no relative motion: no time to go, Eq. (1) is zero anyway
        return 1.0
    t_go = math.sqrt(range_m * range_m - radius_m * radius_m) / v_rel_mps
    return t_go / max(t_go - horizon_s, HORIZON_FLOOR * horizon_s)


def escape_accel(
    los_angle_rad: float, psi_rel_rad: float, v_rel_mps: float, navigation_constant: float, radius_m: float, side: int
) -> float:
    """The escape inside the safety circle (not in the paper): turn ``v_rel`` straight away from the intruder.

    ``a = N v_rel^2 wrap(phi + pi - psi_rel) / R_p``, normal to ``v_rel``; heading straight at the
    intruder (an error of exactly +-pi) turns to the kept ``side``. The 3D law flies it too, inside the
    cylinder during a horizontal avoidance.
    """
    err = wrap_pi(los_angle_rad + math.pi - psi_rel_rad)
    if abs(abs(err) - math.pi) < 1e-9:
        err = side * math.pi
    return navigation_constant * v_rel_mps * v_rel_mps * err / radius_m
