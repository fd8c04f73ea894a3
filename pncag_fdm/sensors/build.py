"""Build the sensors of one run from a :class:`~pncag_fdm.sensors.config.SensorSuiteConfig`."""

from __future__ import annotations

import numpy as np

from pncag_fdm.sensors.adsb import AdsbReceiver
from pncag_fdm.sensors.config import SensorSuiteConfig
from pncag_fdm.sensors.radar import Radar

__all__ = ["build_sensors"]


def build_sensors(
    config: SensorSuiteConfig, radar_rng: np.random.Generator, adsb_rng: np.random.Generator | None = None
) -> tuple[Radar | None, AdsbReceiver | None]:
    """The radar and ADS-B receiver the configured source uses (``None`` for one not used).

    ``source = "truth"`` uses neither (the law is fed by
    :class:`pncag_fdm.sim.seams.TruthSource`); ``"radar"`` / ``"adsb"`` use one;
    ``"radar+adsb"`` both. A sensor whose ``enabled`` is false is ``None`` too. Each sensor draws
    from its own generator (``adsb_rng`` defaults to ``radar_rng``); the radar draws its per-run
    biases here, so build the sensors once per run.
    """
    if adsb_rng is None:
        adsb_rng = radar_rng
    radar = None
    adsb = None
    if config.source in ("radar", "radar+adsb") and config.radar.enabled:
        radar = Radar(config.radar, radar_rng)
    if config.source in ("adsb", "radar+adsb") and config.adsb.enabled:
        adsb = AdsbReceiver(config.adsb, adsb_rng)
    return radar, adsb
