"""Ground truth of the intruders as the sensors see it."""

from __future__ import annotations

from dataclasses import dataclass

from pncag_fdm.core.state import AircraftState

__all__ = ["IntruderTruth"]


@dataclass(frozen=True, slots=True)
class IntruderTruth:
    """True state of one intruder at one time.

    Attributes
    ----------
    truth_id:
        The intruder's identity (its ICAO address for ADS-B); carried by radar detections
        for scoring only -- the tracker never associates radar data with it.
    state:
        True position (m) and velocity (m/s) in ENU.
    cooperative:
        Whether the intruder broadcasts ADS-B.
    """

    truth_id: int
    state: AircraftState
    cooperative: bool = True
