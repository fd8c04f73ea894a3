"""Load and validate scenario files (TOML).

A scenario is named by a path or by the name of a shipped scenario
(:func:`shipped_scenarios`). Every error is a :class:`~pncag_fdm.core.errors.ScenarioError`
with a one-line message naming the file, the key and what was expected.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from ..core.errors import ScenarioError, StartError
from ..core.frames import heading_deg_to_psi, velocity_from_angles
from ..core.keys import key_error, parse_table
from ..core.state import AircraftState, Vec3
from ..core.units import DEG
from ..guidance.law import PNCAGParams
from ..guidance.mvp import MVPParams
from ..guidance.uncertainty import UncertaintyParams
from .intruders import Intruder, IntruderMotion
from .schema import INFORMATION_SECTIONS, KEYS, SECTIONS

_DATA = "data"


@dataclass(frozen=True)
class Ownship:
    """Ownship initial state and goal (SI, radians; psi from east, counter-clockwise)."""

    position_m: Vec3
    speed_mps: float
    psi_rad: float
    gamma_rad: float
    goal_m: Vec3
    airframe: str

    def initial_state(self) -> AircraftState:
        return AircraftState(self.position_m, velocity_from_angles(self.speed_mps, self.psi_rad, self.gamma_rad))


@dataclass(frozen=True)
class Scenario:
    """A validated encounter scenario.

    Attributes
    ----------
    name, source, description:
        Identification and provenance.
    path:
        The file it was loaded from.
    origin_lat_deg, origin_lon_deg:
        Origin of the local frame (geodetic output).
    guidance:
        Parameters of the PNCAG law.
    avoidance:
        The avoidance law flown (``guidance.avoidance``: ``pncag``, ``mvp`` or ``none``).
    mvp:
        Parameters of the MVP law (the ``[mvp]`` table; its zone is the guidance's safety region).
    rate_hz:
        Guidance update rate, Hz.
    goal_radius_m:
        Goal-reached distance, m.
    ownship, intruders:
        Initial conditions.
    duration_s, dt_s:
        Longest flight time and integration step (point-mass model), s.
    jsbsim_rate_hz, along_track:
        JSBSim frame rate and the autopilot's use of the along-track command.
    wind_mps, turbulence_severity, turbulence_seed:
        Environment: constant wind (ENU, m/s) and JSBSim turbulence.
    sensors:
        The ``[sensors]`` table as a :class:`~pncag_fdm.sensors.SensorSuiteConfig`, or ``None``
        without one (perfect information unless the caller asks for a sensor).
    tracker:
        The ``[tracker]`` table as a :class:`~pncag_fdm.tracking.TrackerConfig` (defaults without one).
    """

    name: str
    source: str
    description: str
    path: str
    origin_lat_deg: float
    origin_lon_deg: float
    guidance: PNCAGParams
    avoidance: str
    rate_hz: float
    goal_radius_m: float
    ownship: Ownship
    intruders: tuple[IntruderMotion, ...]
    duration_s: float
    dt_s: float
    jsbsim_rate_hz: float = 120.0
    along_track: str = "autothrottle"
    wind_mps: Vec3 = (0.0, 0.0, 0.0)
    turbulence_severity: int = 0
    turbulence_seed: int | None = None
    sensors: object = None
    tracker: object = None
    mvp: MVPParams = MVPParams()

    @property
    def steps_per_update(self) -> int:
        """Integration steps per guidance update."""
        return round(1.0 / (self.rate_hz * self.dt_s))


def shipped_scenarios() -> list[str]:
    """Names of the scenarios shipped with the package, sorted."""
    folder = resources.files(__package__).joinpath(_DATA)
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def resolve(name_or_path: str | Path) -> Path:
    """The file of a scenario given by path or shipped name."""
    p = Path(name_or_path)
    if p.is_file():
        return p
    name = str(name_or_path)
    if name in shipped_scenarios():
        return Path(str(resources.files(__package__).joinpath(_DATA, name + ".toml")))
    if p.exists():
        raise ScenarioError(f"{p}: not a regular file")
    raise ScenarioError(f"{name}: unknown scenario: not a file and not a shipped scenario (see 'pncag scenarios')")


def load_scenario(name_or_path: str | Path) -> Scenario:
    """Load, validate and convert a scenario file."""
    path = resolve(name_or_path)
    try:
        text = path.read_bytes().decode("utf-8-sig")  # a byte-order mark is allowed
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"{path}: cannot read the file: {exc}") from None
    if not text.strip():
        raise ScenarioError(f"{path}: the file is empty: expected a TOML scenario")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{path}: not valid TOML: {exc}") from None
    return from_mapping(data, where=str(path))


#: the keys of a straight or steadily turning intruder, which a trajectory intruder does without
STEADY_KEYS = ("position_m", "speed_mps", "heading_deg", "flight_path_deg", "turn_rate_deg_s")
#: most integration steps a run may take
MAX_STEPS = 1e8
#: JSBSim frame rates the flight model accepts, Hz (frame 0.05 s to 0.1 ms)
JSBSIM_RATE_HZ = (20.0, 10000.0)
#: largest origin latitude, deg: the local frame's projection needs the origin off the poles
MAX_ORIGIN_LAT_DEG = 89.0


_fail = key_error


def starts_inside(own_position_m, intruder_position_m, guidance: PNCAGParams) -> bool:
    """Whether an intruder at ``intruder_position_m`` is inside the ownship's safety region: the circle of
    ``safety_radius_m`` (2D law), or the cylinder of that radius and ``safety_half_height_m`` (3D law)."""
    dx, dy, dz = (intruder_position_m[q] - own_position_m[q] for q in range(3))
    inside_h = math.hypot(dx, dy) <= guidance.safety_radius_m
    return inside_h and (guidance.law == "2d" or abs(dz) <= guidance.safety_half_height_m)


def _table(where: str, label: str, section: str, table: object) -> dict[str, object]:
    """The scenario table ``section`` (named ``label``) checked against its rows of :data:`KEYS`."""
    return parse_table(where, label, table, [k for k in KEYS if k.section == section])


def _uncertainty(where: str, u: dict) -> UncertaintyParams:
    """The ``[uncertainty]`` table as the laws' parameters."""
    if u["velocity_z_score_max"] < u["velocity_z_score_min"]:
        raise _fail(where, "uncertainty.velocity_z_score_max", "a z-score at least uncertainty.velocity_z_score_min",
                    u["velocity_z_score_max"])  # fmt: skip
    return UncertaintyParams(**u)


def from_mapping(data: dict, *, where: str) -> Scenario:
    """Validate a parsed scenario mapping; ``where`` names it in error messages."""
    top_raw = {k: v for k, v in data.items() if k not in SECTIONS + INFORMATION_SECTIONS}
    for k, v in data.items():
        if k in SECTIONS and k != "intruder" and not isinstance(v, dict):
            raise _fail(where, k, "a table [" + k + "]")
    top = _table(where, "", "", top_raw)
    for sec in ("guidance", "ownship", "simulation"):
        if sec not in data:
            raise ScenarioError(f"{where}: missing table '[{sec}]'")
    g = _table(where, "guidance", "guidance", data["guidance"])
    o = _table(where, "ownship", "ownship", data["ownship"])
    s = _table(where, "simulation", "simulation", data["simulation"])
    env = _table(where, "environment", "environment", data.get("environment", {}))
    m = _table(where, "mvp", "mvp", data.get("mvp", {}))
    unc = _table(where, "uncertainty", "uncertainty", data.get("uncertainty", {}))
    if not -MAX_ORIGIN_LAT_DEG <= top["origin_lat_deg"] <= MAX_ORIGIN_LAT_DEG:
        raise _fail(
            where, "origin_lat_deg", f"a latitude in [-{MAX_ORIGIN_LAT_DEG:g}, {MAX_ORIGIN_LAT_DEG:g}]",
            top["origin_lat_deg"],
        )  # fmt: skip
    if not -180.0 <= top["origin_lon_deg"] <= 360.0:
        raise _fail(where, "origin_lon_deg", "a longitude in [-180, 360]", top["origin_lon_deg"])
    raw_intruders = data.get("intruder", [])
    if not isinstance(raw_intruders, list):
        raise _fail(where, "intruder", "an array of tables [[intruder]]")
    intruders = []
    for i, t in enumerate(raw_intruders):
        it = _table(where, f"intruder[{i}]", "intruder", t)
        if it["trajectory_csv"] is not None:
            clash = [k for k in STEADY_KEYS if k in t]
            if clash:
                raise _fail(
                    where, f"intruder[{i}].{clash[0]}", "no steady-motion key beside trajectory_csv", t[clash[0]]
                )
            if it["avoidance"] != "none":
                raise _fail(where, f"intruder[{i}].avoidance", "'none' for an intruder of trajectory_csv (a law flies "
                            "a straight intruder)", it["avoidance"])  # fmt: skip
            from .trajectory import load_trajectory_csv

            csv = Path(it["trajectory_csv"])
            if not csv.is_absolute():
                csv = (Path(where).parent if not where.startswith("<") else Path.cwd()) / csv
            intruders.append(
                load_trajectory_csv(
                    csv,
                    key=f"intruder[{i}].trajectory_csv",
                    name=it["name"] or f"intruder{i}",
                    cooperative=it["cooperative"],
                    origin_lat_deg=top["origin_lat_deg"],
                    origin_lon_deg=top["origin_lon_deg"],
                )
            )
            continue
        for k in ("position_m", "speed_mps", "heading_deg"):
            if it[k] is None:
                raise ScenarioError(
                    f"{where}: missing key 'intruder[{i}].{k}' (or give 'intruder[{i}].trajectory_csv')"
                )
        intruders.append(
            Intruder(
                name=it["name"] or f"intruder{i}",
                position_m=it["position_m"],
                speed_mps=it["speed_mps"],
                psi_rad=heading_deg_to_psi(it["heading_deg"]),
                gamma_rad=it["flight_path_deg"] * DEG,
                cooperative=it["cooperative"],
                turn_rate_rad_s=-it["turn_rate_deg_s"] * DEG,
                avoidance=it["avoidance"],
            )
        )
        if it["avoidance"] != "none" and it["turn_rate_deg_s"] != 0.0:
            raise _fail(where, f"intruder[{i}].avoidance", "'none' for a turning intruder (a law flies a straight "
                        "intruder)", it["avoidance"])  # fmt: skip
    law = g["law"]
    alt_min, alt_max = g["altitude_min_m"], g["altitude_max_m"]
    if law == "3d":
        for k, v in (("altitude_min_m", alt_min), ("altitude_max_m", alt_max)):
            if v is None:
                raise ScenarioError(f"{where}: missing key 'guidance.{k}' (required by law = '3d')")
        if not alt_min < alt_max:
            raise _fail(where, "guidance.altitude_max_m", f"a value above guidance.altitude_min_m = {alt_min}", alt_max)
    params = PNCAGParams(
        law=law,
        navigation_constant=g["navigation_constant"],
        safety_radius_m=g["safety_radius_m"],
        safety_half_height_m=g["safety_half_height_m"],
        altitude_min_m=-math.inf if alt_min is None else alt_min,
        altitude_max_m=math.inf if alt_max is None else alt_max,
        navigation_gain=g["navigation_gain"],
        tie_tolerance_rad=g["tie_tolerance_deg"] * DEG,
        lookahead_s=math.inf if g["lookahead_s"] is None else g["lookahead_s"],
        preempt_ratio=g["preempt_ratio"],
        latch_plane=g["latch_plane"],
        vertical_hold_time_s=g["vertical_hold_time_s"],
        blind_time_s=g["blind_time_s"],
        threat_coast_s=g["threat_coast_s"],
        max_accel_mps2=math.inf if g["max_accel_mps2"] is None else g["max_accel_mps2"],
        region=g["region"],
        region_margin=g["region_margin"],
        region_time_margin_s=g["region_time_margin_s"],
        one_sided=g["one_sided"],
        uncertainty=_uncertainty(where, unc),
    )
    if m["margin"] < 1.0:
        raise _fail(where, "mvp.margin", "a number >= 1", m["margin"])
    if m["max_speed_change_fraction"] >= 1.0:
        raise _fail(where, "mvp.max_speed_change_fraction", "a number in [0, 1)", m["max_speed_change_fraction"])
    directions = m["directions"]
    if directions == "auto":
        directions = "horizontal" if law == "2d" else "both"
    mvp = MVPParams(
        safety_radius_m=params.safety_radius_m,
        safety_half_height_m=params.safety_half_height_m,
        cylinder=law == "3d",
        lookahead_s=m["lookahead_s"],
        margin=m["margin"],
        directions=directions,
        speed=m["speed"],
        time_constant_s=m["time_constant_s"],
        max_speed_change_fraction=m["max_speed_change_fraction"],
        one_sided=m["one_sided"],
        resume=m["resume"],
        route_lookahead_s=m["route_lookahead_s"],
        navigation_gain=params.navigation_gain,
        threat_coast_s=params.threat_coast_s,
        max_accel_mps2=params.max_accel_mps2,
        uncertainty=params.uncertainty,
    )
    dt, rate = s["dt_s"], g["rate_hz"]
    if dt > s["duration_s"]:
        raise _fail(where, "simulation.dt_s", f"a step no longer than simulation.duration_s = {s['duration_s']}", dt)
    if s["duration_s"] / dt > MAX_STEPS:
        raise _fail(where, "simulation.dt_s", f"a step giving at most {MAX_STEPS:g} steps over simulation.duration_s "
                    f"= {s['duration_s']}", dt)  # fmt: skip
    lo, hi = JSBSIM_RATE_HZ
    if not lo <= s["jsbsim_rate_hz"] <= hi:
        raise _fail(where, "simulation.jsbsim_rate_hz", f"a frame rate from {lo:g} to {hi:g} Hz", s["jsbsim_rate_hz"])
    ratio = 1.0 / (rate * dt)
    if not ratio < MAX_STEPS or round(ratio) < 1 or abs(ratio - round(ratio)) > 1e-6 * ratio:
        raise _fail(
            where,
            "guidance.rate_hz",
            f"a rate whose period 1/rate_hz is a whole number of simulation.dt_s = {dt} s steps",
            rate,
        )
    own = Ownship(
        position_m=o["position_m"],
        speed_mps=o["speed_mps"],
        psi_rad=heading_deg_to_psi(o["heading_deg"]),
        gamma_rad=o["flight_path_deg"] * DEG,
        goal_m=o["goal_m"],
        airframe=o["airframe"],
    )
    if math.dist(own.position_m, own.goal_m) <= g["goal_radius_m"]:
        raise _fail(
            where, "ownship.goal_m", f"a goal further than guidance.goal_radius_m = {g['goal_radius_m']:g} m from the "
            "ownship's start", list(own.goal_m),
        )  # fmt: skip
    if abs(own.gamma_rad) >= 0.5 * math.pi:
        raise _fail(where, "ownship.flight_path_deg", "an angle strictly between -90 and 90", o["flight_path_deg"])
    for i, intr in enumerate(intruders):
        if starts_inside(own.position_m, intr.position_m, params):
            err = _fail(
                where,
                f"intruder[{i}].position_m",
                "a start outside the ownship's safety region (guidance.safety_radius_m"
                + (")" if law == "2d" else ", guidance.safety_half_height_m)"),
                list(intr.position_m),
            )
            raise StartError(str(err))
    from ..sensors import sensor_suite_from_mapping
    from ..tracking import tracker_config_from_mapping

    sensors = sensor_suite_from_mapping(data["sensors"], where=where) if "sensors" in data else None
    tracker = tracker_config_from_mapping(data.get("tracker", {}), where=where)
    return Scenario(
        name=top["name"],
        source=top["source"],
        description=top["description"],
        path=where,
        origin_lat_deg=top["origin_lat_deg"],
        origin_lon_deg=top["origin_lon_deg"],
        guidance=params,
        avoidance=g["avoidance"],
        rate_hz=rate,
        goal_radius_m=g["goal_radius_m"],
        ownship=own,
        intruders=tuple(intruders),
        duration_s=s["duration_s"],
        dt_s=dt,
        jsbsim_rate_hz=s["jsbsim_rate_hz"],
        along_track=s["along_track"],
        wind_mps=tuple(env["wind_mps"]),
        turbulence_severity=env["turbulence_severity"],
        turbulence_seed=env["turbulence_seed"],
        sensors=sensors,
        tracker=tracker,
        mvp=mvp,
    )
