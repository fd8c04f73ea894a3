"""Airframe profiles: which JSBSim model, its throttle mapping, autopilot gains and limits, trim envelope.

A profile is a TOML file ``<name>.toml`` in an aircraft folder. Search order of
:func:`load_profile` for a bare name:

1. the folders in ``$PNCAG_AIRCRAFT_PATH`` (``os.pathsep``-separated), in order;
2. the project's top-level ``aircraft/`` folder next to the package source
   (an editable install or a source checkout);
3. ``<sys.prefix>/share/pncag_fdm/aircraft`` (where a wheel built with the
   ``[tool.setuptools.data-files]`` entry in the report installs the same folder).

A name that contains a path separator or ends in ``.toml`` is taken as a path.
Units in the file carry their suffix (``_deg``, ``_mps``, ``_m``); the dataclasses
hold SI and radians. Every key is required and unknown keys are errors, but for the
optional ``[autopilot]`` table (``rate_hz``: the rate of the autopilot's loops, run every
``round(jsbsim_rate / rate_hz)`` frames, at least one; without the table, every frame); a bad
file raises :class:`~pncag_fdm.core.errors.ProfileError` naming the file, the key and
what was expected.
"""

from __future__ import annotations

import math
import os
import sys
import tomllib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, fields
from pathlib import Path

from pncag_fdm.core.errors import ProfileError
from pncag_fdm.core.units import DEG

ENV_VAR = "PNCAG_AIRCRAFT_PATH"


def default_search_dirs() -> tuple[Path, ...]:
    """The aircraft folders searched for a bare profile name (see module docstring)."""
    dirs: list[Path] = []
    env = os.environ.get(ENV_VAR, "")
    dirs.extend(Path(p).absolute() for p in env.split(os.pathsep) if p)  # JSBSim reads them from its own folder
    dirs.append(Path(__file__).resolve().parents[2] / "aircraft")
    dirs.append(Path(sys.prefix) / "share" / "pncag_fdm" / "aircraft")
    return tuple(dirs)


def find_aircraft_file(filename: str, search_dirs: Iterable[Path | str] | None = None) -> Path:
    """First ``<dir>/<filename>`` that exists in the search folders; ProfileError if none."""
    dirs = tuple(Path(d) for d in (default_search_dirs() if search_dirs is None else search_dirs))
    for d in dirs:
        candidate = d / filename
        if candidate.is_file():
            return candidate
    searched = ", ".join(str(d) for d in dirs) or "(no folders)"
    raise ProfileError(f"{filename}: not found in the aircraft folders {searched} (set ${ENV_VAR} to add one)")


@dataclass(frozen=True, slots=True)
class ThrottleMap:
    """How the autothrottle's command reaches the engines.

    ``cmd_min``/``cmd_max`` bound ``fcs/throttle-cmd-norm[i]`` on every one of ``engines``.
    ``afterburner_above`` is the command above which the engine is in afterburner
    (``None`` when it has none); unless ``allow_afterburner``, ``cmd_max`` may not exceed it.
    """

    engines: int
    cmd_min: float
    cmd_max: float
    afterburner_above: float | None
    allow_afterburner: bool


@dataclass(frozen=True, slots=True)
class Limits:
    """Autopilot command limits and envelope-exit thresholds, SI and radians."""

    bank_max_rad: float
    roll_rate_max_rad_s: float
    load_factor_min: float
    load_factor_max: float
    speed_ref_min_mps: float
    speed_ref_max_mps: float
    alpha_stall_rad: float
    overspeed_mps: float
    ground_margin_m: float
    aileron_max: float
    elevator_increment_max: float
    rudder_increment_max: float


@dataclass(frozen=True, slots=True)
class Gains:
    """Inner-loop gains (see ``aircraft/pncag_autopilot.xml`` for the loop structure).

    Roll: ``k_phi`` 1/s; ``ah_ki`` 1/s (horizontal-acceleration error integral);
    ``roll_ff``, ``roll_kp`` per rad/s; ``roll_ki`` per rad.
    Pitch: ``k_h`` 1/s^2, ``k_gamma`` 1/s, ``k_hi`` 1/s^3 (altitude-error integral),
    ``q_ff``, ``q_kp`` per rad/s, ``q_ki`` per rad. Yaw: ``beta_kp`` per rad,
    ``beta_ki`` per rad s. Speed: ``v_kp`` per m/s, ``v_ki`` per m.
    """

    k_phi: float
    ah_ki: float
    roll_ff: float
    roll_kp: float
    roll_ki: float
    k_h: float
    k_gamma: float
    k_hi: float
    q_ff: float
    q_kp: float
    q_ki: float
    beta_kp: float
    beta_ki: float
    v_kp: float
    v_ki: float


@dataclass(frozen=True, slots=True)
class TrimEnvelope:
    """Speeds (true airspeed, m/s) and altitudes (m) where the model trims, as measured."""

    speed_min_mps: float
    speed_max_mps: float
    altitude_min_m: float
    altitude_max_m: float

    def contains(self, speed_mps: float, altitude_m: float) -> bool:
        return (
            self.speed_min_mps <= speed_mps <= self.speed_max_mps
            and self.altitude_min_m <= altitude_m <= self.altitude_max_m
        )

    def describe(self) -> str:
        return f"{self.speed_min_mps:g}-{self.speed_max_mps:g} m/s at {self.altitude_min_m:g}-{self.altitude_max_m:g} m"


