r"""The paper's idealized point-mass model (Eqs. 35-38) and its 3D extension.

2D, Section 5, with the ``1/v`` of Eq. (38) restored:

.. math::

    \dot x = v\cos\psi,\quad \dot y = v\sin\psi,\quad
    \dot v = -a\sin(\psi_{rel} - \psi),\quad \dot\psi = a\cos(\psi_{rel}-\psi)/v,

where ``a`` acts normal to the relative velocity ``v_rel = v - v_T``; the ownship's
speed changes (Eq. 37) and :math:`\dot\psi_{rel} = a / v_{rel}`, so ``|v_rel|`` is
constant while the intruder flies at constant velocity.

3D: the ownship state is position, speed ``v``, heading ``psi`` and flight-path angle
``gamma``, with ``x_dot = v cos(gamma) cos(psi)``, ``y_dot = v cos(gamma) sin(psi)``,
``z_dot = v sin(gamma)``. The command is the pair ``(a_h, a_v)`` normal to a
reference velocity ``u`` (``v_rel`` in avoidance, ``v`` in navigation), decomposed as
in :class:`~pncag_fdm.guidance.types.GuidanceCommand`: ``a_h`` along the horizontal
normal of ``u``, ``a_v`` along its vertical normal. The ENU acceleration ``a`` then
changes the ownship's state by projection on its own axes:

.. math::

    \dot v = \mathbf a\cdot\hat t,\quad
    \dot\psi = \frac{\mathbf a\cdot\hat h}{v\cos\gamma},\quad
    \dot\gamma = \frac{\mathbf a\cdot\hat n}{v},

with :math:`\hat t = (\cos\gamma\cos\psi, \cos\gamma\sin\psi, \sin\gamma)`,
:math:`\hat h = (-\sin\psi, \cos\psi, 0)`,
:math:`\hat n = (-\sin\gamma\cos\psi, -\sin\gamma\sin\psi, \cos\gamma)`.
In 2D (``gamma = 0``, ``a_v = 0``) these are Eqs. (35)-(38).

Two integrators of the same model:

* :class:`PointMass`, fixed step with the command held between guidance updates
  (zero-order hold of ``a_h``, ``a_v`` and of the reference frame's velocity
  ``v_T = v - u``). Between updates it integrates in the reference velocity's polar
  coordinates: ``u`` keeps its magnitude ``U``, its heading turns at
  ``a_h / (U cos gamma_u)`` and its elevation at ``a_v / U``, and the ownship moves at
  ``v_T + u``. This is the model above written about the moving reference frame; a step
  with only one of the two components is an exact arc, one with both is classical RK4.
  ``|v_rel|`` is constant to rounding.
* :func:`rhs_continuous` evaluates the state derivative in ``(x, y, z, v, psi, gamma)``
  with the law evaluated at every call, for :mod:`scipy.integrate.solve_ivp`
  (see :mod:`pncag_fdm.sim.continuous`): the continuous law, an independent check of the
  fixed-step form.
"""

from __future__ import annotations

import math

import numpy as np

from ..core.frames import velocity_from_angles
from ..core.state import AircraftState, Vec3
from ..guidance.types import GuidanceCommand

_COS_FLOOR = 1e-9


