"""The seams of the simulation loop: the ownship model and the intruder information source.

The guidance law's seam is :class:`pncag_fdm.guidance.protocol.GuidanceLaw`. Each protocol
states everything the loop asks of its part; the loop asks nothing else (no optional
methods looked up at run time).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Protocol

import numpy as np

from ..core.state import AircraftState
from ..guidance.types import GuidanceCommand

#: one sample of the ownship: ``(t, x, y, z, vx, vy, vz)``, s, m and m/s (ENU)
Row = tuple[float, float, float, float, float, float, float]


class OwnshipModel(Protocol):
    """A flight model of the ownship: :class:`~pncag_fdm.dynamics.point_mass.PointMass`,
    :class:`~pncag_fdm.fdm.ownship.JSBSimOwnship`.

    A model that leaves its flight envelope raises :class:`~pncag_fdm.core.errors.EnvelopeExit`
    with the rows flown so far as its ``rows``.
    """

    #: integration step, s
    dt_s: float

    def reset(self, *, position_m, speed_mps: float, psi_rad: float, gamma_rad: float) -> AircraftState:
        """Start a flight at the given state (speed and angles relative to the air)."""
        ...

    def state(self) -> AircraftState:
        """The current state."""
        ...

    def set_command(self, command: GuidanceCommand) -> None:
        """Hold ``command`` until the next call."""
        ...

    def advance(self, n_steps: int) -> list[Row]:
        """Integrate ``n_steps`` steps; one row after each."""
        ...

    def telemetry_columns(self) -> Mapping[str, np.ndarray]:
        """Further columns of the result, one value per sample (an empty mapping for none)."""
        ...


class IntruderSource(Protocol):
    """What the law knows of the intruders at each guidance update: one entry per slot."""

    #: True when the entries are estimates (tracks) that the result records beside the truth
    records_estimates: bool

    def __call__(self, t_s: float, own: AircraftState) -> Sequence[AircraftState | None]:
        """The entries at time ``t_s`` seen from ``own``."""
        ...


class TruthSource:
    """Perfect information: the intruders' true states, slot ``i`` for intruder ``i``."""

    records_estimates = False

    def __init__(self, intruders: Sequence):
        self.intruders = tuple(intruders)

    def __call__(self, t_s: float, own: AircraftState) -> list[AircraftState]:
        return [i.state_at(t_s) for i in self.intruders]
