r"""The 3D PNCAG law of Section 6 (Eqs. 39-73, Table 4) as pure functions.

Geometry (Figs. 7-14), local ENU frame, SI units, radians:

* ``r = p_T - p`` from the ownship to the intruder, ``r_xy`` its horizontal part,
  ``R_Txy = |r_xy|``, ``phi = atan2(r_y, r_x)`` (the horizontal line of sight);
* ``v_rel = v - v_T``; in the intruder's frame the ownship moves along ``v_rel``;
  ``V_xy = |v_rel,xy|``, ``psi_rel = atan2(v_rel,y, v_rel,x)``;
* ``delta = wrap(psi_rel - phi)`` (Eqs. 45, 67), computed as the signed angle
  ``atan2((r_xy x v_rel,xy)_z, r_xy . v_rel,xy)`` from the line of sight to ``v_rel,xy``;
* the safety region is a cylinder of radius ``R_p`` and half height ``R_h`` about the
  intruder: ``|p_xy - p_T,xy| < R_p`` and ``|z - z_T| < R_h``.

The law (Eqs. 39-40) steers ``v_rel`` toward an *avoidance vector* through an edge of
the cylinder, with proportional navigation in one of two planes:

.. math::

    a_h = N\,|v_{rel,xy}|\,\dot\theta_h, \qquad a_v = N\,|v_{rel}|\,\dot\theta_v .

The paper writes ``v_rel`` in both. Here the components are those of
:class:`~pncag_fdm.guidance.types.GuidanceCommand` with reference velocity
``u = v_rel``: ``a_h`` acts along the horizontal normal of ``v_rel`` and turns
``psi_rel`` at ``a_h / |v_rel,xy|``, ``a_v`` acts along its vertical normal and turns
its elevation at ``a_v / |v_rel|``. With the factors above, each plane's direction of
``v_rel`` turns at ``N`` times the rate of its avoidance vector, which is what PN asks.

Printed discrepancies of Section 6 and how this module handles them
--------------------------------------------------------------------
1. Eqs. (65) and (66) print ``sqrt(R_p^2 - R_Txy^2 sin(delta))``; the root of the
   ray-circle equation (55)-(56) holds ``sin^2(delta)``. Implemented with ``sin^2``.
2. Eq. (67) writes ``delta = psi_rel - asin((y_T - y)/R_Txy)``: ``asin`` folds the line
   of sight into (-pi/2, pi/2] and gives the wrong ``phi`` for any intruder to the
   west. Implemented with the signed angle (atan2).
3. Eq. (69) assumes ``d Rbar/dt = -v_rel,xy``. Differentiating the ray-circle
   intersection (66) exactly (see :func:`edge_candidates`) gives

   .. math:: \dot{\bar R} = -V_{xy} - \sigma\,\frac{R_{Txy}\sin\delta\,\bar R}{S}\,\dot\psi_{rel},
             \qquad S = \sqrt{R_p^2 - R_{Txy}^2\sin^2\delta},

   with ``sigma = -1`` for the front and ``+1`` for the rear edge. The assumption is
   exact when ``psi_rel`` is constant (straight relative motion, and also during a
   vertical avoidance, whose command does not turn ``psi_rel``), and wrong when
   ``v_rel`` turns horizontally (a horizontal manoeuvre, a turning intruder, a
   navigation turn): the edge point then slides along the circle, by an amount that
   grows without bound as the ray becomes tangent (``S -> 0``). The module
   implements the exact derivative of (68); ``psi_rel_dot`` comes from the optional
   relative acceleration (default zero: straight relative motion, where it equals
   (69)). Each candidate also carries the printed (69) for comparison. Measured in
   ``tests/test_pncag3d.py`` (ownship in a 3 deg/s turn at 100 m/s, 7 km from the
   intruder): with the ray 24 m off the intruder's centre the printed (69) is off by
   5-20 % of the exact rate; with the ray 621 m off (``delta`` = 0.089 rad) by 66-260 %,
   with the wrong sign for the two front edges. In the paper's cases at t = 0 (on a
   collision course, ``sin(delta) ~ 0``, straight flight) the difference is nil.
4. Eq. (71) divides by ``R_Txy cos(phi)`` (singular for a line of sight along y, the
   paper's own geometry); implemented as ``phi_dot = (r x r_dot)_z / R_Txy^2``.
5. Eqs. (63)-(64): the scale "1000" is 1000 ft = 304.8 m (the captions of Figs. 16-19
   come out only in feet). See :func:`vertical_weights` for negative margins.
6. Table 4 says ``min[...]`` of two rates without saying of what; (73) compares
   magnitudes, so the candidate of smaller ``|theta_v_dot|`` is taken.
7. Eq. (73) picks the weight through an indicator vector built from exact float
   equalities ``sign(|theta_v| - |theta_vXX|) + 1`` (1 for the chosen edge, but also 2
   for an edge outside the altitude band's pair whose rate happens to be smaller),
   and gives ``A = B = 0`` (no command at all) when the two weighted rates are equal.
   Here: ``eta = eta_U`` if the chosen edge is an upper one, ``eta_D`` if lower;
   vertical iff ``|theta_h_dot| > eta |theta_v_dot|``, horizontal otherwise
   (equality included: the weights exist to favour horizontal manoeuvres).
8. Every formula assumes ``R_T > R_p``. A vertical avoidance passes over or under the
   cylinder with ``R_Txy < R_p``, where the horizontal tangent does not exist and the
   front edge is behind. See "Inside the circle" below.

Inside the circle (``R_Txy < R_p``, not in the paper)
-----------------------------------------------------
The horizontal candidate does not exist; the plane is forced to vertical. The edge is
the *rear* edge (the exit point, always ahead) of the face the ownship is on (upper if
``z >= z_T``): PN on it steers the relative ray through the exit edge, so the segment
flown stays on the clear side of the face plane and the ownship never sinks back into
the cylinder. The horizontal aim distance of every edge is floored at
``min_aim_distance_m`` (default ``R_h``): within that distance of the exit the aim point
stops approaching, ``d(aim)/dt = 0``, and the command becomes a pure damping of the
vertical relative rate (zero vertical relative rate toward the face), which removes the
PN terminal blow-up ``theta_v_dot ~ V / dz`` as ``Rbar -> 0``. The caller must keep the
avoidance active while the ownship is horizontally inside the circle
(:func:`avoidance_active_3d`), even when the straight ray no longer meets the cylinder.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable
from dataclasses import dataclass

from ..frames import wrap_pi
from ..units import FT
from .types import DEFAULT_TIE_TOLERANCE_RAD, AircraftState, Plane, Vec3

#: Length scale of the weights (63)-(64): the paper's "1000" is feet, m.
WEIGHT_SCALE_M = 1000.0 * FT

#: Gain of the weights (63)-(64).
WEIGHT_GAIN = 16.0

#: Largest exponent used in (63)-(64) for a negative margin (keeps eta finite, ~8e22).
MAX_WEIGHT_EXPONENT = 50.0

_BIG = 1e300


class Edge(enum.Enum):
    """The four edges of the cylinder's top and bottom circles met by the ray (Fig. 14, Table 4)."""

    UF = "UF"  #: upper face, front (entry) half of the circle
    UR = "UR"  #: upper face, rear (exit) half
    DF = "DF"  #: lower face, front
    DR = "DR"  #: lower face, rear

    @property
    def upper(self) -> bool:
        """True for an upper edge (``z_T + R_h``)."""
        return self in (Edge.UF, Edge.UR)

    @property
    def front(self) -> bool:
        """True for a front edge (minus sign of Eq. 56/66)."""
        return self in (Edge.UF, Edge.DF)