@dataclass(frozen=True, slots=True)
class AirframeProfile:
    """One airframe: JSBSim model name, throttle mapping, autopilot gains/limits, trim envelope."""

    name: str
    jsbsim_model: str
    description: str
    source_file: str
    throttle: ThrottleMap
    limits: Limits
    gains: Gains
    trim_envelope: TrimEnvelope
    #: the rate of the autopilot's loops (``[autopilot] rate_hz``); None: every JSBSim frame
    autopilot_rate_hz: float | None = None


# ----------------------------------------------------------------------------- parsing
# (toml key, dataclass field, scale to SI) per section
_LIMIT_KEYS: tuple[tuple[str, str, float], ...] = (
    ("bank_max_deg", "bank_max_rad", DEG),
    ("roll_rate_max_deg_s", "roll_rate_max_rad_s", DEG),
    ("load_factor_min", "load_factor_min", 1.0),
    ("load_factor_max", "load_factor_max", 1.0),
    ("speed_ref_min_mps", "speed_ref_min_mps", 1.0),
    ("speed_ref_max_mps", "speed_ref_max_mps", 1.0),
    ("alpha_stall_deg", "alpha_stall_rad", DEG),
    ("overspeed_mps", "overspeed_mps", 1.0),
    ("ground_margin_m", "ground_margin_m", 1.0),
    ("aileron_max", "aileron_max", 1.0),
    ("elevator_increment_max", "elevator_increment_max", 1.0),
    ("rudder_increment_max", "rudder_increment_max", 1.0),
)
_TRIM_KEYS: tuple[tuple[str, str, float], ...] = (
    ("speed_min_mps", "speed_min_mps", 1.0),
    ("speed_max_mps", "speed_max_mps", 1.0),
    ("altitude_min_m", "altitude_min_m", 1.0),
    ("altitude_max_m", "altitude_max_m", 1.0),
)
_GAIN_KEYS: tuple[str, ...] = tuple(f.name for f in fields(Gains))


class _Reader:
    def __init__(self, path: Path):
        self.path = path

    def fail(self, key: str, expected: str) -> ProfileError:
        return ProfileError(f"{self.path}: key '{key}': expected {expected}")

    def table(self, data: dict, key: str) -> dict:
        value = data.get(key)
        if not isinstance(value, dict):
            raise self.fail(key, "a table")
        return value

    def check_keys(self, data: dict, prefix: str, allowed: Sequence[str], optional: Sequence[str] = ()) -> None:
        """Every key of ``allowed`` present, none but those and ``optional``."""
        for k in data:
            if k not in allowed and k not in optional:
                name = f"{prefix}.{k}" if prefix else k
                raise self.fail(name, f"no such key (allowed: {', '.join((*allowed, *optional))})")
        for k in allowed:
            if k not in data:
                name = f"{prefix}.{k}" if prefix else k
                raise self.fail(name, "a value (the key is missing)")

    def number(self, data: dict, prefix: str, key: str, *, lo: float = -math.inf, hi: float = math.inf) -> float:
        value = data[key]
        name = f"{prefix}.{key}"
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
            raise self.fail(name, f"a finite number, got {value!r}")
        if not lo <= value <= hi:
            raise self.fail(name, f"a number in [{lo:g}, {hi:g}], got {value!r}")
        return float(value)

    def string(self, data: dict, prefix: str, key: str) -> str:
        value = data[key]
        if not isinstance(value, str) or not value.strip():
            raise self.fail(f"{prefix}.{key}" if prefix else key, f"a non-empty string, got {value!r}")
        return value


