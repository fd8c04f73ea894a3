r"""The 3D law's command: Eqs. (39)-(40) with the selection (73), and the terminal phases of a vertical avoidance.

The well-clear region (``params.horizon_s = T > 0``, not in the paper)
---------------------------------------------------------------------
DO-365's well clear is lost when the horizontal test holds (the modified tau under ``TAUMOD`` with the
miss under ``HMD*``, or the range under ``DMOD``) *and* the vertical separation is under ``ZTHR``. On a
converging course the horizontal test starts about ``TAUMOD`` before the horizontal closest approach,
long before the ownship is at the cylinder's front edge, where the paper's vertical PN brings it to the
cylinder's height: the vertical separation must be there ``T`` earlier. The region is therefore the
cylinder swept ``T`` of relative motion back toward the ownship: the set of relative positions from
which the straight relative motion reaches the cylinder within ``T``. Its front edge along the
horizontal ray is ``T V_xy`` nearer than the cylinder's, ``Rbar' = Rbar - T V_xy``, with the same rate
(``V_xy`` constant), so Eq. (39)'s PN is unchanged in form and aims at the swept edge: it reaches the
height ``R_h`` over or under the intruder ``T`` before the cylinder. Within the blind time of the swept
edge and still short of the height, the vertical PN aims at the cylinder's own front edge (the paper's
law, late); once over or under the face, the hold keeps the clearance as without the region. The
horizontal command is Eq. (39) times :func:`~pncag_fdm.guidance.pncag2d.well_clear_gain` (the 2D
derivation, with the horizontal range and ``V_xy``), and the plane selection (73) compares the rates
the two planes then demand: ``|theta_h_dot|`` times that gain against ``eta |theta_v_dot|`` of the swept
edge. What survives of the paper's analysis is the 2D law's (see the 2D gain): PN on a fixed point, so
the linear solution holds with the time to go to the swept edge in place of the edge's.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

from ...core.state import AircraftState, Vec3
from ..pncag2d import escape_accel, well_clear_gain_values
from ..types import Plane
from .candidates import (
    Band,
    Edge,
    EdgeCandidate,
    altitude_estimate_values,
    build_candidates,
    choose_edge_by_rate,
    edge_values,
    horizontal_rate_values,
    select_plane,
    vertical_frame,
    vertical_weights,
    weight,
)
from .geometry import Geometry3D, geometry_values
from .params import PNCAG3DParams

_UF, _UR, _DF, _DR = Edge.UF, Edge.UR, Edge.DF, Edge.DR
_ABOVE, _MIDDLE, _BELOW = Band.ABOVE, Band.MIDDLE, Band.BELOW
_HORIZONTAL, _VERTICAL = Plane.HORIZONTAL, Plane.VERTICAL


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
    g = geometry_values(own, intruder)
    rxy, vxy = g[2], g[3]
    radius = params.safety_radius_m
    half = params.safety_half_height_m
    frame = vertical_frame(g, radius, relative_accel_mps2)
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
    horizon = params.horizon_s
    sweep = horizon * vxy  # the swept region's front edge is this much nearer (the well-clear region)
    if full:
        cands = build_candidates(own, intruder, params, g, frame)

    if full and horizon == 0.0:

        def rate(e: Edge, swept: bool = True) -> float:
            return cands[e].theta_v_dot_rad_s

    else:

        def rate(e: Edge, swept: bool = True) -> float:
            dz = z_t + (half if (e is _UF or e is _UR) else -half) - z
            front = e is _UF or e is _DF
            sigma = -1.0 if front else 1.0
            bb = b + sweep if front and swept and sweep > 0.0 else b
            return edge_values(sigma, dz, bb, c, s_ray, missed, vxy, psidot, dzdot)[2]

    edge = choose_edge_by_rate(rate, band, inside, z >= z_t, vertical_direction)
    tvd = rate(edge)
    upper = edge is _UF or edge is _UR
    s = side if side else (1 if g[7] > params.tie_tolerance_rad else -1)
    hor = horizontal_rate_values(rxy, g[8], g[5], g[9], radius, s)
    th, thd = (None, None) if hor is None else hor
    gain_h = 1.0
    if horizon > 0.0 and thd is not None:
        gain_h = well_clear_gain_values(rxy, radius, vxy, horizon)
    # inside the cylinder itself during a horizontal avoidance: keep escaping horizontally (the 2D law's
    # escape inside the circle); over or under it, or in a vertical one, the vertical hold
    escape = thd is None and band is _MIDDLE and params.latch_plane and plane == _HORIZONTAL
    forced = thd is None and not escape
    latched = not forced and params.latch_plane and plane in (_HORIZONTAL, _VERTICAL)
    # Eq. (65) and the weights (64), (63), only where they are used (always when full). alt_est is
    # finite unless z_T is not, and vertical_weights raises on a non-finite one: keep that error.
    if full or not (forced or latched) or not math.isfinite(z_t):
        vz_t = intruder.velocity_mps[2]
        alt_est = z_t if vxy <= 0.0 else altitude_estimate_values(frame[0], frame[2], vxy, vz_t, z_t)
        if not math.isfinite(alt_est):
            vertical_weights(alt_est, params.altitude_min_m, params.altitude_max_m, half)  # raises ValueError
        eta_u = weight(params.altitude_max_m - alt_est - half)
        eta_d = weight(alt_est - params.altitude_min_m - half)
        eta = eta_u if upper else eta_d
    if forced:
        chosen = _VERTICAL
    elif latched:
        chosen = plane if type(plane) is Plane else Plane(plane)
    else:
        chosen = select_plane(thd * gain_h, tvd, eta)
    n = params.navigation_constant
    speed = g[4]
    sigma = 1 if upper else -1
    h = sigma * (z - (z_t + sigma * half))
    hdot = -sigma * dzdot
    if full or chosen is _VERTICAL:
        blind = params.blind_time_s * vxy
        swept = False
        if sweep > 0.0 and not inside and not missed and h < 0.0 and -b - s_ray - sweep > blind:
            phase, pn_edge, swept = VerticalPhase.REACH, (_UF if upper else _DF), True  # the swept edge
        else:
            phase, pn_edge = _vertical_phase(inside, missed, b, s_ray, h, hdot, upper, blind)
        pn = 0.0
        if pn_edge is not None:
            pn = n * speed * (tvd if pn_edge is edge and (swept or sweep == 0.0) else rate(pn_edge, swept))
        a_v_vertical = vertical_command(
            phase, sigma, h, hdot, pn, vxy / speed if speed > 0.0 else 0.0, params.vertical_hold_time_s
        )
    if escape:
        a_h, a_v = escape_accel(g[5], g[6], vxy, n, radius, s), 0.0
    elif chosen is _HORIZONTAL:
        a_h, a_v = n * vxy * thd * gain_h, 0.0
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
