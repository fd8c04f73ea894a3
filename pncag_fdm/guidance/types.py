"""Types shared by the 2D and 3D PNCAG laws.

Frame: local ENU, right-handed, x east, y north, z up; SI units and radians.
Angles in the horizontal plane are mathematical angles measured from x (east)
toward y (north), as in the paper: ``x_dot = v cos(psi)``, ``y_dot = v sin(psi)``.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, replace

from ..core.state import AircraftState, Vec3
from ..core.units import DEG

__all__ = [
    "DEFAULT_TIE_TOLERANCE_DEG",
    "DEFAULT_TIE_TOLERANCE_RAD",
    "AircraftState",
    "GuidanceCommand",
    "Mode",
    "Plane",
    "ThreatEstimate",
    "Vec3",
    "normal_accel_enu",
]

#: relative bearings within this of zero are a head-on tie, broken to the right (14 CFR 91.113(e)), deg;
#: the scenario key ``guidance.tie_tolerance_deg`` and both laws' parameters default to it
DEFAULT_TIE_TOLERANCE_DEG = 1e-4
DEFAULT_TIE_TOLERANCE_RAD = DEFAULT_TIE_TOLERANCE_DEG * DEG


#: a 6x6 covariance of ``[x, y, z, vx, vy, vz]`` (ENU, m and m/s), as nested tuples
Covariance6 = tuple[tuple[float, ...], ...]


@dataclass(frozen=True, slots=True, eq=False)
class ThreatEstimate(AircraftState):
    """What the law is told of an intruder on tracks: the estimate, its covariance and its track's age.

    An :class:`AircraftState` (so every law flies it as it flies the truth) with what the
    uncertainty-aware laws (:mod:`.uncertainty`) read: the covariance of the *relative* state the law
    uses, ``[position, velocity]`` of the intruder minus the ownship's, which is the track's covariance
    plus any ownship navigation error (none where the ownship's state is known exactly, as here). A
    plain :class:`AircraftState` is perfect information: zero covariance, a track as mature as can be.

    Attributes
    ----------
    covariance:
        6x6 covariance of ``[x, y, z, vx, vy, vz]`` of the relative state, ENU, SI units (a 2D track's
        vertical rows and columns are zero).
    updates:
        Measurements the track has used.
    age_s:
        Time since the track's first measurement, s.
    """

    covariance: Covariance6 = ((0.0,) * 6,) * 6
    updates: int = 0
    age_s: float = 0.0

    def horizontal_miss_variance(self, nx: float, ny: float, t_s: float) -> tuple[float, float]:
        """Variances along the horizontal unit vector ``(nx, ny)`` of the position and of the velocity times ``t_s``.

        ``(n' P_pp n, t^2 n' P_vv n)``: the two parts of the error of the predicted miss distance across the
        relative motion ``t_s`` ahead (their cross term is left to the caller: see
        :func:`.uncertainty.miss_sigmas`).
        """
        c = self.covariance
        pp = nx * nx * c[0][0] + 2.0 * nx * ny * c[0][1] + ny * ny * c[1][1]
        vv = nx * nx * c[3][3] + 2.0 * nx * ny * c[3][4] + ny * ny * c[4][4]
        return max(pp, 0.0), max(vv, 0.0) * t_s * t_s


class Mode(enum.IntEnum):
    """Guidance mode of Table 1."""

    NAVIGATION = 0  #: fly toward the goal
    AVOIDANCE = 1  #: steer the relative velocity to the collision avoidance vector


class Plane(enum.IntEnum):
    """Plane of a 3D avoidance (Eq. 73); 2D avoidance is always horizontal."""

    NONE = 0
    HORIZONTAL = 1
    VERTICAL = 2


@dataclass(frozen=True, slots=True)
class GuidanceCommand:
    """One guidance output: two acceleration components normal to a reference velocity.

    The reference velocity ``u`` is the relative velocity ``v - v_T`` of the threat in
    avoidance mode, and the ownship's own velocity in navigation mode. The command
    acts normal to ``u`` so that ``|u|`` is unchanged by it:

    * ``a_h_mps2`` along the horizontal normal ``n_h = (-u_y, u_x, 0) / |u_xy|``,
      positive to the left of ``u`` (counter-clockwise seen from above); it turns the
      horizontal direction of ``u`` at ``a_h / |u_xy|`` rad/s.
    * ``a_v_mps2`` along the vertical normal
      ``n_v = (-u_x u_z, -u_y u_z, |u_xy|^2) / (|u| |u_xy|)``, positive up; it turns
      the elevation of ``u`` at ``a_v / |u|`` rad/s;
    * ``a_along_mps2`` along ``u`` itself: it changes ``|u|`` at that rate. A law whose
      reference is the ownship's own velocity changes its speed with it; PNCAG leaves it
      zero (its command is normal to ``v_rel``, Eqs. 1, 39-40).

    :meth:`accel_enu` is the command as one ENU acceleration, what a flight model flies.

    Attributes
    ----------
    mode:
        Navigation or avoidance.
    threat:
        Index of the intruder being avoided, or ``None`` in navigation mode.
    a_h_mps2, a_v_mps2:
        The two components, m/s^2.
    reference_velocity_mps:
        The velocity ``u`` the components are normal to, m/s (ENU).
    plane:
        The plane the avoidance acts in (``Plane.NONE`` in navigation mode).
    side:
        +1 for an avoidance to the left of the line of sight, -1 to the right,
        0 when no horizontal side applies.
    a_along_mps2:
        The component along ``u``, m/s^2 (0 for PNCAG).
    """

    mode: Mode
    threat: int | None
    a_h_mps2: float
    a_v_mps2: float
    reference_velocity_mps: Vec3
    plane: Plane = Plane.NONE
    side: int = 0
    a_along_mps2: float = 0.0

    def accel_enu(self) -> Vec3:
        """The command as an ENU acceleration vector, m/s^2."""
        a = normal_accel_enu(self.reference_velocity_mps, self.a_h_mps2, self.a_v_mps2)
        if self.a_along_mps2 == 0.0:
            return a
        ux, uy, uz = self.reference_velocity_mps
        un = math.sqrt(ux * ux + uy * uy + uz * uz)
        if un == 0.0:
            return a
        k = self.a_along_mps2 / un
        return (a[0] + k * ux, a[1] + k * uy, a[2] + k * uz)


def normal_accel_enu(u: Vec3, a_h: float, a_v: float) -> Vec3:
    """ENU vector of the components ``a_h``, ``a_v`` normal to ``u`` (see :class:`GuidanceCommand`).

    A vertical ``u`` has no horizontal direction; its horizontal normal is taken
    as east and its vertical normal as north, so the result stays finite.
    """
    ux, uy, uz = u
    uxy = math.hypot(ux, uy)
    un = math.hypot(uxy, uz)
    if uxy <= 1e-12 * un or uxy == 0.0:
        return (a_h, a_v, 0.0)
    cx, cy = ux / uxy, uy / uxy  # unit horizontal direction of u
    sg, cg = uz / un, uxy / un  # sine and cosine of its elevation
    return (-a_h * cy - a_v * sg * cx, a_h * cx - a_v * sg * cy, a_v * cg)


def bounded_command(cmd: GuidanceCommand, limit_mps2: float) -> GuidanceCommand:
    """``cmd`` scaled down, direction kept, so that its magnitude (normal and along parts) is at most the limit."""
    mag = math.hypot(cmd.a_h_mps2, cmd.a_v_mps2, cmd.a_along_mps2)
    if mag <= limit_mps2:
        return cmd
    k = limit_mps2 / mag
    return replace(cmd, a_h_mps2=cmd.a_h_mps2 * k, a_v_mps2=cmd.a_v_mps2 * k, a_along_mps2=cmd.a_along_mps2 * k)


def coasted(last_seen: AircraftState, last_seen_t_s: float, t_s: float) -> AircraftState:
    """A lost track's last estimate carried to ``t_s`` at its constant velocity (how both laws coast a threat).

    A :class:`ThreatEstimate` stays one: its covariance is carried by the same motion, ``F P F'`` (no
    process noise: a lower bound on the coasted error), and its age grows.
    """
    dt = t_s - last_seen_t_s
    q, w = last_seen.position_m, last_seen.velocity_mps
    position = (q[0] + w[0] * dt, q[1] + w[1] * dt, q[2] + w[2] * dt)
    if not isinstance(last_seen, ThreatEstimate):
        return AircraftState(position, w)
    return ThreatEstimate(
        position, w, constant_velocity_covariance(last_seen.covariance, dt), last_seen.updates, last_seen.age_s + dt
    )


def constant_velocity_covariance(c: Covariance6, dt: float) -> Covariance6:
    """``F P F'`` for the constant-velocity transition ``F = [[I, dt I], [0, I]]`` of a 6x6 covariance."""
    # rows of F P: position rows gain dt times the velocity rows
    fp = [[c[i][j] + dt * c[i + 3][j] for j in range(6)] if i < 3 else list(c[i]) for i in range(6)]
    # (F P) F': position columns gain dt times the velocity columns
    return tuple(tuple(fp[i][j] + dt * fp[i][j + 3] if j < 3 else fp[i][j] for j in range(6)) for i in range(6))
