"""Sensor models: air-to-air radar, ADS-B In, and the truth they observe.

Frames: local ENU, SI units, radians; radar angles are local-level (stabilised) ENU
azimuth (from east toward north) and elevation -- see :mod:`pncag_fdm.sensors.geometry`.
"""

from pncag_fdm.sensors.adsb import AdsbReceiver, AdsbReport
from pncag_fdm.sensors.build import build_sensors
from pncag_fdm.sensors.config import (
    SENSOR_KEYS,
    SOURCES,
    AdsbConfig,
    RadarConfig,
    SensorSuiteConfig,
    nacp_sigma_m,
    nacv_sigma_mps,
    sensor_suite_from_mapping,
)
from pncag_fdm.sensors.geometry import Attitude, attitude_from_velocity, wrap_pi
from pncag_fdm.sensors.radar import Radar, RadarDetection, RadarScan
from pncag_fdm.sensors.truth import IntruderTruth

__all__ = [
    "SENSOR_KEYS",
    "SOURCES",
    "AdsbConfig",
    "AdsbReceiver",
    "AdsbReport",
    "Attitude",
    "IntruderTruth",
    "Radar",
    "RadarConfig",
    "RadarDetection",
    "RadarScan",
    "SensorSuiteConfig",
    "attitude_from_velocity",
    "build_sensors",
    "nacp_sigma_m",
    "nacv_sigma_mps",
    "sensor_suite_from_mapping",
    "wrap_pi",
]
