"""Intruder tracking: filterpy EKF / UKF radar tracks, ADS-B tracks, and perfect information.

Use :class:`Tracker` (``process`` then ``estimates``) or :class:`PerfectInformation`; both give
:class:`TrackEstimate` objects in ENU that turn into the guidance law's ``AircraftState``.
"""

from pncag_fdm.tracking.config import (
    BIAS_HANDLING,
    FILTERS,
    TRACKER_KEYS,
    TrackerConfig,
    tracker_config_from_mapping,
)
from pncag_fdm.tracking.tracker import Tracker, TrackEstimate
from pncag_fdm.tracking.truth import PerfectInformation

__all__ = [
    "BIAS_HANDLING",
    "FILTERS",
    "TRACKER_KEYS",
    "PerfectInformation",
    "TrackEstimate",
    "Tracker",
    "TrackerConfig",
    "tracker_config_from_mapping",
]
