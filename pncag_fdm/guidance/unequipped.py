"""The unequipped ownship: navigation only, no avoidance. The baseline of every risk ratio."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar

from .navigation import navigation_accel
from .types import AircraftState, GuidanceCommand, Mode, Vec3


@dataclass(frozen=True)
class Unequipped:
    """Flies toward its goal with the navigation mode of PNCAG (:mod:`.navigation`) and ignores every intruder.

    Parameters
    ----------
    goal_m:
        The goal (ENU), m.
    navigation_gain:
        PN gain on the goal's line of sight.
    vertical:
        Steer in the vertical too (the 3D law's navigation); ``False`` flies the 2D law's.
    """

    goal_m: Vec3
    navigation_gain: float = 3.0
    vertical: bool = True
    name: ClassVar[str] = "none"

    def initial_memory(self) -> None:
        return None

    def step(
        self,
        own: AircraftState,
        intruders: Sequence[AircraftState | None],
        memory: None,
        t_s: float | None = None,
    ) -> tuple[GuidanceCommand, None]:
        a_h, a_v = navigation_accel(own, self.goal_m, self.navigation_gain, vertical=self.vertical)
        return GuidanceCommand(Mode.NAVIGATION, None, a_h, a_v, own.velocity_mps), None