class Band(enum.Enum):
    """Altitude band of the ownship relative to the cylinder (Table 4)."""

    ABOVE = "above"  #: ``z > z_T + R_h``
    MIDDLE = "middle"  #: ``z_T - R_h <= z <= z_T + R_h``
    BELOW = "below"  #: ``z < z_T - R_h``


#: Table 4: the two candidates compared in each altitude band.
TABLE4_PAIRS: dict[Band, tuple[Edge, Edge]] = {
    Band.ABOVE: (Edge.UR, Edge.DF),
    Band.MIDDLE: (Edge.UF, Edge.DF),
    Band.BELOW: (Edge.UF, Edge.DR),
}

_UF, _UR, _DF, _DR = Edge.UF, Edge.UR, Edge.DF, Edge.DR
_ABOVE, _MIDDLE, _BELOW = Band.ABOVE, Band.MIDDLE, Band.BELOW
_HORIZONTAL, _VERTICAL = Plane.HORIZONTAL, Plane.VERTICAL

#: ``(edge, sigma, upper)``: sigma = -1 for a front edge (minus sign of Eq. 66), +1 for a rear one.
_EDGE_TABLE = ((_UF, -1.0, True), (_UR, 1.0, True), (_DF, -1.0, False), (_DR, 1.0, False))


