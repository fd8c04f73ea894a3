"""The seam every guidance law plugs into.

A guidance law is a pure object: :meth:`GuidanceLaw.step` maps the ownship's state, what
it knows of the intruders (one entry per slot, ``None`` where it knows nothing) and the
law's own memory of the encounter to a command and the memory for the next update. The
simulation loop owns the memory and passes it back; the law keeps no state of its own, so
one law object serves any number of encounters.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Protocol

from .types import AircraftState, GuidanceCommand


class GuidanceLaw(Protocol):
    """A guidance law: :class:`~pncag_fdm.guidance.law.PNCAG`, :class:`~pncag_fdm.guidance.unequipped.Unequipped`."""

    #: the law's name, as ``guidance.avoidance`` and ``--avoidance`` spell it
    name: str

    def initial_memory(self) -> Any:
        """The memory at the start of an encounter."""
        ...

    def step(
        self,
        own: AircraftState,
        intruders: Sequence[AircraftState | None],
        memory: Any,
        t_s: float | None = None,
    ) -> tuple[GuidanceCommand, Any]:
        """One guidance update at time ``t_s``: the command and the memory for the next update."""
        ...
