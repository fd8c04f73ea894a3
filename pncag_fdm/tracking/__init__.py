"""Intruder tracking: filterpy EKF / UKF radar tracks and ADS-B tracks.

Use :class:`Tracker` (``process`` then ``estimates``): it gives :class:`TrackEstimate` objects in
ENU that turn into the guidance law's ``AircraftState``. Perfect information is
:class:`pncag_fdm.sim.seams.TruthSource`.
"""

from pncag_fdm.tracking.config import (
    BIAS_HANDLING,
    FILTERS,
    TRACKER_KEYS,
    TrackerConfig,
    tracker_config_from_mapping,
)
from pncag_fdm.tracking.tracker import Tracker, TrackEstimate

__all__ = [
    "BIAS_HANDLING",
    "FILTERS",
    "TRACKER_KEYS",
    "TrackEstimate",
    "Tracker",
    "TrackerConfig",
    "tracker_config_from_mapping",
]
