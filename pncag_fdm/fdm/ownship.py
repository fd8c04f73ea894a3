"""The JSBSim aircraft as an ownship model of the simulation loop (:mod:`pncag_fdm.simulation`).

The loop asks a model for ``advance(n_steps)``; here that is ``n_steps`` JSBSim frames
(the autopilot runs inside each, in C++) and one recorded sample at the end: the
trajectory of a JSBSim run is sampled at the guidance rate, with the attitude, air
data, surfaces, throttle, achieved acceleration and saturation flags of
:data:`JSBSimAircraft.SAMPLE_COLUMNS` beside it. At the paper's speeds a 20 Hz sample
moves the closest-approach range by less than ``(v dt)^2 / (8 R_p)``, about 1 cm.
"""

from __future__ import annotations

from collections.abc import Sequence

from ..errors import EnvelopeExit
from ..geodesy import LocalFrame
from ..guidance.types import AircraftState, GuidanceCommand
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
    """

    def __init__(
        self,
        profile: AirframeProfile,
        *,
        frame: LocalFrame,
        dt_s: float = 1.0 / 120.0,
        along_track: str = "drop",
        wind_enu_mps: Sequence[float] = (0.0, 0.0, 0.0),
        turbulence_severity: int = 0,
        turbulence_seed: int = 0,
        aircraft: JSBSimAircraft | None = None,
    ):
        self.aircraft = aircraft or JSBSimAircraft(profile, frame=frame, dt_s=dt_s, along_track=along_track)
        self.dt_s = self.aircraft.dt_s
        self._env = dict(wind_enu_mps=tuple(wind_enu_mps), turbulence_severity=turbulence_severity,
                         turbulence_seed=turbulence_seed)
        self._samples: list[tuple[float, ...]] = []

    def reset(self, *, position_m, speed_mps, psi_rad, gamma_rad) -> AircraftState:
        """Trim at the initial condition (raises :class:`~pncag_fdm.errors.TrimError`)."""
        self.aircraft.reset(position_m=position_m, speed_mps=speed_mps, psi_rad=psi_rad, gamma_rad=gamma_rad,
                            **self._env)
        st, values = self.aircraft.sample()
        self._samples = [values]
        self._state = st
        return st

    def state(self) -> AircraftState:
        return self._state

    def set_command(self, command: GuidanceCommand) -> None:
        self.aircraft.set_command(command)

    def advance(self, n_steps: int) -> list[tuple[float, ...]]:
        """Fly ``n_steps`` frames; one row ``(t, x, y, z, vx, vy, vz)`` at the end.

        Raises :class:`~pncag_fdm.errors.EnvelopeExit` with ``rows`` holding the last
        sample before the exit.
        """
        ac = self.aircraft
        try:
            ac.run(n_steps)
        except EnvelopeExit as exc:
            try:
                st, values = ac.sample()
            except EnvelopeExit:
                exc.rows = []
                raise exc from None
            self._samples.append(values)
            exc.rows = [(ac.time_s, *st.position_m, *st.velocity_mps)]
            raise
        st, values = ac.sample()
        self._state = st
        self._samples.append(values)
        return [(ac.time_s, *st.position_m, *st.velocity_mps)]

    def telemetry_columns(self) -> dict[str, list[float]]:
        """The recorded samples as columns, the initial sample first."""
        names = JSBSimAircraft.SAMPLE_COLUMNS
        return {name: [s[i] for s in self._samples] for i, name in enumerate(names)}
