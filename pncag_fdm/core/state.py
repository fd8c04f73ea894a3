"""The state of an aircraft, the one type every layer shares.

Frame: local ENU, right-handed, x east, y north, z up; SI units.
"""

from __future__ import annotations

from dataclasses import dataclass

Vec3 = tuple[float, float, float]


@dataclass(frozen=True, slots=True)
class AircraftState:
    """Position and velocity of one aircraft in the local ENU frame.

    Attributes
    ----------
    position_m:
        (east, north, up) position, m.
    velocity_mps:
        (east, north, up) inertial velocity, m/s.
    """

    position_m: Vec3
    velocity_mps: Vec3

    def __post_init__(self) -> None:
        if len(self.position_m) != 3 or len(self.velocity_mps) != 3:
            raise ValueError("AircraftState needs 3-component position and velocity")
