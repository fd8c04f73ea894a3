"""Intruder motion: what every intruder provides to the truth, the sensors and the metrics.

Two kinds: :class:`Intruder`, straight or in a steady turn from its initial state (the
paper's obstacles), and :class:`TrajectoryIntruder`, which flies a given time history (a
table of times and positions, optionally velocities; or piecewise-constant rates of speed,
climb and turn, integrated once). Both satisfy :class:`IntruderMotion`. Frame: ENU, SI units,
radians; ``psi`` from east toward north.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from ..core.frames import velocity_from_angles
from ..core.state import AircraftState, Vec3
from .tables import hermite_track, integrate_rates

__all__ = ["Intruder", "IntruderMotion", "TrajectoryIntruder"]


class IntruderMotion(Protocol):
    """An intruder's true motion."""

    name: str
    cooperative: bool

    @property
    def position_m(self) -> Vec3:
        """Position at t = 0, m (ENU)."""
        ...

    def state_at(self, t_s: float) -> AircraftState:
        """True state at time ``t_s``."""
        ...

    def track(self, t_s) -> tuple[np.ndarray, np.ndarray]:
        """Positions and velocities at the times ``t_s`` (array): two arrays of shape (n, 3)."""
        ...


@dataclass(frozen=True)
class Intruder:
    """A constant-velocity intruder (SI, radians)."""

    name: str
    position_m: Vec3
    speed_mps: float
    psi_rad: float
    gamma_rad: float
    cooperative: bool = True
    turn_rate_rad_s: float = 0.0
    #: its own law (``none``: it holds its path; ``pncag``, ``mvp``: it flies the law, :mod:`pncag_fdm.sim.traffic`)
    avoidance: str = "none"

    @functools.cached_property
    def velocity_mps(self) -> Vec3:
        """Initial velocity (the velocity throughout, without a turn); reckoned once (the fields are frozen)."""
        return velocity_from_angles(self.speed_mps, self.psi_rad, self.gamma_rad)

    def state_at(self, t_s: float) -> AircraftState:
        """Truth state at time ``t_s``: straight, or a steady turn at ``turn_rate_rad_s`` (positive left)."""
        p = self.position_m
        w = self.turn_rate_rad_s
        if w == 0.0:
            v = self.velocity_mps
            return AircraftState((p[0] + v[0] * t_s, p[1] + v[1] * t_s, p[2] + v[2] * t_s), v)
        vh = self.speed_mps * math.cos(self.gamma_rad)
        vz = self.speed_mps * math.sin(self.gamma_rad)
        psi = self.psi_rad + w * t_s
        r = vh / w
        pos = (
            p[0] + r * (math.sin(psi) - math.sin(self.psi_rad)),
            p[1] - r * (math.cos(psi) - math.cos(self.psi_rad)),
            p[2] + vz * t_s,
        )
        return AircraftState(pos, (vh * math.cos(psi), vh * math.sin(psi), vz))

    def track(self, t_s):
        """Positions and velocities at the times ``t_s`` (array): two arrays of shape (n, 3)."""
        t = np.asarray(t_s, dtype=float)
        p = np.asarray(self.position_m)
        w = self.turn_rate_rad_s
        vh = self.speed_mps * math.cos(self.gamma_rad)
        vz = self.speed_mps * math.sin(self.gamma_rad)
        if w == 0.0:
            v = np.asarray(self.velocity_mps)
            return p + np.outer(t, v), np.tile(v, (len(t), 1))
        psi = self.psi_rad + w * t
        r = vh / w
        pos = np.column_stack(
            [
                p[0] + r * (np.sin(psi) - math.sin(self.psi_rad)),
                p[1] - r * (np.cos(psi) - math.cos(self.psi_rad)),
                p[2] + vz * t,
            ]
        )
        vel = np.column_stack([vh * np.cos(psi), vh * np.sin(psi), np.full_like(t, vz)])
        return pos, vel


