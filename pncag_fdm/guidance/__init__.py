"""The PNCAG law: pure functions over aircraft states, no I/O, no simulator imports.

Modules: :mod:`.pncag2d` (Section 2), :mod:`.pncag3d` (Section 6), :mod:`.navigation`
(navigation mode), :mod:`.law` (mode switching and several intruders), :mod:`.analysis`
(Sections 3-4: linear solution, final time, stability).
"""

from .analysis import approach_speed_factor, final_time, linear_solution, stability_check
from .law import PNCAG, GuidanceMemory, PNCAGParams
from .types import AircraftState, GuidanceCommand, Mode, Plane

__all__ = [
    "PNCAG",
    "AircraftState",
    "GuidanceCommand",
    "GuidanceMemory",
    "Mode",
    "PNCAGParams",
    "Plane",
    "approach_speed_factor",
    "final_time",
    "linear_solution",
    "stability_check",
    "vertical_weights",
]


def __getattr__(name):
    if name == "vertical_weights":
        from .pncag3d import vertical_weights

        return vertical_weights
    raise AttributeError(name)
