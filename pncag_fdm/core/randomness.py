"""Randomness of one run: one seed sequence, one independent stream per component.

A run is identified by its seed and the spawn key of its :class:`numpy.random.SeedSequence`
(``()`` for a single run; a campaign gives each encounter ``(index,)``). Each component that
draws random numbers gets a stream of its own, the child ``spawn_key + (k,)`` with ``k`` its
place in :data:`COMPONENTS`: switching ADS-B on does not change the radar's noise, and every
seed of a campaign flies its own turbulence. There is no global generator.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass

import numpy as np

#: the components with a stream of their own, in the order of their child index (``traffic``: the draw of a
#: random traffic sky, :func:`pncag_fdm.studies.traffic.random_traffic`)
COMPONENTS = ("radar", "adsb", "turbulence", "traffic")


@dataclass(frozen=True)
class RunSeeds:
    """The seed and spawn key of one run, and the streams of its components."""

    seed: int = 0
    spawn_key: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        if isinstance(self.seed, bool) or not isinstance(self.seed, numbers.Integral) or self.seed < 0:
            raise ValueError(f"seed must be a non-negative integer, got {self.seed!r}")
        if not all(isinstance(k, numbers.Integral) and not isinstance(k, bool) and k >= 0 for k in self.spawn_key):
            raise ValueError(f"spawn_key must hold non-negative integers, got {self.spawn_key!r}")

    def sequence(self, component: str) -> np.random.SeedSequence:
        """The seed sequence of ``component`` (one of :data:`COMPONENTS`)."""
        if component not in COMPONENTS:
            raise ValueError(f"component must be one of {COMPONENTS}, got {component!r}")
        key = (*(int(k) for k in self.spawn_key), COMPONENTS.index(component))
        return np.random.SeedSequence(int(self.seed), spawn_key=key)

    def generator(self, component: str) -> np.random.Generator:
        """A fresh generator of ``component``'s stream."""
        return np.random.default_rng(self.sequence(component))

    def integer_seed(self, component: str) -> int:
        """A 31-bit integer drawn from ``component``'s stream, for a generator outside numpy (JSBSim's)."""
        return int(self.sequence(component).generate_state(1, np.uint32)[0] & 0x7FFFFFFF)