def parse_profile(data: dict, path: Path) -> AirframeProfile:
    """Validate a profile's parsed TOML ``data`` (read from ``path``, used in messages)."""
    r = _Reader(path)
    r.check_keys(data, "", ("airframe", "throttle", "limits", "gains", "trim_envelope"), optional=("autopilot",))

    af = r.table(data, "airframe")
    r.check_keys(af, "airframe", ("name", "jsbsim_model", "description"))
    name = r.string(af, "airframe", "name")
    model = r.string(af, "airframe", "jsbsim_model")
    if not model.replace("_", "").replace("-", "").isalnum():
        raise r.fail("airframe.jsbsim_model", f"a JSBSim model folder name, got {model!r}")

    th = r.table(data, "throttle")
    r.check_keys(th, "throttle", ("engines", "cmd_min", "cmd_max", "afterburner_above", "allow_afterburner"))
    engines = th["engines"]
    if isinstance(engines, bool) or not isinstance(engines, int) or not 1 <= engines <= 8:
        raise r.fail("throttle.engines", f"an integer in [1, 8], got {engines!r}")
    cmd_min = r.number(th, "throttle", "cmd_min", lo=0.0, hi=1.0)
    cmd_max = r.number(th, "throttle", "cmd_max", lo=0.0, hi=1.0)
    if cmd_max <= cmd_min:
        raise r.fail("throttle.cmd_max", f"a value above cmd_min = {cmd_min:g}, got {cmd_max:g}")
    ab_raw = th["afterburner_above"]
    if ab_raw is False:
        ab = None
    else:
        ab = r.number(th, "throttle", "afterburner_above", lo=0.0, hi=1.0)
    allow_ab = th["allow_afterburner"]
    if not isinstance(allow_ab, bool):
        raise r.fail("throttle.allow_afterburner", f"true or false, got {allow_ab!r}")
    if ab is not None and not allow_ab and cmd_max > ab:
        raise r.fail(
            "throttle.cmd_max",
            f"at most afterburner_above = {ab:g} while allow_afterburner is false, got {cmd_max:g}",
        )
    throttle = ThrottleMap(engines, cmd_min, cmd_max, ab, allow_ab)

    li = r.table(data, "limits")
    r.check_keys(li, "limits", tuple(k for k, _, _ in _LIMIT_KEYS))
    lim_vals = {
        f: r.number(li, "limits", k, lo=-10.0 if k == "load_factor_min" else 0.0) * s for k, f, s in _LIMIT_KEYS
    }
    for key, field_name, upper in (
        ("bank_max_deg", "bank_max_rad", 80.0 * DEG),
        ("alpha_stall_deg", "alpha_stall_rad", 60.0 * DEG),
    ):
        if not 0.0 < lim_vals[field_name] <= upper:
            raise r.fail(f"limits.{key}", f"a value in (0, {upper / DEG:g}] deg")
    if lim_vals["load_factor_max"] <= max(1.0, lim_vals["load_factor_min"]):
        raise r.fail("limits.load_factor_max", "a value above 1 and above load_factor_min")
    if lim_vals["load_factor_min"] >= 1.0:
        raise r.fail("limits.load_factor_min", "a value below 1")
    if lim_vals["speed_ref_max_mps"] <= lim_vals["speed_ref_min_mps"]:
        raise r.fail("limits.speed_ref_max_mps", "a value above speed_ref_min_mps")
    if lim_vals["overspeed_mps"] <= lim_vals["speed_ref_max_mps"]:
        raise r.fail("limits.overspeed_mps", "a value above speed_ref_max_mps")
    for key in ("aileron_max", "elevator_increment_max", "rudder_increment_max"):
        if not 0.0 < lim_vals[key] <= 1.0:
            raise r.fail(f"limits.{key}", "a value in (0, 1] (normalised surface command)")
    limits = Limits(**lim_vals)

    ga = r.table(data, "gains")
    r.check_keys(ga, "gains", _GAIN_KEYS)
    gains = Gains(**{k: r.number(ga, "gains", k, lo=-1e3, hi=1e3) for k in _GAIN_KEYS})

    te = r.table(data, "trim_envelope")
    r.check_keys(te, "trim_envelope", tuple(k for k, _, _ in _TRIM_KEYS))
    env_vals = {
        f: r.number(te, "trim_envelope", k, lo=-500.0 if "altitude" in k else 0.0) * s for k, f, s in _TRIM_KEYS
    }
    if env_vals["speed_max_mps"] <= env_vals["speed_min_mps"]:
        raise r.fail("trim_envelope.speed_max_mps", "a value above speed_min_mps")
    if env_vals["altitude_max_m"] <= env_vals["altitude_min_m"]:
        raise r.fail("trim_envelope.altitude_max_m", "a value above altitude_min_m")
    envelope = TrimEnvelope(**env_vals)

    rate_hz = None
    if "autopilot" in data:
        ap = r.table(data, "autopilot")
        r.check_keys(ap, "autopilot", ("rate_hz",))
        rate_hz = r.number(ap, "autopilot", "rate_hz", lo=1.0, hi=10000.0)

    return AirframeProfile(
        name=name,
        jsbsim_model=model,
        description=r.string(af, "airframe", "description"),
        source_file=str(path),
        throttle=throttle,
        limits=limits,
        gains=gains,
        trim_envelope=envelope,
        autopilot_rate_hz=rate_hz,
    )


def load_profile(name_or_path: str | os.PathLike, search_dirs: Iterable[Path | str] | None = None) -> AirframeProfile:
    """Load and validate an airframe profile by name (``"f16"``) or by path.

    Raises
    ------
    ProfileError
        The file is missing, not valid TOML, or a key is missing, unknown or out of range.
    """
    text = os.fspath(name_or_path)
    if text.endswith(".toml") or os.sep in text or (os.altsep and os.altsep in text):
        path = Path(text)
        if not path.is_file():
            raise ProfileError(f"{path}: profile file not found")
    else:
        try:
            path = find_aircraft_file(f"{text}.toml", search_dirs)
        except ProfileError as exc:
            raise ProfileError(f"airframe {text!r}: no profile {exc}") from None
    try:
        with path.open("rb") as fh:
            data = tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise ProfileError(f"{path}: not valid TOML: {exc}") from None
    except OSError as exc:
        raise ProfileError(f"{path}: cannot be read: {exc.strerror}") from None
    return parse_profile(data, path)
