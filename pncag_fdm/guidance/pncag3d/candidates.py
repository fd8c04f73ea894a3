"""The candidates of the 3D law: the vertical weights (63)-(65), the edge points (41)-(69) and Table 4, the horizontal
tangent (70)-(72), and the selection (73)."""

from __future__ import annotations

import enum
import math
from collections.abc import Callable
from dataclasses import dataclass

from ...core.state import AircraftState, Vec3
from ...core.units import FT
from ..types import DEFAULT_TIE_TOLERANCE_RAD, Plane
from .geometry import Geometry3D, geometry_values, ray_circle, ray_circle_xy
from .params import PNCAG3DParams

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
EDGE_TABLE = ((_UF, -1.0, True), (_UR, 1.0, True), (_DF, -1.0, False), (_DR, 1.0, False))


# --------------------------------------------------------------------------------------
# Weights (63)-(65)
# --------------------------------------------------------------------------------------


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
    b, _, s, _ = ray_circle(geom, safety_radius_m)
    return altitude_estimate_values(b, s, geom.speed_xy_mps, intruder_vz_mps, intruder_z_m)


def altitude_estimate_values(b: float, s: float, vxy: float, intruder_vz_mps: float, intruder_z_m: float) -> float:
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
    return weight(alt_max_m - alt_est_m - half_height_m), weight(alt_est_m - alt_min_m - half_height_m)


def weight(margin: float) -> float:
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
    g = geometry_values(own, intruder)
    frame = vertical_frame(g, params.safety_radius_m, relative_accel_mps2)
    return build_candidates(own, intruder, params, g, frame)


def vertical_frame(g: tuple, radius: float, relative_accel_mps2: Vec3) -> tuple:
    """``(b, c, S, missed, psi_rel_dot, e_x, e_y)`` of :func:`edge_candidates` from the geometry values."""
    u, vxy = g[1], g[3]
    if vxy * vxy > 0.0:
        ex, ey = u[0] / vxy, u[1] / vxy
        psidot = (u[0] * relative_accel_mps2[1] - u[1] * relative_accel_mps2[0]) / (vxy * vxy)
        b, c, s, missed = ray_circle_xy(g[0][0], g[0][1], ex, ey, radius)
    else:
        psidot = 0.0
        ex, ey = math.cos(g[6]), math.sin(g[6])
        if vxy > 0.0:  # V_xy^2 underflows: the ray circle still uses v_rel,xy / V_xy
            b, c, s, missed = ray_circle_xy(g[0][0], g[0][1], u[0] / vxy, u[1] / vxy, radius)
        else:
            b, c, s, missed = ray_circle_xy(g[0][0], g[0][1], ex, ey, radius)
    return b, c, s, missed, psidot, ex, ey


def edge_values(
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


def build_candidates(
    own: AircraftState, intruder: AircraftState, params: PNCAG3DParams, g: tuple, frame: tuple
) -> dict[Edge, EdgeCandidate]:
    """The four :class:`EdgeCandidate` from the geometry values and :func:`vertical_frame`."""
    b, c, s, missed, psidot, ex, ey = frame
    vxy = g[3]
    dzdot = -g[1][2]
    px, py, z_own = own.position_m[0], own.position_m[1], own.position_m[2]
    z_t = intruder.position_m[2]
    half = params.safety_half_height_m
    out: dict[Edge, EdgeCandidate] = {}
    for edge, sigma, upper in EDGE_TABLE:
        dz = z_t + (half if upper else -half) - z_own
        rbar, den, tvd = edge_values(sigma, dz, b, c, s, missed, vxy, psidot, dzdot)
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
    return choose_edge_by_rate(
        lambda edge: candidates[edge].theta_v_dot_rad_s, band, inside_circle, own_above_center, vertical_direction
    )


def choose_edge_by_rate(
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
    return horizontal_rate_values(
        geom.range_xy_m, geom.range_rate_xy_mps, geom.phi_rad, geom.phi_dot_rad_s, safety_radius_m, side
    )


def horizontal_rate_values(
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