class PointMass:
    """Fixed-step point-mass ownship with zero-order-hold commands.

    Parameters
    ----------
    dt_s:
        Integration step, s.
    wind_enu_mps:
        Constant wind (velocity of the air, ENU), m/s. The speed and angles given to
        :meth:`reset` are relative to the air, and the ground velocity is that plus the wind.
        A constant wind adds no acceleration, so the equations of motion are unchanged in
        ground terms: each command turns the velocity relative to its reference frame (the
        ownship's ground velocity in navigation mode, so the ground speed is held there, not
        the airspeed as on JSBSim).
    """

    def __init__(self, dt_s: float, wind_enu_mps: Vec3 = (0.0, 0.0, 0.0)):
        if not (math.isfinite(dt_s) and dt_s > 0.0):
            raise ValueError(f"dt_s must be a positive finite number, got {dt_s!r}")
        self.dt_s = float(dt_s)
        self.wind_enu_mps = tuple(float(w) for w in wind_enu_mps)
        self.time_s = 0.0
        self._pos = [0.0, 0.0, 0.0]
        self._vt = (0.0, 0.0, 0.0)
        self._u_speed = 0.0
        self._u_psi = 0.0
        self._u_gamma = 0.0
        self._a_h = 0.0
        self._a_v = 0.0
        self._a_along = 0.0

    def reset(self, *, position_m: Vec3, speed_mps: float, psi_rad: float, gamma_rad: float) -> AircraftState:
        """Start a new flight at the given air-relative state, with no command."""
        self.time_s = 0.0
        self._pos = [float(c) for c in position_m]
        # the reference frame of the held command starts as the air mass
        self._vt = self.wind_enu_mps
        self._u_speed = float(speed_mps)
        self._u_psi = float(psi_rad)
        self._u_gamma = float(gamma_rad)
        self._a_h = 0.0
        self._a_v = 0.0
        self._a_along = 0.0
        return self.state()

    def velocity(self) -> Vec3:
        """Current ownship ENU velocity, m/s."""
        ux, uy, uz = velocity_from_angles(self._u_speed, self._u_psi, self._u_gamma)
        return (self._vt[0] + ux, self._vt[1] + uy, self._vt[2] + uz)

    def state(self) -> AircraftState:
        """Current ownship state."""
        return AircraftState(position_m=tuple(self._pos), velocity_mps=self.velocity())

    def set_command(self, command: GuidanceCommand) -> None:
        """Hold ``command`` until the next call: its components and its reference frame's velocity."""
        v = self.velocity()
        ux, uy, uz = command.reference_velocity_mps
        # the reference frame moves at v_T = v - u; u is re-expressed from the current velocity
        self._vt = (v[0] - ux, v[1] - uy, v[2] - uz)
        uxy = math.hypot(ux, uy)
        self._u_speed = math.hypot(uxy, uz)
        self._u_psi = math.atan2(uy, ux)
        self._u_gamma = math.atan2(uz, uxy)
        self._a_h = float(command.a_h_mps2)
        self._a_v = float(command.a_v_mps2)
        self._a_along = float(command.a_along_mps2)

    def telemetry_columns(self) -> dict[str, np.ndarray]:
        """The point-mass model records no columns beyond the state."""
        return {}

    def advance(self, n_steps: int) -> list[tuple[float, float, float, float, float, float, float]]:
        """Integrate ``n_steps`` steps; returns ``(t, x, y, z, vx, vy, vz)`` after each step."""
        h = self.dt_s
        h2 = 0.5 * h
        h6 = h / 6.0
        x, y, z = self._pos
        vtx, vty, vtz = self._vt
        U = self._u_speed
        psi = self._u_psi
        gam = self._u_gamma
        t = self.time_s
        out = []
        cos, sin = math.cos, math.sin
        if self._a_along != 0.0:
            return self._advance_general(n_steps)
        if U <= 0.0:
            kh = kv = 0.0
            U = 0.0
        else:
            kh = self._a_h / U
            kv = self._a_v / U
        if kv == 0.0:
            return self._advance_level_turn(n_steps, kh)
        if kh == 0.0:
            return self._advance_pull(n_steps, kv)
        for _ in range(n_steps):
            g2 = gam + h2 * kv
            g4 = gam + h * kv
            cg1, sg1 = cos(gam), sin(gam)
            if kv == 0.0:
                cg2 = cg4 = cg1
                sg2 = sg4 = sg1
            else:
                cg2, sg2 = cos(g2), sin(g2)
                cg4, sg4 = cos(g4), sin(g4)
            k1 = kh / max(cg1, _COS_FLOOR)
            k2 = kh / max(cg2, _COS_FLOOR)
            k4 = kh / max(cg4, _COS_FLOOR)
            p2 = psi + h2 * k1
            p3 = psi + h2 * k2
            p4 = psi + h * k2
            c1, s1 = cos(psi), sin(psi)
            c2, s2 = cos(p2), sin(p2)
            c3, s3 = cos(p3), sin(p3)
            c4, s4 = cos(p4), sin(p4)
            x += h * vtx + h6 * U * (cg1 * c1 + 2.0 * cg2 * (c2 + c3) + cg4 * c4)
            y += h * vty + h6 * U * (cg1 * s1 + 2.0 * cg2 * (s2 + s3) + cg4 * s4)
            z += h * vtz + h6 * U * (sg1 + 4.0 * sg2 + sg4)
            psi += h6 * (k1 + 4.0 * k2 + k4)
            gam = g4
            t += h
            cg = cos(gam)
            out.append((t, x, y, z, vtx + U * cg * cos(psi), vty + U * cg * sin(psi), vtz + U * sin(gam)))
        self._pos = [x, y, z]
        self._u_psi = psi
        self._u_gamma = gam
        self.time_s = t
        return out

    def _advance_general(self, n_steps: int) -> list[tuple]:
        """Classical RK4 steps of ``u``'s polar state with the along-track channel.

        ``U_dot = a_along``, ``psi_u_dot = a_h / (U cos gamma_u)``, ``gamma_u_dot = a_v / U``, the
        position moving at ``v_T + u``. A speed that would fall to zero stops at zero.
        """
        h = self.dt_s
        x, y, z = self._pos
        vtx, vty, vtz = self._vt
        U, psi, gam = self._u_speed, self._u_psi, self._u_gamma
        a_h, a_v, a_t = self._a_h, self._a_v, self._a_along
        t = self.time_s
        cos, sin = math.cos, math.sin

        def deriv(uu, pp, gg):
            cg = cos(gg)
            uu = max(uu, 1e-9)
            return (
                vtx + uu * cg * cos(pp),
                vty + uu * cg * sin(pp),
                vtz + uu * sin(gg),
                a_t,
                a_h / (uu * max(cg, _COS_FLOOR)),
                a_v / uu,
            )

        out = []
        for _ in range(n_steps):
            k1 = deriv(U, psi, gam)
            k2 = deriv(U + 0.5 * h * k1[3], psi + 0.5 * h * k1[4], gam + 0.5 * h * k1[5])
            k3 = deriv(U + 0.5 * h * k2[3], psi + 0.5 * h * k2[4], gam + 0.5 * h * k2[5])
            k4 = deriv(U + h * k3[3], psi + h * k3[4], gam + h * k3[5])
            inc = [h / 6.0 * (a + 2.0 * b + 2.0 * c + d) for a, b, c, d in zip(k1, k2, k3, k4, strict=True)]
            x, y, z = x + inc[0], y + inc[1], z + inc[2]
            U, psi, gam = max(U + inc[3], 0.0), psi + inc[4], gam + inc[5]
            t += h
            cg = cos(gam)
            out.append((t, x, y, z, vtx + U * cg * cos(psi), vty + U * cg * sin(psi), vtz + U * sin(gam)))
        self._pos = [x, y, z]
        self._u_speed, self._u_psi, self._u_gamma = U, psi, gam
        self.time_s = t
        return out

    def _advance_pull(self, n_steps: int, kv: float) -> list[tuple]:
        """Exact steps for a held command with no horizontal component.

        With ``a_h = 0`` the heading of ``u`` is constant and its elevation turns at the
        constant rate ``kv = a_v / U``: each step is an exact arc in the vertical plane,
        ``x += h v_Tx + U cos(psi_u) (sin(gamma + kv h) - sin(gamma)) / kv`` (and alike for
        ``y``), ``z += h v_Tz - U (cos(gamma + kv h) - cos(gamma)) / kv``.
        """
        h = self.dt_s
        x, y, z = self._pos
        vtx, vty, vtz = self._vt
        U = self._u_speed
        gam = self._u_gamma
        t = self.time_s
        cp, sp = math.cos(self._u_psi), math.sin(self._u_psi)
        r = U / kv
        cos, sin = math.cos, math.sin
        cg0, sg0 = cos(gam), sin(gam)
        out = []
        for _ in range(n_steps):
            gam += kv * h
            cg1, sg1 = cos(gam), sin(gam)
            d = r * (sg1 - sg0)
            x += h * vtx + d * cp
            y += h * vty + d * sp
            z += h * vtz - r * (cg1 - cg0)
            t += h
            cg0, sg0 = cg1, sg1
            out.append((t, x, y, z, vtx + U * cg1 * cp, vty + U * cg1 * sp, vtz + U * sg1))
        self._pos = [x, y, z]
        self._u_gamma = gam
        self.time_s = t
        return out

    def _advance_level_turn(self, n_steps: int, kh: float) -> list[tuple]:
        """Exact steps for a held command with no vertical component.

        With ``a_v = 0`` the elevation of ``u`` is constant and its heading turns at the
        constant rate ``k = a_h / (U cos gamma_u)``, so each step is an exact arc:
        ``x += h v_Tx + U cos(gamma_u) (sin(psi + k h) - sin(psi)) / k`` (and alike for
        ``y``), ``z += h (v_Tz + U sin(gamma_u))``.
        """
        h = self.dt_s
        x, y, z = self._pos
        vtx, vty, vtz = self._vt
        U = self._u_speed
        psi = self._u_psi
        gam = self._u_gamma
        t = self.time_s
        ucg = U * math.cos(gam)
        uz = U * math.sin(gam)
        dz = h * (vtz + uz)
        vz = vtz + uz
        cg = max(math.cos(gam), _COS_FLOOR)
        k = kh / cg
        cos, sin = math.cos, math.sin
        c0, s0 = cos(psi), sin(psi)
        out = []
        if abs(k * h) < 1e-9:
            # straight: the arc's chord to first order in k h
            for _ in range(n_steps):
                x += h * (vtx + ucg * c0)
                y += h * (vty + ucg * s0)
                z += dz
                t += h
                out.append((t, x, y, z, vtx + ucg * c0, vty + ucg * s0, vz))
            psi += n_steps * k * h
        else:
            r = ucg / k
            for _ in range(n_steps):
                psi += k * h
                c1, s1 = cos(psi), sin(psi)
                x += h * vtx + r * (s1 - s0)
                y += h * vty - r * (c1 - c0)
                z += dz
                t += h
                c0, s0 = c1, s1
                out.append((t, x, y, z, vtx + ucg * c1, vty + ucg * s1, vz))
        self._pos = [x, y, z]
        self._u_psi = psi
        self.time_s = t
        return out


def rhs_continuous(state: np.ndarray | list[float], a_enu: Vec3) -> list[float]:
    """Derivative of ``(x, y, z, v, psi, gamma)`` under the ENU acceleration ``a_enu`` (module docstring)."""
    _, _, _, v, psi, gam = state
    cp, sp, cg, sg = math.cos(psi), math.sin(psi), math.cos(gam), math.sin(gam)
    ax, ay, az = a_enu
    v_dot = ax * cg * cp + ay * cg * sp + az * sg
    psi_dot = (-ax * sp + ay * cp) / (v * max(cg, _COS_FLOOR))
    gam_dot = (-ax * sg * cp - ay * sg * sp + az * cg) / v
    return [v * cg * cp, v * cg * sp, v * sg, v_dot, psi_dot, gam_dot]
