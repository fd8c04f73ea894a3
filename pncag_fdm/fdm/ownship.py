"""The JSBSim aircraft as an ownship model of the simulation loop (:mod:`pncag_fdm.sim.loop`).

The loop asks a model for ``advance(n_steps)``; here that is ``n_steps`` JSBSim frames
(the autopilot runs inside each, in C++) and one recorded sample at the end: the
trajectory of a JSBSim run is sampled at the guidance rate, with the attitude, air
data, surfaces, throttle, achieved acceleration and saturation flags of
:data:`JSBSimAircraft.SAMPLE_COLUMNS` beside it. At the paper's speeds a 20 Hz sample
moves the closest-approach range by less than ``(v dt)^2 / (8 R_p)``, about 1 cm.

The guidance command is saturated here, at the seam, to what the airframe can fly: its
horizontal component normal to the velocity is bounded by the bank limit,
``g tan(bank_max)``, and its vertical component by the load-factor band,
``[(n_min - 1) g, (n_max - 1) g]``; the horizontal along-track part is left to the
autothrottle's speed band. The PNCAG law is singular on the safety boundary (it can ask
for tens of g there); a bounded command keeps that from reaching the loops as an
impulse. ``sat_command`` records when the bound acted.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from ..core.errors import EnvelopeExit
from ..core.geodesy import LocalFrame
from ..core.state import AircraftState
from ..core.units import G0
from ..guidance.types import GuidanceCommand
from .aircraft import JSBSimAircraft
from .profile import AirframeProfile


class JSBSimOwnship:
    """Adapter of :class:`JSBSimAircraft` to the simulation loop's model protocol.

    Parameters
    ----------
    profile:
        Airframe profile.
    frame:
        The scenario's local frame.
    dt_s:
        JSBSim frame, s.
    along_track:
        ``"drop"`` or ``"autothrottle"`` (see :class:`JSBSimAircraft`).
    wind_enu_mps, turbulence_severity, turbulence_seed:
        Environment applied at every :meth:`reset`.
    aircraft:
        An existing :class:`JSBSimAircraft` to reuse (one FDM per worker); built when ``None``.
    telemetry:
        Record the airframe's :data:`JSBSimAircraft.SAMPLE_COLUMNS` and ``sat_command`` at every sample
        (default). Without, a sample reads the state alone and :meth:`telemetry_columns` is empty: what a
        campaign flight that keeps no trajectory needs (its row reads the state and the commands only).
    """

    def __init__(
        self,
        profile: AirframeProfile,
        *,
        frame: LocalFrame,
        dt_s: float = 1.0 / 120.0,
        along_track: str = "autothrottle",
        wind_enu_mps: Sequence[float] = (0.0, 0.0, 0.0),
        turbulence_severity: int = 0,
        turbulence_seed: int = 0,
        aircraft: JSBSimAircraft | None = None,
        telemetry: bool = True,
    ):
        if along_track not in ("drop", "autothrottle"):
            raise ValueError(f"along_track must be 'drop' or 'autothrottle', got {along_track!r}")
        self.aircraft = aircraft or JSBSimAircraft(profile, frame=frame, dt_s=dt_s, along_track=along_track)
        # a reused FDM flies this run's choice: JSBSimAircraft.reset reads it
        self.aircraft.along_track = along_track
        self.dt_s = self.aircraft.dt_s
        self._env = dict(
            wind_enu_mps=tuple(wind_enu_mps), turbulence_severity=turbulence_severity, turbulence_seed=turbulence_seed
        )
        self._samples: list[tuple[float, ...]] = []
        self._sat: list[float] = []
        self._sat_now = 0.0
        self.telemetry = bool(telemetry)
        lim = self.aircraft.profile.limits
        self._a_h_max = G0 * math.tan(lim.bank_max_rad)
        self._a_v_band = ((lim.load_factor_min - 1.0) * G0, (lim.load_factor_max - 1.0) * G0)

    def reset(self, *, position_m, speed_mps, psi_rad, gamma_rad) -> AircraftState:
        """Trim at the initial condition (raises :class:`~pncag_fdm.core.errors.TrimError`)."""
        self.aircraft.reset(
            position_m=position_m, speed_mps=speed_mps, psi_rad=psi_rad, gamma_rad=gamma_rad, **self._env
        )
        st, values = self._sample()
        self._samples = [values]
        self._sat = [0.0]
        self._sat_now = 0.0
        self._state = st
        return st

    def _sample(self) -> tuple[AircraftState, tuple[float, ...]]:
        """The state and, with telemetry, the sample's values (without, an empty tuple)."""
        if self.telemetry:
            return self.aircraft.sample()
        return self.aircraft.state(), ()

    def state(self) -> AircraftState:
        return self._state

    def bounded(self, a_enu, v_enu) -> tuple[tuple[float, float, float], bool]:
        """``a_enu`` with its parts bounded as the module docstring says, and whether they were.

        The parts are those the autopilot flies: the horizontal component normal to the
        velocity (bank), the vertical component (flight path), and the horizontal along-track
        component (speed), which is kept.
        """
        vx, vy, _ = v_enu
        vxy = math.hypot(vx, vy)
        if vxy == 0.0:
            return tuple(a_enu), False
        cx, cy = vx / vxy, vy / vxy
        ax, ay, az = a_enu
        along = ax * cx + ay * cy
        a_h = -ax * cy + ay * cx
        a_h2 = max(-self._a_h_max, min(self._a_h_max, a_h))
        az2 = max(self._a_v_band[0], min(self._a_v_band[1], az))
        if a_h2 == a_h and az2 == az:
            return (ax, ay, az), False
        return (along * cx - a_h2 * cy, along * cy + a_h2 * cx, az2), True

    def set_command(self, command: GuidanceCommand) -> None:
        a, sat = self.bounded(command.accel_enu(), self._state.velocity_mps)
        self._sat_now = 1.0 if sat else 0.0
        self.aircraft.set_command(accel_enu_mps2=a)

    @property
    def command_bounds(self) -> tuple[float, float, float]:
        """The seam's bounds, m/s^2: the horizontal normal component's ``g tan(bank_max)`` and the vertical
        component's band ``[(n_min - 1) g, (n_max - 1) g]`` (:meth:`bounded`)."""
        return self._a_h_max, self._a_v_band[0], self._a_v_band[1]

    def write_command(self, accel_enu, saturated: bool, east: float, north: float, up: float) -> None:
        """:meth:`set_command` for a command already bounded and projected by the caller (``accel_enu`` the
        bounded ENU vector, ``saturated`` whether the bound acted, ``east``, ``north``, ``up`` its projection):
        :meth:`JSBSimAircraft.write_command`."""
        self._sat_now = 1.0 if saturated else 0.0
        self.aircraft.write_command(accel_enu, east, north, up)

    def advance(self, n_steps: int) -> list[tuple[float, ...]]:
        """Fly ``n_steps`` frames; one row ``(t, x, y, z, vx, vy, vz)`` at the end.

        Raises :class:`~pncag_fdm.core.errors.EnvelopeExit` with ``rows`` holding the last
        sample before the exit.
        """
        ac = self.aircraft
        try:
            ac.run(n_steps)
        except EnvelopeExit as exc:
            try:
                st, values = self._sample()
            except EnvelopeExit:
                exc.rows = []
                raise exc from None
            self._samples.append(values)
            self._sat.append(self._sat_now)
            exc.rows = [(ac.time_s, *st.position_m, *st.velocity_mps)]
            raise
        st, values = self._sample()
        self._state = st
        self._samples.append(values)
        self._sat.append(self._sat_now)
        return [(ac.time_s, *st.position_m, *st.velocity_mps)]

    def telemetry_columns(self) -> dict[str, list[float]]:
        """The recorded samples as columns, the initial sample first (none without telemetry)."""
        if not self.telemetry:
            return {}
        names = JSBSimAircraft.SAMPLE_COLUMNS
        cols = {name: [s[i] for s in self._samples] for i, name in enumerate(names)}
        cols["sat_command"] = list(self._sat)
        return cols
