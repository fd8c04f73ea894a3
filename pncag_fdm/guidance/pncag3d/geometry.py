"""Relative geometry of one intruder and the conflict test: does the straight relative motion enter the cylinder?"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ...core.state import AircraftState, Vec3
from .params import PNCAG3DParams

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
    return Geometry3D(*geometry_values(own, intruder))


def geometry_values(own: AircraftState, intruder: AircraftState) -> tuple:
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


def ray_circle(geom: Geometry3D, radius: float) -> tuple[float, float, float, bool]:
    """``(b, c, S, missed)``: ``b = d.e``, ``c = d.e_perp``, ``S = sqrt(R_p^2 - c^2)`` (0 if missed)."""
    if geom.speed_xy_mps > 0.0:
        ex, ey = geom.v_rel_mps[0] / geom.speed_xy_mps, geom.v_rel_mps[1] / geom.speed_xy_mps
    else:
        ex, ey = math.cos(geom.psi_rel_rad), math.sin(geom.psi_rel_rad)
    return ray_circle_xy(geom.r_m[0], geom.r_m[1], ex, ey, radius)


def ray_circle_xy(rx: float, ry: float, ex: float, ey: float, radius: float) -> tuple[float, float, float, bool]:
    """:func:`ray_circle` from ``r_xy`` and the unit direction ``e`` of ``v_rel,xy``."""
    dx, dy = -rx, -ry
    b = dx * ex + dy * ey  # = -R_Txy cos(delta)
    c = -dx * ey + dy * ex  # d . e_perp, e_perp = (-e_y, e_x); = R_Txy sin(delta)
    s2 = radius * radius - c * c
    return b, c, (math.sqrt(s2) if s2 > 0.0 else 0.0), not s2 > 0.0
