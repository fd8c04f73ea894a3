"""Intruder motion: what every intruder provides to the truth, the sensors and the metrics.

Two kinds: :class:`Intruder`, straight or in a steady turn from its initial state (the
paper's obstacles), and :class:`TrajectoryIntruder`, which flies a given time history (a
table of times and positions, optionally velocities; or piecewise-constant rates of speed,
climb and turn, integrated once). Both satisfy :class:`IntruderMotion`. Frame: ENU, SI units,
radians; ``psi`` from east toward north.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from ..core.frames import velocity_from_angles
from ..core.state import AircraftState, Vec3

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

    @property
    def velocity_mps(self) -> Vec3:
        """Initial velocity (the velocity throughout, without a turn)."""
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
        from scipy.interpolate import CubicHermiteSpline, CubicSpline

        if self.velocities_mps is not None:
            v = np.asarray(self.velocities_mps, dtype=float)
            if v.shape != p.shape or not np.all(np.isfinite(v)):
                raise ValueError(f"velocities_mps must be finite with shape {p.shape}")
            spline = CubicHermiteSpline(t, p, v, axis=0)
        elif len(t) == 2:
            v = np.tile((p[1] - p[0]) / (t[1] - t[0]), (2, 1))
            spline = CubicHermiteSpline(t, p, v, axis=0)
        else:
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
        rates = [np.broadcast_to(np.asarray(r, dtype=float), (n - 1,)) for r in
                 (speed_rate_mps2, vertical_rate_mps, turn_rate_rad_s)]  # fmt: skip
        x, y, z = (float(c) for c in position_m)
        v, psi = float(speed_mps), float(psi_rad)
        hdot = rates[1][0]
        # every substep at once: the speed and heading are sequential sums (np.cumsum adds in order, as a
        # loop would), the velocities and Simpson's increments elementwise, the positions sequential sums
        m = (n - 1) * substeps
        h = np.repeat(np.diff(t) / substeps, substeps)
        a, hd, w = (np.repeat(r, substeps) for r in rates)
        vs = np.cumsum(np.concatenate(([v], h * a)))
        if vs.min() < 0.0:  # the speed would stop at zero: integrate step by step
            return cls._from_rates_stepwise(name, (x, y, z), v, psi, t, rates, substeps, cooperative)
        ps = np.cumsum(np.concatenate(([psi], h * w)))

        def velocity(v, psi, hdot):
            vh = np.sqrt(np.maximum(v * v - hdot * hdot, 0.0))
            return vh * np.cos(psi), vh * np.sin(psi), hdot

        v0 = velocity(vs[:-1], ps[:-1], hd)
        vm = velocity(np.maximum(vs[:-1] + 0.5 * h * a, 0.0), ps[:-1] + 0.5 * h * w, hd)
        v1 = velocity(vs[1:], ps[1:], hd)
        pos = np.empty((m + 1, 3))
        for c, start in enumerate((x, y, z)):
            pos[:, c] = np.cumsum(np.concatenate(([start], h / 6.0 * (v0[c] + 4.0 * vm[c] + v1[c]))))
        first = velocity(np.array([v]), np.array([psi]), hdot)
        vel = np.column_stack([np.concatenate((first[c] if c < 2 else [hdot], v1[c])) for c in range(3)])
        j = np.tile(np.arange(1, substeps + 1), n - 1)
        times = np.concatenate(([t[0]], np.repeat(t[:-1], substeps) + j * h))
        return cls(name, times, pos, vel, cooperative)

    @classmethod
    def _from_rates_stepwise(cls, name, position_m, v, psi, t, rates, substeps, cooperative) -> TrajectoryIntruder:
        """:meth:`from_rates` one substep at a time, for a speed that reaches zero (it stays there)."""
        n = len(t)
        x, y, z = position_m
        hdot = rates[1][0]
        times, pos, vel = [float(t[0])], [(x, y, z)], []

        def velocity(v, psi, hdot):
            vh = math.sqrt(max(v * v - hdot * hdot, 0.0))
            return (vh * math.cos(psi), vh * math.sin(psi), hdot)

        vel.append(velocity(v, psi, hdot))
        for k in range(n - 1):
            a, hdot, w = rates[0][k], rates[1][k], rates[2][k]
            h = (t[k + 1] - t[k]) / substeps
            for j in range(substeps):
                # Simpson's rule on the velocity, whose speed and heading change linearly over the step
                v0 = velocity(v, psi, hdot)
                vm = velocity(max(v + 0.5 * h * a, 0.0), psi + 0.5 * h * w, hdot)
                v, psi = max(v + h * a, 0.0), psi + h * w
                v1 = velocity(v, psi, hdot)
                x += h / 6.0 * (v0[0] + 4.0 * vm[0] + v1[0])
                y += h / 6.0 * (v0[1] + 4.0 * vm[1] + v1[1])
                z += h / 6.0 * (v0[2] + 4.0 * vm[2] + v1[2])
                times.append(float(t[k] + (j + 1) * h))
                pos.append((x, y, z))
                vel.append(v1)
        return cls(name, tuple(times), tuple(pos), tuple(vel), cooperative)

    @property
    def position_m(self) -> Vec3:
        return self.state_at(0.0).position_m

    def track(self, t_s):
        t = np.asarray(t_s, dtype=float)
        spline, deriv = self._spline
        inside = np.clip(t, self.times_s[0], self.times_s[-1])
        v = deriv(inside)
        return spline(inside) + v * (t - inside)[:, None], v  # straight beyond the table's ends

    def state_at(self, t_s: float) -> AircraftState:
        p, v = self.track(np.array([float(t_s)]))
        return AircraftState(tuple(float(c) for c in p[0]), tuple(float(c) for c in v[0]))
