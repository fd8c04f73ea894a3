"""The guidance laws a scenario or a campaign can fly, by name.

``guidance.avoidance`` in a scenario (and ``pncag run --avoidance``) names one of
:data:`AVOIDANCE_LAWS`; ``guidance.law`` names the PNCAG variant (``2d``, ``3d``), which
also sets the navigation of the unequipped ownship (vertical steering in 3D) and MVP's
protected zone (circle or cylinder).
"""

from __future__ import annotations

from .law import PNCAG
from .mvp import MVP
from .protocol import GuidanceLaw
from .unequipped import Unequipped

#: the avoidance laws by name: ``pncag`` (the paper's law), ``mvp`` (the modified voltage potential, the
#: baseline law) and ``none`` (unequipped: navigation only)
AVOIDANCE_LAWS = ("pncag", "mvp", "none")


def build_law(scenario, avoidance: str | None = None) -> GuidanceLaw:
    """The guidance law of ``scenario``: its ``guidance.avoidance``, or ``avoidance`` when given."""
    name = scenario.avoidance if avoidance is None else avoidance
    return law_for(name, scenario.guidance, scenario.mvp, scenario.ownship.goal_m)


def law_for(name: str, guidance, mvp, goal_m) -> GuidanceLaw:
    """The law ``name`` (:data:`AVOIDANCE_LAWS`) of an aircraft bound for ``goal_m``: PNCAG with the parameters
    ``guidance``, MVP with ``mvp``, or the unequipped navigation (vertical with the 3D law)."""
    if name not in AVOIDANCE_LAWS:
        raise ValueError(f"avoidance must be one of {', '.join(AVOIDANCE_LAWS)}, got {name!r}")
    if name == "none":
        return Unequipped(goal_m, guidance.navigation_gain, vertical=guidance.law == "3d")
    if name == "mvp":
        return MVP(mvp, goal_m)
    return PNCAG(guidance, goal_m)