@dataclass(frozen=True, eq=False)
class TrajectoryIntruder:
    """An intruder that flies a table of times and ENU states.

    Between the table's times the position is a cubic: Hermite through the given velocities when
    the table has them, else the cubic spline through the positions (``not-a-knot`` ends), so the
    velocity is continuous. Before the first time and after the last the intruder flies straight
    at the velocity there. Times must increase strictly; at least two rows.

    Attributes
    ----------
    name, cooperative:
        As :class:`Intruder`.
    times_s:
        The table's times, s, increasing.
    positions_m:
        ENU positions at those times, m, shape (n, 3).
    velocities_mps:
        ENU velocities at those times, m/s, shape (n, 3), or ``None`` (taken from the spline).

    The tables are given as sequences or arrays and kept as read-only float arrays; two trajectory
    intruders are equal only if they are the same object.
    """

    name: str
    times_s: np.ndarray
    positions_m: np.ndarray
    velocities_mps: np.ndarray | None = None
    cooperative: bool = True
    #: ``None``: Hermite on the table's velocities (:func:`~.tables.hermite_track`); an array: Hermite on a
    #: two-row table's secant velocity; a pair: SciPy's not-a-knot spline of the positions and its derivative
    _spline: object = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for name in ("times_s", "positions_m", "velocities_mps"):
            value = getattr(self, name)
            if value is not None:
                arr = np.array(value, dtype=float)  # a copy: the table cannot change behind the spline
                arr.setflags(write=False)
                object.__setattr__(self, name, arr)
        t = self.times_s
        p = self.positions_m
        if t.ndim != 1 or len(t) < 2:
            raise ValueError("a trajectory needs at least two times")
        if p.shape != (len(t), 3):
            raise ValueError(f"positions_m must have shape ({len(t)}, 3), got {p.shape}")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(p))):
            raise ValueError("a trajectory's times and positions must be finite")
        if not np.all(np.diff(t) > 0.0):
            raise ValueError("a trajectory's times must increase strictly")
        if self.velocities_mps is not None:
            v = self.velocities_mps
            if v.shape != p.shape or not np.all(np.isfinite(v)):
                raise ValueError(f"velocities_mps must be finite with shape {p.shape}")
        elif len(t) == 2:
            v = np.tile((p[1] - p[0]) / (t[1] - t[0]), (2, 1))
            object.__setattr__(self, "_spline", v)
        else:
            from scipy.interpolate import CubicSpline

            spline = CubicSpline(t, p, axis=0, bc_type="not-a-knot")
            object.__setattr__(self, "_spline", (spline, spline.derivative()))

    @classmethod
    def from_rates(
        cls,
        name: str,
        position_m: Vec3,
        speed_mps: float,
        psi_rad: float,
        gamma_rad: float,
        times_s,
        speed_rate_mps2,
        vertical_rate_mps,
        turn_rate_rad_s,
        *,
        cooperative: bool = True,
        substeps: int = 20,
    ) -> TrajectoryIntruder:
        """Integrate piecewise-constant controls into a table (the encounter models' form).

        Over ``[times_s[k], times_s[k+1])`` the airspeed changes at ``speed_rate_mps2[k]``, the
        vertical rate is ``vertical_rate_mps[k]`` and the heading turns at ``turn_rate_rad_s[k]``
        (positive counter-clockwise, as ``psi``); the horizontal speed is ``sqrt(v^2 - h_dot^2)``.
        The first vertical rate replaces the one of ``gamma_rad``. Each interval is integrated in
        ``substeps`` steps (Simpson's rule on the velocity) and recorded with its velocities.
        """
        t = np.asarray(times_s, dtype=float)
        n = len(t)
        if t.ndim != 1 or n < 2:
            raise ValueError(f"from_rates needs at least two times (one interval of controls), got {t.size}")
        rates = [np.ascontiguousarray(np.broadcast_to(np.asarray(r, dtype=float), (n - 1,))) for r in
                 (speed_rate_mps2, vertical_rate_mps, turn_rate_rad_s)]  # fmt: skip
        x, y, z = (float(c) for c in position_m)
        times, pos, vel = integrate_rates(x, y, z, float(speed_mps), float(psi_rad), t, *rates, int(substeps))
        return cls(name, times, pos, vel, cooperative)

    @property
    def position_m(self) -> Vec3:
        return self.state_at(0.0).position_m

    def track(self, t_s):
        t = np.asarray(t_s, dtype=float)
        if not isinstance(self._spline, tuple):  # a Hermite table: its velocities, or a two-row table's
            v = self.velocities_mps if self._spline is None else self._spline
            return hermite_track(self.times_s, self.positions_m, v, np.ascontiguousarray(t.reshape(-1)))
        spline, deriv = self._spline
        inside = np.clip(t, self.times_s[0], self.times_s[-1])
        v = deriv(inside)
        return spline(inside) + v * (t - inside)[:, None], v  # straight beyond the table's ends

    def state_at(self, t_s: float) -> AircraftState:
        p, v = self.track(np.array([float(t_s)]))
        return AircraftState(tuple(float(c) for c in p[0]), tuple(float(c) for c in v[0]))
