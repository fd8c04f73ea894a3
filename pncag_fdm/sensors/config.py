"""Sensor parameters (frozen dataclasses, SI and radians) and their scenario keys.

The radar defaults are the public proxy for RTCA DO-365 Appendix Q (MIT LL DEGAS
``SC228_RadarModel``) quoted in ``REFERENCE.md`` section 4. The ADS-B accuracy comes
from the NACp / NACv categories of DO-260B (95 % bounds, converted to per-axis sigmas
below). The maximum detection range of 15 km is an **assumption** (DAA radars detect a
Cessna-class target at a few nmi up to about 8-10 nmi), not a sourced figure.

Bias model
----------
With ``biases = true`` each radar channel gets one constant bias per run, drawn once
from ``N(0, bias^2)`` when the :class:`~pncag_fdm.sensors.radar.Radar` is built (the
``*_bias_*`` figures are the 1-sigma of that draw). The tracker knows the bias sigmas
(they travel with each scan) but not the drawn values.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from pncag_fdm.core.keys import Key, check_fields, config_defaults, config_values, parse_table
from pncag_fdm.core.units import DEG, FT, NMI

__all__ = [
    "RadarConfig",
    "AdsbConfig",
    "SensorSuiteConfig",
    "SENSOR_KEYS",
    "SOURCES",
    "sensor_suite_from_mapping",
    "nacp_sigma_m",
    "nacv_sigma_mps",
]

#: radial 95 % bound / per-axis sigma of a circular 2D Gaussian: sqrt(-2 ln 0.05) = 2.4477
K95_2D = math.sqrt(-2.0 * math.log(0.05))
#: two-sided 95 % bound / sigma of a 1D Gaussian
K95_1D = 1.959963984540054

#: NACp -> horizontal estimated position uncertainty (EPU, 95 %), m (DO-260B Table 2-71)
NACP_EPU_M = {
    1: 10 * NMI, 2: 4 * NMI, 3: 2 * NMI, 4: 1 * NMI, 5: 0.5 * NMI, 6: 0.3 * NMI,
    7: 0.1 * NMI, 8: 0.05 * NMI, 9: 30.0, 10: 10.0, 11: 3.0,
}  # fmt: skip
#: NACv -> (horizontal velocity error 95 %, m/s; vertical geometric velocity error 95 %, m/s)
NACV_95_MPS = {1: (10.0, 50 * FT), 2: (3.0, 15 * FT), 3: (1.0, 5 * FT), 4: (0.3, 1.5 * FT)}

#: the sensor sources a caller can feed to the guidance law
SOURCES = ("radar", "adsb", "radar+adsb", "truth")


def nacp_sigma_m(nacp: int) -> float:
    """Per-axis horizontal position sigma of a NACp, m: EPU / sqrt(-2 ln 0.05).

    NACp 8 -> 92.6 m / 2.4477 = 37.8 m; NACp 9 -> 30 m / 2.4477 = 12.3 m (REFERENCE.md section 4).
    """
    return NACP_EPU_M[nacp] / K95_2D


def nacv_sigma_mps(nacv: int) -> tuple[float, float]:
    """Per-axis (horizontal, vertical) velocity sigmas of a NACv, m/s.

    The NACv figures are 95 % bounds (NACv 1: 10 m/s horizontal, 50 ft/s vertical), so the
    horizontal per-axis sigma is bound / 2.4477 (4.09 m/s for NACv 1, 1.23 m/s for NACv 2)
    and the vertical one bound / 1.96.
    """
    h95, v95 = NACV_95_MPS[nacv]
    return h95 / K95_2D, v95 / K95_1D


#: every sensor scenario key with its default (scenario units), unit and meaning, and the configuration attribute
#: it sets: the one declaration of the sensors' parameters (the dataclasses' defaults below come from it)
SENSOR_KEYS: tuple[Key, ...] = (
    Key(
        "sensors",
        "source",
        "choice",
        "radar+adsb",
        "what feeds the guidance law: radar, adsb, radar+adsb (tracked) or truth (perfect information)",
        choices=SOURCES,
    ),
    Key("sensors.radar", "enabled", "bool", True, "radar on/off"),
    Key(
        "sensors.radar",
        "range_sigma_m",
        "float",
        21.34,
        "range noise sigma (DO-365 App. Q proxy)",
        "positive",
        unit="m",
    ),
    Key("sensors.radar", "range_bias_m", "float", 15.24, "sigma of the per-run range bias", "nonnegative", unit="m"),
    Key("sensors.radar", "range_rate_sigma_mps", "float", 3.0, "range-rate noise sigma", "positive", unit="m/s"),
    Key(
        "sensors.radar",
        "range_rate_bias_mps",
        "float",
        2.4,
        "sigma of the per-run range-rate bias",
        "nonnegative",
        unit="m/s",
    ),
    Key(
        "sensors.radar",
        "azimuth_sigma_deg",
        "float",
        1.0,
        "local-level azimuth noise sigma",
        "positive",
        unit="deg",
        field="azimuth_sigma_rad",
        scale=DEG,
    ),
    Key(
        "sensors.radar",
        "azimuth_bias_deg",
        "float",
        0.5,
        "sigma of the per-run azimuth bias",
        "nonnegative",
        unit="deg",
        field="azimuth_bias_rad",
        scale=DEG,
    ),
    Key(
        "sensors.radar",
        "elevation_sigma_deg",
        "float",
        1.0,
        "elevation noise sigma",
        "positive",
        unit="deg",
        field="elevation_sigma_rad",
        scale=DEG,
    ),
    Key(
        "sensors.radar",
        "elevation_bias_deg",
        "float",
        0.5,
        "sigma of the per-run elevation bias",
        "nonnegative",
        unit="deg",
        field="elevation_bias_rad",
        scale=DEG,
    ),
    Key("sensors.radar", "biases", "bool", True, "draw one constant bias per channel per run, N(0, bias^2)"),
    Key(
        "sensors.radar", "range_rate", "bool", True, "report range rate with each detection", field="measure_range_rate"
    ),
    Key(
        "sensors.radar",
        "field_of_regard_azimuth_deg",
        "float",
        110.0,
        "half-width of the field of regard in body azimuth",
        "half_width_deg",
        unit="deg",
        field="field_of_regard_azimuth_rad",
        scale=DEG,
    ),
    Key(
        "sensors.radar",
        "field_of_regard_elevation_deg",
        "float",
        15.0,
        "half-width of the field of regard in body elevation (at most 90)",
        "half_width_deg",
        unit="deg",
        field="field_of_regard_elevation_rad",
        scale=DEG,
    ),
    Key("sensors.radar", "max_range_m", "float", 15000.0, "maximum detection range (assumed)", "positive", unit="m"),
    Key("sensors.radar", "update_rate_hz", "float", 1.0, "scan rate", "positive", unit="Hz"),
    Key(
        "sensors.radar",
        "detection_probability",
        "float",
        0.95,
        "probability of detection per scan inside the field of regard",
        "probability",
    ),
    Key(
        "sensors.radar",
        "false_alarm_rate",
        "float",
        0.0,
        "mean Poisson count of false alarms per scan",
        "nonnegative",
        unit="1/scan",
    ),
    Key("sensors.adsb", "enabled", "bool", True, "ADS-B In on/off (cooperative intruders only)"),
    Key("sensors.adsb", "nacp", "int", 8, "NACp 1..11 (8: 92.6 m 95 % -> 37.8 m per axis)", choices=(1, 11)),
    Key("sensors.adsb", "nacv", "int", 1, "NACv 1..4 (1: 10 m/s 95 % -> 4.09 m/s per axis)", choices=(1, 4)),
    Key(
        "sensors.adsb",
        "altitude_sigma_m",
        "float",
        23.0,
        "geometric altitude noise sigma (GVA 2: 45 m 95 %)",
        "positive",
        unit="m",
    ),
    Key(
        "sensors.adsb",
        "latency_s",
        "float",
        0.0,
        "delay from time of applicability to reception",
        "nonnegative",
        unit="s",
    ),
    Key("sensors.adsb", "dropout_probability", "float", 0.02, "probability a report is lost", "probability"),
    Key("sensors.adsb", "update_rate_hz", "float", 1.0, "report rate", "positive", unit="Hz"),
)
_RADAR = config_defaults(SENSOR_KEYS, "sensors.radar")
_ADSB = config_defaults(SENSOR_KEYS, "sensors.adsb")
_SUITE = config_defaults(SENSOR_KEYS, "sensors")


@dataclass(frozen=True, slots=True, kw_only=True)
class RadarConfig:
    """Air-to-air radar parameters (SI, radians).

    Attributes
    ----------
    enabled:
        Whether the radar produces scans.
    range_sigma_m, range_bias_m:
        Range noise sigma and per-run bias sigma, m.
    range_rate_sigma_mps, range_rate_bias_mps:
        Range-rate noise and bias sigmas, m/s.
    azimuth_sigma_rad, azimuth_bias_rad, elevation_sigma_rad, elevation_bias_rad:
        Local-level azimuth / elevation noise and bias sigmas, rad.
    biases:
        Draw the per-run biases (``N(0, bias^2)`` per channel) or not.
    measure_range_rate:
        Report range rate with each detection.
    field_of_regard_azimuth_rad, field_of_regard_elevation_rad:
        Half-widths of the field of regard about the ownship body x axis, rad.
    max_range_m:
        Maximum detection range, m (an assumption, see module docstring).
    update_rate_hz:
        Scan rate, Hz.
    detection_probability:
        Probability that an intruder inside the field of regard is detected on a scan.
    false_alarm_rate:
        Mean number of false alarms per scan (Poisson); each is uniform in body azimuth and
        elevation over the field of regard and uniform in range over ``(0, max_range_m)``, with a
        range rate uniform in +-300 m/s.
    """

    enabled: bool = _RADAR["enabled"]
    range_sigma_m: float = _RADAR["range_sigma_m"]
    range_bias_m: float = _RADAR["range_bias_m"]
    range_rate_sigma_mps: float = _RADAR["range_rate_sigma_mps"]
    range_rate_bias_mps: float = _RADAR["range_rate_bias_mps"]
    azimuth_sigma_rad: float = _RADAR["azimuth_sigma_rad"]
    azimuth_bias_rad: float = _RADAR["azimuth_bias_rad"]
    elevation_sigma_rad: float = _RADAR["elevation_sigma_rad"]
    elevation_bias_rad: float = _RADAR["elevation_bias_rad"]
    biases: bool = _RADAR["biases"]
    measure_range_rate: bool = _RADAR["measure_range_rate"]
    field_of_regard_azimuth_rad: float = _RADAR["field_of_regard_azimuth_rad"]
    field_of_regard_elevation_rad: float = _RADAR["field_of_regard_elevation_rad"]
    max_range_m: float = _RADAR["max_range_m"]
    update_rate_hz: float = _RADAR["update_rate_hz"]
    detection_probability: float = _RADAR["detection_probability"]
    false_alarm_rate: float = _RADAR["false_alarm_rate"]

    def __post_init__(self) -> None:
        check_fields(
            self,
            positive=("range_sigma_m", "range_rate_sigma_mps", "azimuth_sigma_rad", "elevation_sigma_rad",
                      "field_of_regard_azimuth_rad", "field_of_regard_elevation_rad", "max_range_m",
                      "update_rate_hz"),
            nonnegative=("range_bias_m", "range_rate_bias_mps", "azimuth_bias_rad", "elevation_bias_rad",
                         "false_alarm_rate"),
            probability=("detection_probability",),
        )  # fmt: skip
        if self.field_of_regard_azimuth_rad > math.pi:
            raise ValueError("RadarConfig.field_of_regard_azimuth_rad must not exceed pi")
        if self.field_of_regard_elevation_rad > math.pi / 2:
            raise ValueError("RadarConfig.field_of_regard_elevation_rad must not exceed pi/2")

    @property
    def noise_sigma(self) -> tuple[float, float, float, float]:
        """(range m, azimuth rad, elevation rad, range rate m/s) noise sigmas."""
        return (self.range_sigma_m, self.azimuth_sigma_rad, self.elevation_sigma_rad,
                self.range_rate_sigma_mps)  # fmt: skip

    @property
    def bias_sigma(self) -> tuple[float, float, float, float]:
        """(range, azimuth, elevation, range rate) per-run bias sigmas; zeros when biases are off."""
        if not self.biases:
            return (0.0, 0.0, 0.0, 0.0)
        return (self.range_bias_m, self.azimuth_bias_rad, self.elevation_bias_rad, self.range_rate_bias_mps)


@dataclass(frozen=True, slots=True, kw_only=True)
class AdsbConfig:
    """ADS-B In receiver parameters.

    Attributes
    ----------
    enabled:
        Whether ADS-B reports are produced (for cooperative intruders only).
    nacp:
        Navigation accuracy category for position, 1..11; sets the horizontal sigma.
    nacv:
        Navigation accuracy category for velocity, 1..4; sets the velocity sigmas.
    altitude_sigma_m:
        Geometric altitude noise sigma, m (default 23 m: GVA 2, 45 m 95 % / 1.96).
    latency_s:
        Delay between a report's time of applicability and its reception, s.
    dropout_probability:
        Probability that a report is lost.
    update_rate_hz:
        Report rate, Hz.
    """

    enabled: bool = _ADSB["enabled"]
    nacp: int = _ADSB["nacp"]
    nacv: int = _ADSB["nacv"]
    altitude_sigma_m: float = _ADSB["altitude_sigma_m"]
    latency_s: float = _ADSB["latency_s"]
    dropout_probability: float = _ADSB["dropout_probability"]
    update_rate_hz: float = _ADSB["update_rate_hz"]

    def __post_init__(self) -> None:
        check_fields(self, positive=("altitude_sigma_m", "update_rate_hz"), nonnegative=("latency_s",),
                     probability=("dropout_probability",))  # fmt: skip
        if self.nacp not in NACP_EPU_M:
            raise ValueError(f"AdsbConfig.nacp must be an integer 1..11, got {self.nacp!r}")
        if self.nacv not in NACV_95_MPS:
            raise ValueError(f"AdsbConfig.nacv must be an integer 1..4, got {self.nacv!r}")

    @property
    def position_sigma_m(self) -> tuple[float, float, float]:
        """(east, north, up) position sigmas, m."""
        s = nacp_sigma_m(self.nacp)
        return (s, s, self.altitude_sigma_m)

    @property
    def velocity_sigma_mps(self) -> tuple[float, float, float]:
        """(east, north, up) velocity sigmas, m/s."""
        h, v = nacv_sigma_mps(self.nacv)
        return (h, h, v)


@dataclass(frozen=True, slots=True, kw_only=True)
class SensorSuiteConfig:
    """The sensors of one run.

    Attributes
    ----------
    source:
        What feeds the guidance law: ``"radar"``, ``"adsb"``, ``"radar+adsb"`` (tracked) or
        ``"truth"`` (perfect information).
    radar, adsb:
        The two sensors' parameters.
    """

    source: str = _SUITE["source"]
    radar: RadarConfig = field(default_factory=RadarConfig)
    adsb: AdsbConfig = field(default_factory=AdsbConfig)

    def __post_init__(self) -> None:
        if self.source not in SOURCES:
            raise ValueError(f"SensorSuiteConfig.source must be one of {SOURCES}, got {self.source!r}")


#: largest mean false-alarm count per radar scan a scenario may ask for
MAX_FALSE_ALARM_RATE = 50.0


def sensor_suite_from_mapping(table: Any, *, where: str, prefix: str = "sensors") -> SensorSuiteConfig:
    """Build a :class:`SensorSuiteConfig` from the ``[sensors]`` table of a scenario.

    Parameters
    ----------
    table:
        The content of the ``[sensors]`` table: ``source`` plus optional ``radar`` and ``adsb``
        sub-tables with the keys of :data:`SENSOR_KEYS` (degrees in ``_deg`` keys).
    where:
        The file (or other origin) named in error messages.
    prefix:
        The dotted name of the table, for error messages.

    Raises
    ------
    ScenarioError
        ``"{where}: key 'sensors.radar.range_sigma_m': expected a positive number, got -1"`` style,
        for an unknown key, a wrong type, NaN/inf or an out-of-range value.
    """
    from pncag_fdm.core.errors import ScenarioError

    def keys(section: str) -> list[Key]:
        return [k for k in SENSOR_KEYS if k.section == section]

    t = parse_table(where, prefix, table, keys("sensors"), skip=("radar", "adsb"))
    r = parse_table(where, prefix + ".radar", table.get("radar", {}), keys("sensors.radar"))
    a = parse_table(where, prefix + ".adsb", table.get("adsb", {}), keys("sensors.adsb"))
    if r["field_of_regard_elevation_deg"] > 90.0:
        raise ScenarioError(
            f"{where}: key '{prefix}.radar.field_of_regard_elevation_deg': expected a number in (0, 90], "
            f"got {r['field_of_regard_elevation_deg']!r}"
        )
    if r["false_alarm_rate"] > MAX_FALSE_ALARM_RATE:
        raise ScenarioError(
            f"{where}: key '{prefix}.radar.false_alarm_rate': expected at most {MAX_FALSE_ALARM_RATE:g} false alarms "
            f"per scan, got {r['false_alarm_rate']!r}"
        )
    source = t["source"]
    needs = {"radar": ("radar",), "adsb": ("adsb",), "radar+adsb": ("radar", "adsb")}.get(source, ())
    if needs and not any((r, a)[("radar", "adsb").index(n)]["enabled"] for n in needs):
        off = " and ".join(f"{prefix}.{n}.enabled" for n in needs)
        raise ScenarioError(f"{where}: key '{prefix}.source': {source!r} needs {off} = true")
    radar = RadarConfig(**config_values(SENSOR_KEYS, "sensors.radar", r))
    adsb = AdsbConfig(**config_values(SENSOR_KEYS, "sensors.adsb", a))
    return SensorSuiteConfig(source=t["source"], radar=radar, adsb=adsb)
