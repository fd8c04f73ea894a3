"""ADS-B In: position and velocity reports of cooperative intruders, with their identity.

Each report is the true state at its time of applicability plus Gaussian noise with the
per-axis sigmas of the configured NACp / NACv (horizontal) and geometric altitude / vertical
velocity sigmas; it is delivered ``latency_s`` later, or lost with ``dropout_probability``.
The report carries its time of applicability, so the tracker can use it at the right time.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from pncag_fdm.core.state import Vec3
from pncag_fdm.sensors.config import AdsbConfig
from pncag_fdm.sensors.truth import IntruderTruth

__all__ = ["AdsbReport", "AdsbReceiver"]


@dataclass(frozen=True, slots=True)
class AdsbReport:
    """One ADS-B state report.

    Attributes
    ----------
    t_s:
        Time of applicability, s.
    received_s:
        Reception time, s (``t_s + latency``).
    truth_id:
        The intruder's identity (ICAO address); ADS-B tracks associate by it.
    position_m, velocity_mps:
        Reported ENU position (m) and velocity (m/s).
    position_sigma_m, velocity_sigma_mps:
        Advertised per-axis sigmas (from NACp / NACv / altitude accuracy).
    """

    t_s: float
    received_s: float
    truth_id: int
    position_m: Vec3
    velocity_mps: Vec3
    position_sigma_m: Vec3
    velocity_sigma_mps: Vec3


class AdsbReceiver:
    """ADS-B In receiver with latency and dropouts.

    Parameters
    ----------
    config:
        Receiver parameters.
    rng:
        The run's random generator.
    """

    def __init__(self, config: AdsbConfig, rng: np.random.Generator):
        self.config = config
        self._rng = rng
        self._queue: list[AdsbReport] = []
        self._t0: float | None = None
        self._k = 0

    def receive(self, t_s: float, intruders: Sequence[IntruderTruth]) -> list[AdsbReport]:
        """Generate the reports due at ``t_s`` and return those received by ``t_s``.

        ``intruders`` are the true states at ``t_s``; only cooperative ones broadcast.
        """
        cfg = self.config
        if not cfg.enabled:
            return []
        if self._t0 is None:
            self._t0 = t_s
        if t_s >= self._t0 + self._k / cfg.update_rate_hz - 1e-9:
            while self._t0 + self._k / cfg.update_rate_hz <= t_s + 1e-9:
                self._k += 1
            ps = np.asarray(cfg.position_sigma_m)
            vs = np.asarray(cfg.velocity_sigma_mps)
            for intr in intruders:
                if not intr.cooperative or self._rng.random() < cfg.dropout_probability:
                    continue
                n = self._rng.normal(0.0, 1.0, 6)
                p = np.asarray(intr.state.position_m, float) + ps * n[:3]
                v = np.asarray(intr.state.velocity_mps, float) + vs * n[3:]
                self._queue.append(
                    AdsbReport(
                        t_s=float(t_s),
                        received_s=float(t_s) + cfg.latency_s,
                        truth_id=intr.truth_id,
                        position_m=tuple(float(c) for c in p),
                        velocity_mps=tuple(float(c) for c in v),
                        position_sigma_m=tuple(float(c) for c in ps),
                        velocity_sigma_mps=tuple(float(c) for c in vs),
                    )
                )
        out = [r for r in self._queue if r.received_s <= t_s + 1e-9]
        self._queue = [r for r in self._queue if r.received_s > t_s + 1e-9]
        return out