def _check_finite_positive(name: str, value: float) -> None:
    if not (isinstance(value, int | float) and math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")


@dataclass(frozen=True, slots=True)
class PNCAG3DParams:
    """Parameters of the 3D law.

    Attributes
    ----------
    navigation_constant:
        ``N`` of Eqs. (39)-(40), > 0.
    safety_radius_m:
        ``R_p``, cylinder radius, m, > 0.
    safety_half_height_m:
        ``R_h``, cylinder half height, m, > 0.
    altitude_min_m, altitude_max_m:
        Operating band of the weights (63)-(64), m; may be infinite (then the
        corresponding weight is 1); ``altitude_min_m < altitude_max_m``.
    tie_tolerance_rad:
        ``|delta|`` at or below this is a head-on tie, broken to the right, rad, >= 0.
    latch_plane:
        When True, a plane passed to :func:`avoidance_command_3d` is kept (the plane of
        (73) is latched for one avoidance); when False the plane is re-chosen by (73)
        at every call, as the paper does. Latching stops the chattering of (73) when
        ``|theta_h_dot|`` and ``eta |theta_v_dot|`` are close, where the plane flips every
        update and neither PN loop converges, and it stops a vertical avoidance from
        being abandoned for a horizontal one after the ownship has committed to it.
    vertical_hold_time_s:
        Time constant ``tau`` of the vertical hold (the terminal phase of a vertical
        avoidance, not in the paper), s, > 0. See "Terminal phase" in the module docstring.
    blind_time_s:
        Within this time of the front edge (``Rbar < blind_time_s V_xy``) the vertical PN is
        switched off (no command), s, >= 0: PN's command grows as ``ZEM / t_go^2`` there and
        a sampled law meets that singularity at its last update before the edge.
    """

    navigation_constant: float
    safety_radius_m: float
    safety_half_height_m: float
    altitude_min_m: float = -math.inf
    altitude_max_m: float = math.inf
    tie_tolerance_rad: float = DEFAULT_TIE_TOLERANCE_RAD
    latch_plane: bool = True
    vertical_hold_time_s: float = 2.0
    blind_time_s: float = 0.25

    def __post_init__(self) -> None:
        _check_finite_positive("navigation_constant", self.navigation_constant)
        _check_finite_positive("safety_radius_m", self.safety_radius_m)
        _check_finite_positive("safety_half_height_m", self.safety_half_height_m)
        if math.isnan(self.altitude_min_m) or math.isnan(self.altitude_max_m):
            raise ValueError("altitude_min_m and altitude_max_m must not be NaN")
        if not self.altitude_min_m < self.altitude_max_m:
            raise ValueError(
                f"altitude_min_m ({self.altitude_min_m!r}) must be below altitude_max_m ({self.altitude_max_m!r})"
            )
        if not (math.isfinite(self.tie_tolerance_rad) and 0.0 <= self.tie_tolerance_rad < math.pi):
            raise ValueError(f"tie_tolerance_rad must be in [0, pi), got {self.tie_tolerance_rad!r}")
        if not isinstance(self.latch_plane, bool):
            raise ValueError(f"latch_plane must be a bool, got {self.latch_plane!r}")
        _check_finite_positive("vertical_hold_time_s", self.vertical_hold_time_s)
        if not (
            isinstance(self.blind_time_s, int | float) and math.isfinite(self.blind_time_s) and self.blind_time_s >= 0
        ):
            raise ValueError(f"blind_time_s must be a non-negative finite number, got {self.blind_time_s!r}")


# --------------------------------------------------------------------------------------
# Relative geometry
# --------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Geometry3D:
    """Relative geometry of one intruder (Figs. 8, 11, 13).

    Attributes
    ----------
    r_m:
        ``r = p_T - p``, m (ENU).
    v_rel_mps:
        ``v_rel = v - v_T``, m/s (ENU).
    range_xy_m:
        ``R_Txy = |r_xy|``, m.
    speed_xy_mps:
        ``V_xy = |v_rel,xy|``, m/s.
    speed_mps:
        ``|v_rel|``, m/s.
    phi_rad:
        ``phi = atan2(r_y, r_x)`` (0 when ``r_xy = 0``).
    psi_rel_rad:
        Direction of ``v_rel,xy``; when ``V_xy = 0`` it is taken as ``phi`` (the worst
        case, straight at the intruder).
    delta_rad:
        ``delta = wrap(psi_rel - phi)`` in (-pi, pi] (Eqs. 45, 67 with a signed angle).
    range_rate_xy_mps:
        ``d R_Txy / dt = -(r_xy . v_rel,xy) / R_Txy`` (negative when closing; ``-V_xy``
        when ``r_xy = 0``).
    phi_dot_rad_s:
        ``(r x r_dot)_z / R_Txy^2``, rad/s (0 when ``r_xy = 0``).
    """

    r_m: Vec3
    v_rel_mps: Vec3
    range_xy_m: float
    speed_xy_mps: float
    speed_mps: float
    phi_rad: float
    psi_rel_rad: float
    delta_rad: float
    range_rate_xy_mps: float
    phi_dot_rad_s: float


def geometry_3d(own: AircraftState, intruder: AircraftState) -> Geometry3D:
    """The relative geometry of ``intruder`` seen from ``own`` (no singular case raises)."""
    return Geometry3D(*_geometry_values(own, intruder))


def _geometry_values(own: AircraftState, intruder: AircraftState) -> tuple:
    """The fields of :class:`Geometry3D`, in order, as a plain tuple (the hot path's form)."""
    p, q = own.position_m, intruder.position_m
    v, w = own.velocity_mps, intruder.velocity_mps
    r = (q[0] - p[0], q[1] - p[1], q[2] - p[2])
    u = (v[0] - w[0], v[1] - w[1], v[2] - w[2])
    rxy = math.hypot(r[0], r[1])
    vxy = math.hypot(u[0], u[1])
    phi = math.atan2(r[1], r[0])
    if vxy * vxy > 0.0:
        psi = math.atan2(u[1], u[0])
        delta = math.atan2(r[0] * u[1] - r[1] * u[0], r[0] * u[0] + r[1] * u[1])
    else:
        psi, delta = phi, 0.0
    if rxy * rxy > 0.0:
        rdot = -(r[0] * u[0] + r[1] * u[1]) / rxy
        # (r x r_dot)_z with r_dot = -v_rel
        phidot = -(r[0] * u[1] - r[1] * u[0]) / (rxy * rxy)
    else:
        rdot, phidot = -vxy, 0.0
    return (r, u, rxy, vxy, math.sqrt(vxy * vxy + u[2] * u[2]), phi, psi, delta, rdot, phidot)


# --------------------------------------------------------------------------------------
# Conflict test (the 3D obstacle cone)
# --------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class CylinderConflict:
    """Result of the ray-cylinder test of :func:`cylinder_conflict`.

    Attributes
    ----------
    conflict:
        The straight relative motion meets the open cylinder at some ``t >= 0``.
    inside:
        The ownship is inside the open cylinder now.
    entry_time_s, exit_time_s:
        Times (from now) the straight relative motion enters and leaves the cylinder,
        s; ``None`` when it never meets it; ``entry_time_s`` is 0 when inside now and
        either may be infinite (``v_rel = 0`` inside, or ``v_rel`` along a face).
    closing:
        ``entry_time_s > 0``: the ownship is outside and approaching the cylinder
        (a future entry). Note that the 3D range ``|r|`` may be opening while the
        ownship enters the top of a flat cylinder, so a range rate is not the test.
    range_rate_mps:
        ``d|r|/dt = -(r . v_rel)/|r|``, m/s, for information (0 at zero range).
    """

    conflict: bool
    inside: bool
    entry_time_s: float | None
    exit_time_s: float | None
    closing: bool
    range_rate_mps: float


def _slab(d: float, u: float, half: float) -> tuple[float, float] | None:
    """Open time interval where ``|d + u t| < half`` (``None`` if empty)."""
    if u == 0.0:
        return (-math.inf, math.inf) if abs(d) < half else None
    t1, t2 = (-half - d) / u, (half - d) / u
    return (t1, t2) if t1 < t2 else (t2, t1)


def _disc(dx: float, dy: float, ux: float, uy: float, radius: float) -> tuple[float, float] | None:
    """Open time interval where ``|d + u t| < radius`` in the plane (``None`` if empty)."""
    a = ux * ux + uy * uy
    c = dx * dx + dy * dy - radius * radius
    if a == 0.0:
        return (-math.inf, math.inf) if c < 0.0 else None
    b = dx * ux + dy * uy  # half of the linear coefficient
    disc = b * b - a * c
    if disc <= 0.0:
        return None
    sq = math.sqrt(disc)
    # numerically stable roots of a t^2 + 2 b t + c = 0
    q = -(b + math.copysign(sq, b))
    t1 = q / a
    t2 = c / q if q != 0.0 else -t1
    return (t1, t2) if t1 < t2 else (t2, t1)


def cylinder_conflict(own: AircraftState, intruder: AircraftState, params: PNCAG3DParams) -> CylinderConflict:
    r"""Exact ray-cylinder test: does the straight relative motion enter the safety cylinder?

    The ownship relative to the intruder is ``d(t) = -r + v_rel t``. It is inside the
    open cylinder when

    .. math:: |d_{xy}(t)| < R_p \quad\text{and}\quad |d_z(t)| < R_h .

    The first holds on the open interval between the roots of
    ``|v_xy|^2 t^2 + 2 (d_xy . v_xy) t + |d_xy|^2 - R_p^2 = 0`` (all ``t`` when
    ``v_xy = 0`` and ``|d_xy| < R_p``), the second on
    ``((-R_h - d_z)/v_z, (R_h - d_z)/v_z)`` (sorted; all ``t`` if ``v_z = 0`` and
    ``|d_z| < R_h``). A conflict is a non-empty intersection of the two intervals with
    ``t > 0`` (or the ownship inside now). This replaces the 2D obstacle cone of
    Table 1 by the exact 3D test; a ray that only touches the boundary (grazing, which
    is where PN puts it) is not a conflict. No look-ahead limit (as in the paper).
    """
    p, q = own.position_m, intruder.position_m
    v, w = own.velocity_mps, intruder.velocity_mps
    rx, ry, rz = q[0] - p[0], q[1] - p[1], q[2] - p[2]
    ux, uy, uz = v[0] - w[0], v[1] - w[1], v[2] - w[2]
    rng = math.sqrt(rx**2 + ry**2 + rz**2)
    rr = -(rx * ux + ry * uy + rz * uz) / rng if rng > 0.0 else 0.0
    span = _cylinder_span(rx, ry, rz, ux, uy, uz, params.safety_radius_m, params.safety_half_height_m)
    if span is None:
        return CylinderConflict(False, False, None, None, False, rr)
    lo, hi = span
    entry = max(lo, 0.0)
    return CylinderConflict(True, lo < 0.0 < hi, entry, hi, entry > 0.0, rr)


def _cylinder_span(
    rx: float, ry: float, rz: float, ux: float, uy: float, uz: float, radius: float, half_height: float
) -> tuple[float, float] | None:
    """``(lo, hi)``, the open time interval inside the cylinder when it is a conflict, else ``None``."""
    h = _disc(-rx, -ry, ux, uy, radius)
    if h is None:
        return None
    v = _slab(-rz, uz, half_height)
    if v is None:
        return None
    lo, hi = max(h[0], v[0]), min(h[1], v[1])
    if not (lo < hi and hi > 0.0):
        return None
    return lo, hi


def in_conflict_3d(own: AircraftState, intruder: AircraftState, params: PNCAG3DParams) -> bool:
    """True when the straight relative motion enters (or is inside) the safety cylinder.

    See :func:`cylinder_conflict` for the exact test; this is its ``conflict`` field.
    """
    p, q = own.position_m, intruder.position_m
    v, w = own.velocity_mps, intruder.velocity_mps
    return (
        _cylinder_span(
            q[0] - p[0],
            q[1] - p[1],
            q[2] - p[2],
            v[0] - w[0],
            v[1] - w[1],
            v[2] - w[2],
            params.safety_radius_m,
            params.safety_half_height_m,
        )
        is not None
    )


def avoidance_active_3d(
    own: AircraftState, intruder: AircraftState, params: PNCAG3DParams, plane: Plane | None
) -> bool:
    """Whether an avoidance must continue: a conflict, or a vertical one over/under the cylinder.

    True when :func:`in_conflict_3d` is, or when ``plane`` (the plane of the avoidance
    in progress) is vertical and the ownship is horizontally inside the safety circle
    (``R_Txy < R_p``): there the ray to the exit edge only grazes the cylinder, and
    navigation mode (which may descend toward a goal) would sink the ownship back into
    it. Keep the vertical law (:func:`avoidance_command_3d`) until this is False.
    """
    if in_conflict_3d(own, intruder, params):
        return True
    if plane != Plane.VERTICAL:
        return False
    rx = intruder.position_m[0] - own.position_m[0]
    ry = intruder.position_m[1] - own.position_m[1]
    return math.hypot(rx, ry) < params.safety_radius_m


# --------------------------------------------------------------------------------------
# Weights (63)-(65)
# --------------------------------------------------------------------------------------


def _ray_circle(geom: Geometry3D, radius: float) -> tuple[float, float, float, bool]:
    """``(b, c, S, missed)``: ``b = d.e``, ``c = d.e_perp``, ``S = sqrt(R_p^2 - c^2)`` (0 if missed)."""
    if geom.speed_xy_mps > 0.0:
        ex, ey = geom.v_rel_mps[0] / geom.speed_xy_mps, geom.v_rel_mps[1] / geom.speed_xy_mps
    else:
        ex, ey = math.cos(geom.psi_rel_rad), math.sin(geom.psi_rel_rad)
    return _ray_circle_xy(geom.r_m[0], geom.r_m[1], ex, ey, radius)


def _ray_circle_xy(rx: float, ry: float, ex: float, ey: float, radius: float) -> tuple[float, float, float, bool]:
    """:func:`_ray_circle` from ``r_xy`` and the unit direction ``e`` of ``v_rel,xy``."""
    dx, dy = -rx, -ry
    b = dx * ex + dy * ey  # = -R_Txy cos(delta)
    c = -dx * ey + dy * ex  # d . e_perp, e_perp = (-e_y, e_x); = R_Txy sin(delta)
    s2 = radius * radius - c * c
    return b, c, (math.sqrt(s2) if s2 > 0.0 else 0.0), not s2 > 0.0


def altitude_estimate(geom: Geometry3D, intruder_vz_mps: float, intruder_z_m: float, safety_radius_m: float) -> float:
    r"""Eq. (65) with ``sin^2``: the intruder's altitude when the ownship reaches the circle.

    .. math::

        alt_{est} = z_T + v_{Tz}\,\frac{R_{Txy}\cos\delta - \sqrt{R_p^2 - R_{Txy}^2\sin^2\delta}}{v_{rel,xy}}

    The fraction is the time to the front edge, Eq. (66) with the minus sign. Its
    extension (not in the paper): the root is clamped at 0 when the ray misses the
    circle (then the time to the closest horizontal approach), a negative time (inside
    the circle or receding) is clamped at 0, and ``v_rel,xy = 0`` gives ``z_T``;
    the result is clipped to +-1e300 (a float guard for a vanishing ``v_rel,xy``).
    """
    if geom.speed_xy_mps <= 0.0:
        return intruder_z_m
    b, _, s, _ = _ray_circle(geom, safety_radius_m)
    return _altitude_estimate(b, s, geom.speed_xy_mps, intruder_vz_mps, intruder_z_m)


def _altitude_estimate(b: float, s: float, vxy: float, intruder_vz_mps: float, intruder_z_m: float) -> float:
    """:func:`altitude_estimate` from the ray-circle ``b``, ``S`` and ``V_xy > 0``."""
    t_front = max(-b - s, 0.0) / vxy
    est = intruder_z_m + intruder_vz_mps * t_front
    # float guard only: a vanishing V_xy extrapolates v_Tz over an unbounded time
    return max(-_BIG, min(_BIG, est)) if not math.isnan(est) else intruder_z_m


def vertical_weights(alt_est_m: float, alt_min_m: float, alt_max_m: float, half_height_m: float) -> tuple[float, float]:
    r"""The vertical weights of Eqs. (64) (up) and (63) (down), SI form.

    .. math::

        \eta_U = 1 + 16\,e^{-m_U/304.8\,\mathrm{m}},\quad m_U = alt_{max} - alt_{est} - R_h;\qquad
        \eta_D = 1 + 16\,e^{-m_D/304.8\,\mathrm{m}},\quad m_D = alt_{est} - alt_{min} - R_h.

    The paper's scale "1000" is 1000 ft: with ``R_h`` = 1000 ft and ``alt_est`` =
    16,000 ft, limits of 20,000/10,000, 18,000/13,000 and 17,000/15,000 ft give the
    captions of Figs. 16-19 (1.7966/1.1078, 6.8861/3.1654, 17.0/17.0).

    Negative margin (the cylinder reaches beyond the band; not in the paper): the
    weight keeps growing, ``e``-fold per 1000 ft of violation, so that a vertical
    manoeuvre that would leave the operating band is penalised more the deeper it
    goes, and horizontal avoidance wins. Capping the margin at 0 (``eta <= 17``) would
    instead let a manoeuvre out of the band win whenever it is 17 times cheaper. The
    exponent is clipped at :data:`MAX_WEIGHT_EXPONENT` (margins below -15 km) only
    to keep ``eta`` finite. An infinite limit gives ``eta = 1``.

    Returns
    -------
    (eta_up, eta_down)
    """
    for name, value in (("alt_est_m", alt_est_m), ("half_height_m", half_height_m)):
        if not math.isfinite(value):
            raise ValueError(f"{name} must be finite, got {value!r}")
    if math.isnan(alt_min_m) or math.isnan(alt_max_m):
        raise ValueError("altitude limits must not be NaN")
    return _weight(alt_max_m - alt_est_m - half_height_m), _weight(alt_est_m - alt_min_m - half_height_m)


def _weight(margin: float) -> float:
    """One weight of (63)-(64) from its margin, m (no checks)."""
    return 1.0 + WEIGHT_GAIN * math.exp(min(-margin / WEIGHT_SCALE_M, MAX_WEIGHT_EXPONENT))


# --------------------------------------------------------------------------------------
# Vertical candidates (41)-(61), (66)-(69), Table 4
# --------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class EdgeCandidate:
    """One vertical avoidance-vector candidate (an edge point ``P'``, Fig. 14).

    Attributes
    ----------
    edge:
        Which edge.
    horizontal_distance_m:
        ``Rbar(delta)`` of Eq. (66) (sin^2, root clamped at 0 when the ray misses the
        circle): distance along ``v_rel,xy`` to the circle, m; negative when behind.
    dz_m:
        ``dz = z_T +- R_h - z`` (Eq. 68), m (positive when the edge is above).
    aim_point_m:
        ENU position of the edge point, m: ``p_xy + Rbar e``, height ``z_T +- R_h``.
    theta_v_rad:
        ``theta_v = atan2(dz, Rbar)`` (Eq. 68).
    theta_v_dot_rad_s:
        Exact time derivative of ``theta_v`` (see :func:`edge_candidates`), rad/s.
    theta_v_dot_eq69_rad_s:
        Eq. (69) as printed, ``((v_Tz - v_z) Rbar + dz V_xy)/(Rbar^2 + dz^2)``, rad/s.
    """

    edge: Edge
    horizontal_distance_m: float
    dz_m: float
    aim_point_m: Vec3
    theta_v_rad: float
    theta_v_dot_rad_s: float
    theta_v_dot_eq69_rad_s: float


def edge_candidates(
    own: AircraftState,
    intruder: AircraftState,
    params: PNCAG3DParams,
    relative_accel_mps2: Vec3 = (0.0, 0.0, 0.0),
) -> dict[Edge, EdgeCandidate]:
    r"""The four vertical candidates UF, UR, DF, DR (Eqs. 41-61, 66-69).

    Choice of the point (Section 6.2). By (41)-(42), ``theta' ~ r_BP'/r_IB`` and
    ``theta'_dot`` is proportional to ``theta'``, so the least command steers to the point
    ``P'`` of the cylinder's edge closest in angle to ``v_rel``. On the side segments
    (Case I, Eqs. 43-54, with ``r_IB >> r_BB'``) the angles reduce to the horizontal
    tangent angles ``theta_L,R ~ thetabar_L,R``: that candidate is the horizontal one,
    :func:`horizontal_rate`. On the top and bottom arcs (Case II, Eqs. 55-61, with
    ``Rbar >> |z_T - z +- R_h|``) ``dR'/d epsilon ~ 2 sin(delta - epsilon)/cos^3(delta -
    epsilon)`` vanishes at ``epsilon = delta``: the point is straight ahead along
    ``v_rel,xy``, on the circle at the distance (66)

    .. math:: \bar R = R_{Txy}\cos\delta \mp S,\qquad S = \sqrt{R_p^2 - R_{Txy}^2\sin^2\delta}

    (minus: front edge, plus: rear), and at height ``z_T +- R_h``. These two near-linear
    approximations are what this function uses:

    .. math::

        \tan\theta_v = \frac{\Delta z}{\bar R}\ (68),\qquad
        \dot\theta_v = \frac{\dot{\Delta z}\,\bar R - \Delta z\,\dot{\bar R}}{\bar R^2 + \Delta z^2},\qquad
        \dot{\Delta z} = v_{Tz} - v_z,

    with the exact ``dRbar/dt = -V_xy - sigma c Rbar psi_rel_dot / S`` (``c = R_Txy
    sin(delta)``, ``sigma = -1`` front, ``+1`` rear), ``psi_rel_dot = (v_rel,xy x
    a_rel,xy)_z / V_xy^2`` from ``relative_accel_mps2 = a_own - a_intruder``. Where the ray
    misses the circle (``S`` clamped at 0) ``Rbar = R_Txy cos(delta)`` (the closest horizontal
    approach) and ``dRbar/dt = -V_xy - c psi_rel_dot``. The printed (69) is the case
    ``dRbar/dt = -V_xy``. At the edge itself (``Rbar = dz = 0``) ``theta_v`` is undefined and
    the rate is reported as 0.
    """
    g = _geometry_values(own, intruder)
    frame = _vertical_frame(g, params.safety_radius_m, relative_accel_mps2)
    return _candidates(own, intruder, params, g, frame)


def _vertical_frame(g: tuple, radius: float, relative_accel_mps2: Vec3) -> tuple:
    """``(b, c, S, missed, psi_rel_dot, e_x, e_y)`` of :func:`edge_candidates` from the geometry values."""
    u, vxy = g[1], g[3]
    if vxy * vxy > 0.0:
        ex, ey = u[0] / vxy, u[1] / vxy
        psidot = (u[0] * relative_accel_mps2[1] - u[1] * relative_accel_mps2[0]) / (vxy * vxy)
        b, c, s, missed = _ray_circle_xy(g[0][0], g[0][1], ex, ey, radius)
    else:
        psidot = 0.0
        ex, ey = math.cos(g[6]), math.sin(g[6])
        if vxy > 0.0:  # V_xy^2 underflows: the ray circle still uses v_rel,xy / V_xy
            b, c, s, missed = _ray_circle_xy(g[0][0], g[0][1], u[0] / vxy, u[1] / vxy, radius)
        else:
            b, c, s, missed = _ray_circle_xy(g[0][0], g[0][1], ex, ey, radius)
    return b, c, s, missed, psidot, ex, ey


def _edge_values(
    sigma: float,
    dz: float,
    b: float,
    c: float,
    s: float,
    missed: bool,
    vxy: float,
    psidot: float,
    dzdot: float,
) -> tuple[float, float, float]:
    """``(Rbar, Rbar^2 + dz^2, theta_v_dot)`` of one edge (``sigma = -1`` front, ``+1`` rear).

    ``theta_v_dot`` is 0 where ``theta_v`` is undefined (``Rbar = dz = 0``, at the edge itself).
    """
    rbar = -b + sigma * s
    if missed or s == 0.0:
        rbar_dot = -vxy - c * psidot
    else:
        rbar_dot = -vxy - sigma * c * rbar * psidot / s
    den = rbar * rbar + dz * dz
    if not den > 0.0:
        return rbar, den, 0.0
    return rbar, den, (dzdot * rbar - dz * rbar_dot) / den


def _candidates(
    own: AircraftState, intruder: AircraftState, params: PNCAG3DParams, g: tuple, frame: tuple
) -> dict[Edge, EdgeCandidate]:
    """The four :class:`EdgeCandidate` from the geometry values and :func:`_vertical_frame`."""
    b, c, s, missed, psidot, ex, ey = frame
    vxy = g[3]
    dzdot = -g[1][2]
    px, py, z_own = own.position_m[0], own.position_m[1], own.position_m[2]
    z_t = intruder.position_m[2]
    half = params.safety_half_height_m
    out: dict[Edge, EdgeCandidate] = {}
    for edge, sigma, upper in _EDGE_TABLE:
        dz = z_t + (half if upper else -half) - z_own
        rbar, den, tvd = _edge_values(sigma, dz, b, c, s, missed, vxy, psidot, dzdot)
        out[edge] = EdgeCandidate(
            edge=edge,
            horizontal_distance_m=rbar,
            dz_m=dz,
            aim_point_m=(px + rbar * ex, py + rbar * ey, z_own + dz),
            theta_v_rad=math.atan2(dz, rbar),
            theta_v_dot_rad_s=tvd,
            theta_v_dot_eq69_rad_s=(dzdot * rbar + dz * vxy) / den if den > 0.0 else 0.0,
        )
    return out


def altitude_band(own_z_m: float, intruder_z_m: float, half_height_m: float) -> Band:
    """Table 4's band of the ownship height relative to the cylinder."""
    if own_z_m > intruder_z_m + half_height_m:
        return Band.ABOVE
    if own_z_m < intruder_z_m - half_height_m:
        return Band.BELOW
    return Band.MIDDLE


def choose_edge(
    candidates: dict[Edge, EdgeCandidate],
    band: Band,
    inside_circle: bool,
    own_above_center: bool,
    vertical_direction: int = 0,
) -> Edge:
    """Table 4's choice of the vertical candidate, with the extensions of this module.

    * Outside the circle: of the band's pair (:data:`TABLE4_PAIRS`) the edge of smaller
      ``|theta_v_dot|``; an exact tie takes the upper edge (listed first in Table 4).
      A kept ``vertical_direction`` (+1 up, -1 down) takes the pair's edge of that face.
    * Inside the circle (``R_Txy < R_p``; the front edges are behind): the rear edge of
      the face the ownship is beyond (above the top: UR; below the bottom: DR), whatever
      ``vertical_direction`` says, since the other face is across the cylinder. Inside
      the cylinder itself (middle band) the kept direction, else the nearer face
      (``own_above_center``).
    """
    return _choose_edge(
        lambda edge: candidates[edge].theta_v_dot_rad_s, band, inside_circle, own_above_center, vertical_direction
    )


def _choose_edge(
    rate: Callable[[Edge], float], band: Band, inside_circle: bool, own_above_center: bool, vertical_direction: int
) -> Edge:
    """:func:`choose_edge` with the candidates' ``theta_v_dot`` given by ``rate(edge)`` (asked only as needed)."""
    if vertical_direction not in (-1, 0, 1):
        raise ValueError(f"vertical_direction must be -1, 0 or +1, got {vertical_direction!r}")
    if inside_circle:
        if band == _ABOVE:
            up = True
        elif band == _BELOW:
            up = False
        else:
            up = vertical_direction > 0 if vertical_direction else own_above_center
        return _UR if up else _DR
    if band is _ABOVE:
        first, second = _UR, _DF
    elif band is _BELOW:
        first, second = _UF, _DR
    else:
        first, second = TABLE4_PAIRS[band]
    if vertical_direction:
        return first if (vertical_direction > 0) == (first is _UF or first is _UR) else second
    a1 = abs(rate(first))
    a2 = abs(rate(second))
    return second if a2 < a1 else first


# --------------------------------------------------------------------------------------
# Horizontal candidate (70)-(72)
# --------------------------------------------------------------------------------------


def choose_side(delta_rad: float, tie_tolerance_rad: float = DEFAULT_TIE_TOLERANCE_RAD) -> int:
    """Section 6.5's side: +1 (left) if ``wrap(psi_rel - phi) > tol``, else -1 (right, ties too).

    A near-tie ``|delta| <= tol`` is a head-on encounter and turns right (14 CFR 91.113(e)).
    """
    return 1 if delta_rad > tie_tolerance_rad else -1


def horizontal_rate(geom: Geometry3D, safety_radius_m: float, side: int) -> tuple[float, float] | None:
    r"""``(theta_h, theta_h_dot)`` of Eqs. (70)-(72), or ``None`` inside the circle.

    The horizontal avoidance vector is the tangent to the circle of radius ``R_p``,
    ``theta_h = phi + s gamma`` with ``sin(gamma) = R_p / R_Txy`` (the paper's ``gamma``
    of (72) is the 2D law's ``lambda``), and

    .. math::

        \dot\theta_h = \dot\phi + s\dot\gamma,\qquad
        \dot\phi = \frac{(\mathbf r \times \dot{\mathbf r})_z}{R_{Txy}^2},\qquad
        \dot\gamma = -\frac{\dot R_{Txy}}{R_{Txy}}\tan\gamma,

    ``r_dot = -v_rel``; ``phi_dot`` is (71) in singularity-free form. Only positions and
    velocities enter, so the rate is exact for any trajectory. ``None`` when
    ``R_Txy <= R_p`` (no tangent).
    """
    if side not in (-1, 1):
        raise ValueError(f"side must be -1 or +1, got {side!r}")
    return _horizontal_rate(
        geom.range_xy_m, geom.range_rate_xy_mps, geom.phi_rad, geom.phi_dot_rad_s, safety_radius_m, side
    )


def _horizontal_rate(
    rxy: float, rdot: float, phi: float, phidot: float, safety_radius_m: float, side: int
) -> tuple[float, float] | None:
    """:func:`horizontal_rate` from the geometry's scalars (``side`` not checked)."""
    excess = rxy * rxy - safety_radius_m * safety_radius_m
    if not excess > 0.0:
        return None
    gamma = math.asin(safety_radius_m / rxy)
    tan_g = safety_radius_m / math.sqrt(excess)
    gamma_dot = -(rdot / rxy) * tan_g
    return phi + side * gamma, phidot + side * gamma_dot


def phi_rate_eq71(geom: Geometry3D) -> float:
    r"""Eq. (71) as printed, singular where ``cos(phi) = 0``; kept for tests.

    .. math:: \dot\phi = -\left[\frac{v_{rel,xy}\sin\psi_{rel}}{R_{Txy}\cos\phi}
              + \frac{\dot R_{Txy}}{R_{Txy}}\tan\phi\right]
    """
    phi = geom.phi_rad
    return -(
        geom.speed_xy_mps * math.sin(geom.psi_rel_rad) / (geom.range_xy_m * math.cos(phi))
        + geom.range_rate_xy_mps / geom.range_xy_m * math.tan(phi)
    )


# --------------------------------------------------------------------------------------
# Selection (73) and command (39)-(40)
# --------------------------------------------------------------------------------------


def select_plane(theta_h_dot: float | None, theta_v_dot: float, eta: float) -> Plane:
    """Eq. (73) with explicit ties.

    ``A = 1`` (vertical) iff ``|theta_h_dot| > eta |theta_v_dot|``; ``B = 1`` (horizontal)
    otherwise, exact equality included (the weights exist to favour horizontal
    manoeuvres). No horizontal candidate (``None``, inside the circle) -> vertical.
    """
    if theta_h_dot is None:
        return Plane.VERTICAL
    return Plane.VERTICAL if abs(theta_h_dot) > eta * abs(theta_v_dot) else Plane.HORIZONTAL


class VerticalPhase(enum.Enum):
    """Phase of a vertical avoidance over or under the chosen face (see the module docstring)."""

    REACH = "reach"  #: short of the face, outside the circle: PN on the face's front edge (the paper)
    BLIND = "blind"  #: as REACH, within ``blind_time_s`` of the front edge: no command
    EDGE = "edge"  #: beyond the face, outside the circle, closing on it: PN on its rear edge (Table 4), guarded
    HOLD = "hold"  #: inside the circle, or beyond the face and not closing on it: hold the clearance
    CLEAR = "clear"  #: the horizontal ray misses the circle, or the circle is behind: no vertical command


@dataclass(frozen=True, slots=True)
class AvoidanceRates3D:
    """Every intermediate of one evaluation of the 3D law.

    Attributes
    ----------
    geometry:
        The relative geometry.
    candidates:
        The four vertical candidates.
    band:
        Table 4's altitude band.
    inside_circle:
        ``R_Txy < R_p`` (no horizontal tangent; vertical forced).
    chosen_edge:
        The vertical candidate of Table 4.
    vertical_direction:
        +1 if ``chosen_edge`` is upper, -1 if lower (pass back to keep it).
    theta_v_dot_rad_s:
        Rate of the chosen vertical candidate, rad/s (the rate Eq. 73 compares).
    alt_est_m:
        Eq. (65).
    eta_up, eta_down:
        Eqs. (64), (63).
    eta:
        The weight of the chosen edge (``eta_up`` or ``eta_down``).
    side:
        +1 left / -1 right: the kept side, or the one chosen now.
    theta_h_rad, theta_h_dot_rad_s:
        The horizontal candidate and its rate; ``None`` inside the circle.
    plane:
        The plane of the command.
    plane_forced:
        True when the plane is vertical because no horizontal candidate exists.
    vertical_phase:
        The phase of the vertical command (:class:`VerticalPhase`).
    clearance_m, clearance_rate_mps:
        ``h``, the ownship's height beyond the chosen face (positive clear of the cylinder),
        and its rate ``h_dot``, m and m/s.
    a_h_mps2, a_v_mps2:
        The command, Eqs. (39)-(40) in the chosen plane.
    """

    geometry: Geometry3D
    candidates: dict[Edge, EdgeCandidate]
    band: Band
    inside_circle: bool
    chosen_edge: Edge
    vertical_direction: int
    theta_v_dot_rad_s: float
    alt_est_m: float
    eta_up: float
    eta_down: float
    eta: float
    side: int
    theta_h_rad: float | None
    theta_h_dot_rad_s: float | None
    plane: Plane
    plane_forced: bool
    vertical_phase: VerticalPhase
    clearance_m: float
    clearance_rate_mps: float
    a_h_mps2: float
    a_v_mps2: float


def avoidance_rates_3d(
    own: AircraftState,
    intruder: AircraftState,
    params: PNCAG3DParams,
    side: int = 0,
    plane: Plane | None = None,
    vertical_direction: int = 0,
    relative_accel_mps2: Vec3 = (0.0, 0.0, 0.0),
) -> AvoidanceRates3D:
    """Evaluate Eqs. (63)-(73) and Table 4 for one intruder, with every intermediate.

    Parameters
    ----------
    own, intruder:
        States in the ENU frame.
    params:
        Law parameters.
    side:
        Kept horizontal side (+1 left, -1 right) or 0 to choose it now
        (:func:`choose_side`).
    plane:
        Kept plane (``Plane.HORIZONTAL``/``Plane.VERTICAL``) or ``None``/``Plane.NONE`` to
        choose by (73). A kept plane is used only when ``params.latch_plane``; a kept
        horizontal plane becomes vertical inside the circle.
    vertical_direction:
        Kept face (+1 up, -1 down) or 0 to choose it by Table 4.
    relative_accel_mps2:
        ``a_own - a_intruder``, m/s^2, for the exact vertical rates; default zero
        (straight relative motion), where they equal Eq. (69).
    """
    return _evaluate_3d(own, intruder, params, side, plane, vertical_direction, relative_accel_mps2, True)


def vertical_command(
    phase: VerticalPhase,
    sigma: int,
    clearance_m: float,
    clearance_rate_mps: float,
    pn_accel_mps2: float,
    cos_elevation: float,
    hold_time_s: float,
) -> float:
    r"""The vertical component ``a_v`` of a vertical avoidance in each :class:`VerticalPhase`.

    ``sigma`` is +1 over the cylinder, -1 under it; ``h = clearance_m`` and ``h_dot =
    clearance_rate_mps`` the height beyond the face and its rate (relative to the
    intruder); ``pn_accel_mps2 = N |v_rel| theta_v_dot`` the paper's command (39) on the
    phase's edge; ``cos_elevation`` that of ``v_rel`` (``a_v`` moves the height at
    ``a_v cos``); ``tau = hold_time_s``. In terms of ``h_ddot``:

    * ``REACH``: the paper's PN, ``a_v = pn_accel_mps2``; ``BLIND``: 0;
    * ``HOLD``: ``h_ddot = max(-h_dot / tau, b)``, a level-off, and
    * ``EDGE``: ``h_ddot = max(h_ddot_PN, b)``, the paper's PN on the rear edge,

    both with the barrier ``b = -2 (h_dot + h / tau) / tau``, which holds ``h_dot >= -h /
    tau`` (the face is approached no faster than ``h`` decays in ``tau``) and pushes the
    ownship out of the cylinder when ``h < 0``. Where the PN term is the larger, ``a_v`` is
    exactly the paper's. ``CLEAR``: 0.
    """
    if phase is VerticalPhase.CLEAR or phase is VerticalPhase.BLIND:
        return 0.0
    if phase is VerticalPhase.REACH:
        return pn_accel_mps2
    cg = cos_elevation if cos_elevation > 1e-6 else 1e-6
    barrier = -2.0 * (clearance_rate_mps + clearance_m / hold_time_s) / hold_time_s
    if phase is VerticalPhase.EDGE:
        nominal = sigma * pn_accel_mps2 * cg
        if nominal >= barrier:
            return pn_accel_mps2
    else:
        nominal = -clearance_rate_mps / hold_time_s
    return sigma * max(nominal, barrier) / cg


def _evaluate_3d(
    own: AircraftState,
    intruder: AircraftState,
    params: PNCAG3DParams,
    side: int,
    plane: Plane | None,
    vertical_direction: int,
    relative_accel_mps2: Vec3,
    full: bool,
) -> AvoidanceRates3D | tuple[float, float, Plane, int, int]:
    """The one implementation of the 3D law: :func:`avoidance_rates_3d` and the command (39)-(40).

    Computes the geometry once. With ``full`` it returns :class:`AvoidanceRates3D` (every
    candidate built); otherwise ``(a_h, a_v, plane, side, vertical_direction)``,
    evaluating only the candidates and weights the choice needs (same branches, same
    values).
    """
    if side not in (-1, 0, 1):
        raise ValueError(f"side must be -1, 0 or +1, got {side!r}")
    g = _geometry_values(own, intruder)
    rxy, vxy = g[2], g[3]
    radius = params.safety_radius_m
    half = params.safety_half_height_m
    frame = _vertical_frame(g, radius, relative_accel_mps2)
    b, c, s_ray, missed, psidot = frame[:5]
    dzdot = -g[1][2]
    z, z_t = own.position_m[2], intruder.position_m[2]
    if z > z_t + half:
        band = _ABOVE
    elif z < z_t - half:
        band = _BELOW
    else:
        band = _MIDDLE
    inside = rxy < radius
    if full:
        cands = _candidates(own, intruder, params, g, frame)

        def rate(e: Edge) -> float:
            return cands[e].theta_v_dot_rad_s

    else:

        def rate(e: Edge) -> float:
            dz = z_t + (half if (e is _UF or e is _UR) else -half) - z
            sigma = -1.0 if (e is _UF or e is _DF) else 1.0
            return _edge_values(sigma, dz, b, c, s_ray, missed, vxy, psidot, dzdot)[2]

    edge = _choose_edge(rate, band, inside, z >= z_t, vertical_direction)
    tvd = rate(edge)
    upper = edge is _UF or edge is _UR
    s = side if side else (1 if g[7] > params.tie_tolerance_rad else -1)
    hor = _horizontal_rate(rxy, g[8], g[5], g[9], radius, s)
    th, thd = (None, None) if hor is None else hor
    # inside the cylinder itself during a horizontal avoidance: keep escaping horizontally (the 2D law's
    # escape inside the circle); over or under it, or in a vertical one, the vertical hold
    escape = thd is None and band is _MIDDLE and params.latch_plane and plane == _HORIZONTAL
    forced = thd is None and not escape
    latched = not forced and params.latch_plane and plane in (_HORIZONTAL, _VERTICAL)
    # Eq. (65) and the weights (64), (63), only where they are used (always when full). alt_est is
    # finite unless z_T is not, and vertical_weights raises on a non-finite one: keep that error.
    if full or not (forced or latched) or not math.isfinite(z_t):
        alt_est = z_t if vxy <= 0.0 else _altitude_estimate(frame[0], frame[2], vxy, intruder.velocity_mps[2], z_t)
        if not math.isfinite(alt_est):
            vertical_weights(alt_est, params.altitude_min_m, params.altitude_max_m, half)  # raises ValueError
        eta_u = _weight(params.altitude_max_m - alt_est - half)
        eta_d = _weight(alt_est - params.altitude_min_m - half)
        eta = eta_u if upper else eta_d
    if forced:
        chosen = _VERTICAL
    elif latched:
        chosen = plane if type(plane) is Plane else Plane(plane)
    else:
        chosen = select_plane(thd, tvd, eta)
    n = params.navigation_constant
    speed = g[4]
    sigma = 1 if upper else -1
    h = sigma * (z - (z_t + sigma * half))
    hdot = -sigma * dzdot
    if full or chosen is _VERTICAL:
        blind = params.blind_time_s * vxy
        phase, pn_edge = _vertical_phase(inside, missed, b, s_ray, h, hdot, upper, blind)
        pn = 0.0
        if pn_edge is not None:
            pn = n * speed * (tvd if pn_edge is edge else rate(pn_edge))
        a_v_vertical = vertical_command(
            phase, sigma, h, hdot, pn, vxy / speed if speed > 0.0 else 0.0, params.vertical_hold_time_s
        )
    if escape:
        err = wrap_pi(g[5] + math.pi - g[6])
        if abs(abs(err) - math.pi) < 1e-9:
            err = s * math.pi
        a_h, a_v = n * vxy * vxy * err / radius, 0.0
    elif chosen is _HORIZONTAL:
        a_h, a_v = n * vxy * thd, 0.0
    else:
        a_h, a_v = 0.0, a_v_vertical
    if full:
        return AvoidanceRates3D(
            geometry=Geometry3D(*g),
            candidates=cands,
            band=band,
            inside_circle=inside,
            chosen_edge=edge,
            vertical_direction=sigma,
            theta_v_dot_rad_s=tvd,
            alt_est_m=alt_est,
            eta_up=eta_u,
            eta_down=eta_d,
            eta=eta,
            side=s,
            theta_h_rad=th,
            theta_h_dot_rad_s=thd,
            plane=chosen,
            plane_forced=forced,
            vertical_phase=phase,
            clearance_m=h,
            clearance_rate_mps=hdot,
            a_h_mps2=a_h,
            a_v_mps2=a_v,
        )
    return a_h, a_v, chosen, s, sigma


def _vertical_phase(
    inside: bool, missed: bool, b: float, s_ray: float, h: float, hdot: float, upper: bool, blind_m: float
) -> tuple[VerticalPhase, Edge | None]:
    """The :class:`VerticalPhase` and the edge its PN term aims at (``None``: no PN term)."""
    if inside:
        return VerticalPhase.HOLD, None
    if missed or -b - s_ray <= 0.0:  # the ray misses the circle, or the circle is behind
        return VerticalPhase.CLEAR, None
    if h < 0.0:
        if -b - s_ray <= blind_m:  # the last instants before the edge: PN's terminal singularity
            return VerticalPhase.BLIND, None
        return VerticalPhase.REACH, (_UF if upper else _DF)
    if hdot < 0.0:
        return VerticalPhase.EDGE, (_UR if upper else _DR)
    return VerticalPhase.HOLD, None


def avoidance_command_3d(
    own: AircraftState,
    intruder: AircraftState,
    params: PNCAG3DParams,
    side: int = 0,
    plane: Plane | None = None,
    vertical_direction: int = 0,
    relative_accel_mps2: Vec3 = (0.0, 0.0, 0.0),
) -> tuple[float, float, Plane, int, AvoidanceRates3D]:
    r"""The 3D PNCAG command, Eqs. (39)-(40) with the selection (73).

    .. math::

        a_h = B\,N\,|v_{rel,xy}|\,\dot\theta_h,\qquad a_v = A\,N\,|v_{rel}|\,\dot\theta_v,

    only the chosen plane's component non-zero; ``a_v`` in the terminal phases as
    :func:`vertical_command`. Components in the convention of
    :class:`~pncag_fdm.guidance.types.GuidanceCommand` with reference velocity
    ``v_rel``: ``a_h > 0`` turns ``v_rel`` counter-clockwise (left), ``a_v > 0`` pitches it
    up; ``normal_accel_enu(v_rel, a_h, a_v)`` is the ENU acceleration to apply to the
    ownship.

    Arguments as :func:`avoidance_rates_3d` (``side = 0``: choose now).

    Returns
    -------
    (a_h_mps2, a_v_mps2, plane, side, rates)
        ``side`` is the kept/chosen horizontal side even when the plane is vertical,
        so the caller can keep it for the rest of the avoidance; pass ``plane``,
        ``side`` and ``rates.vertical_direction`` back at the next update.
    """
    rates = _evaluate_3d(own, intruder, params, side, plane, vertical_direction, relative_accel_mps2, True)
    return rates.a_h_mps2, rates.a_v_mps2, rates.plane, rates.side, rates


def avoidance_command_3d_lean(
    own: AircraftState,
    intruder: AircraftState,
    params: PNCAG3DParams,
    side: int = 0,
    plane: Plane | None = None,
    vertical_direction: int = 0,
    relative_accel_mps2: Vec3 = (0.0, 0.0, 0.0),
) -> tuple[float, float, Plane, int, int]:
    """:func:`avoidance_command_3d` without the intermediates, for the guidance loop.

    Returns ``(a_h_mps2, a_v_mps2, plane, side, vertical_direction)``: the same values
    as ``avoidance_command_3d`` with ``rates.vertical_direction`` in place of ``rates``,
    from the same implementation (:func:`_evaluate_3d`), which skips the candidates and
    weights the choice does not need.
    """
    return _evaluate_3d(own, intruder, params, side, plane, vertical_direction, relative_accel_mps2, False)
