"""Perfect information: the true intruder states as track estimates (zero covariance)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from pncag_fdm.sensors.truth import IntruderTruth
from pncag_fdm.tracking.tracker import TrackEstimate

__all__ = ["PerfectInformation"]


class PerfectInformation:
    """A drop-in for :meth:`Tracker.estimates` that reports the truth (``source="truth"``).

    Parameters
    ----------
    dimension:
        2 or 3; sets the covariance shape (all zeros).
    """

    def __init__(self, dimension: int = 3):
        if dimension not in (2, 3):
            raise ValueError(f"PerfectInformation dimension must be 2 or 3, got {dimension!r}")
        self.dimension = dimension

    def estimates(self, t_s: float, intruders: Sequence[IntruderTruth]) -> list[TrackEstimate]:
        """One confirmed estimate per intruder, track id = truth id, zero covariance."""
        n = 2 * self.dimension
        cov = np.zeros((n, n))
        cov.setflags(write=False)
        return [
            TrackEstimate(
                track_id=i.truth_id,
                t_s=float(t_s),
                position_m=tuple(i.state.position_m),
                velocity_mps=tuple(i.state.velocity_mps),
                covariance=cov,
                source="truth",
                confirmed=True,
                last_update_s=float(t_s),
                truth_id=i.truth_id,
                dimension=self.dimension,
            )  # fmt: skip
            for i in intruders
        ]
