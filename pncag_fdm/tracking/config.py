"""Tracker parameters and their scenario keys (the ``[tracker]`` table)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from pncag_fdm.core.keys import Key, check_fields, config_defaults, config_values, parse_table

__all__ = ["TrackerConfig", "TRACKER_KEYS", "FILTERS", "BIAS_HANDLING", "MOTION_MODELS", "tracker_config_from_mapping"]

FILTERS = ("ekf", "ukf")
#: ``states``: per-track radar bias states with the sensor's bias prior (the default);
#: ``inflate``: R + diag(bias^2), no states; ``none``: biases ignored
BIAS_HANDLING = ("states", "inflate", "none")
#: ``cv``: one constant-velocity filter per radar track; ``imm``: an interacting multiple model of two
#: constant-velocity filters, a quiet and a manoeuvring one
MOTION_MODELS = ("cv", "imm")


#: every tracker scenario key with its default, unit and meaning: the one declaration of the tracker's parameters
#: (:class:`TrackerConfig`'s defaults come from it)
TRACKER_KEYS: tuple[Key, ...] = (
    Key("tracker", "filter", "choice", "ekf", "radar track filter: ekf or ukf (filterpy 2.0.0)", choices=FILTERS),
    Key(
        "tracker",
        "process_noise_psd_m2ps3",
        "float",
        10.0,
        "white-noise acceleration spectral density q per axis",
        "positive",
        unit="m^2/s^3",
    ),
    Key(
        "tracker",
        "motion_model",
        "choice",
        "imm",
        "radar tracks: cv (one constant-velocity filter) or imm (constant-velocity filters of q and "
        "imm_q_ratio q, interacting)",
        choices=MOTION_MODELS,
    ),
    Key("tracker", "imm_q_ratio", "float", 20.0, "imm: the manoeuvring model's q over the quiet one's", "positive"),
    Key(
        "tracker",
        "imm_switch_probability",
        "float",
        0.05,
        "imm: probability per scan of switching model (the Markov matrix's off-diagonal)",
        "fraction",
    ),
    Key(
        "tracker",
        "imm_initial_probability",
        "float",
        0.1,
        "imm: the manoeuvring model's probability when a track starts",
        "fraction",
    ),
    Key(
        "tracker",
        "adaptive_process_noise",
        "bool",
        False,
        "radar tracks: scale q by the fading-memory average of NIS per degree of freedom (at least 1)",
    ),
    Key(
        "tracker",
        "adaptive_memory",
        "float",
        0.7,
        "adaptive q: weight of the past in the NIS average, in (0, 1]",
        "fraction",
    ),
    Key(
        "tracker",
        "adaptive_max_scale",
        "float",
        30.0,
        "adaptive q: largest scale of q",
        "positive",
    ),
    Key("tracker", "gate_probability", "float", 0.999, "chi-square gate probability", "open_probability"),
    Key("tracker", "confirm_m", "int", 3, "M of M-of-N confirmation", choices=(2, 100)),
    Key("tracker", "confirm_n", "int", 4, "N of M-of-N confirmation", choices=(2, 100)),
    Key("tracker", "delete_after_s", "float", 15.0, "delete a track not updated for this long", "positive", unit="s"),
    Key(
        "tracker",
        "max_position_sigma_m",
        "float",
        3000.0,
        "delete a track whose position sigma exceeds this",
        "positive",
        unit="m",
    ),
    Key(
        "tracker",
        "bias_handling",
        "choice",
        "states",
        "radar biases: states (bias states), inflate (R + bias^2) or none",
        choices=BIAS_HANDLING,
    ),
    Key("tracker", "use_range_rate", "bool", True, "use the radar range rate"),
    Key(
        "tracker",
        "adsb_fresh_s",
        "float",
        3.0,
        "ADS-B track preferred over radar when updated within this",
        "nonnegative",
        unit="s",
    ),
    Key(
        "tracker",
        "max_speed_mps",
        "float",
        400.0,
        "largest intruder speed for two-point initiation",
        "positive",
        unit="m/s",
    ),
    Key(
        "tracker",
        "init_max_gap_s",
        "float",
        2.5,
        "how long a lone detection waits for its second point",
        "positive",
        unit="s",
    ),
)
_DEFAULTS = config_defaults(TRACKER_KEYS, "tracker")


@dataclass(frozen=True, slots=True, kw_only=True)
class TrackerConfig:
    """Tracker parameters (SI).

    Attributes
    ----------
    filter:
        ``"ekf"`` (filterpy ``ExtendedKalmanFilter``, default) or ``"ukf"`` (filterpy
        ``UnscentedKalmanFilter``, Merwe sigma points alpha=1, beta=2, kappa=0) for radar tracks.
        ADS-B tracks use the linear filterpy ``KalmanFilter`` (their measurement is linear).
    process_noise_psd_m2ps3:
        Spectral density ``q`` of the white-noise acceleration of the nearly-constant-velocity
        model, per axis, m^2/s^3: ``Q(dt) = q [[dt^3/3, dt^2/2], [dt^2/2, dt]]`` per axis. The
        default 10 keeps a 3 deg/s turn at 60 m/s (3.1 m/s^2) in track with a NEES near 4 in 2D;
        with q = 1 that turn breaks the track (measured by ``scripts/tracker_consistency.py``).
    motion_model, imm_q_ratio, imm_switch_probability, imm_initial_probability:
        ``"imm"``: each radar track is an interacting multiple model of two constant-velocity filters, of
        ``q`` and ``imm_q_ratio q`` (``tracker._RadarIMM``), switching with ``imm_switch_probability`` per
        scan, the second starting at ``imm_initial_probability``; the track reports the mixture. ``"cv"``:
        one filter of ``q``.
    adaptive_process_noise, adaptive_memory, adaptive_max_scale:
        Radar tracks: after each update the fading-memory average ``nu = a nu + (1 - a) NIS / m`` of the
        NIS per measured channel (``a`` the memory, ``nu`` starting at 1, its expected value) scales ``q``
        by ``min(max(nu, 1), max_scale)`` for the next prediction: a manoeuvre the constant-velocity
        model does not expect shows as innovations larger than their covariance says, and the track's
        covariance grows with them (adjustable process noise, Bar-Shalom, Li and Kirubarajan 2001,
        section 11.2).
    gate_probability:
        Chi-square gate on the innovation ``y' S^-1 y`` (probability the true detection is inside).
    confirm_m, confirm_n:
        M-of-N confirmation: a tentative radar track is confirmed with ``confirm_m`` hits within
        its first ``confirm_n`` scans (the two initiation points count), deleted otherwise.
    delete_after_s:
        A track not updated for longer than this is deleted, s.
    max_position_sigma_m:
        A track whose largest position standard deviation exceeds this is deleted, m.
    bias_handling:
        One of :data:`BIAS_HANDLING`.
    use_range_rate:
        Use the radar range rate when the scan carries it.
    adsb_fresh_s:
        An ADS-B track updated within this time is preferred over a radar track of the same
        intruder, s.
    max_speed_mps:
        Largest intruder speed considered by two-point initiation, m/s.
    init_max_gap_s:
        How long a single unassociated detection waits for its second point, s.
    """

    filter: str = _DEFAULTS["filter"]
    process_noise_psd_m2ps3: float = _DEFAULTS["process_noise_psd_m2ps3"]
    motion_model: str = _DEFAULTS["motion_model"]
    imm_q_ratio: float = _DEFAULTS["imm_q_ratio"]
    imm_switch_probability: float = _DEFAULTS["imm_switch_probability"]
    imm_initial_probability: float = _DEFAULTS["imm_initial_probability"]
    adaptive_process_noise: bool = _DEFAULTS["adaptive_process_noise"]
    adaptive_memory: float = _DEFAULTS["adaptive_memory"]
    adaptive_max_scale: float = _DEFAULTS["adaptive_max_scale"]
    gate_probability: float = _DEFAULTS["gate_probability"]
    confirm_m: int = _DEFAULTS["confirm_m"]
    confirm_n: int = _DEFAULTS["confirm_n"]
    delete_after_s: float = _DEFAULTS["delete_after_s"]
    max_position_sigma_m: float = _DEFAULTS["max_position_sigma_m"]
    bias_handling: str = _DEFAULTS["bias_handling"]
    use_range_rate: bool = _DEFAULTS["use_range_rate"]
    adsb_fresh_s: float = _DEFAULTS["adsb_fresh_s"]
    max_speed_mps: float = _DEFAULTS["max_speed_mps"]
    init_max_gap_s: float = _DEFAULTS["init_max_gap_s"]

    def __post_init__(self) -> None:
        if self.filter not in FILTERS:
            raise ValueError(f"TrackerConfig.filter must be one of {FILTERS}, got {self.filter!r}")
        if self.motion_model not in MOTION_MODELS:
            raise ValueError(f"TrackerConfig.motion_model must be one of {MOTION_MODELS}, got {self.motion_model!r}")
        if self.motion_model == "imm" and self.adaptive_process_noise:
            raise ValueError("TrackerConfig: adaptive_process_noise is for motion_model = 'cv'")
        if self.bias_handling not in BIAS_HANDLING:
            raise ValueError(f"TrackerConfig.bias_handling must be one of {BIAS_HANDLING}, got {self.bias_handling!r}")
        check_fields(
            self,
            positive=("process_noise_psd_m2ps3", "delete_after_s", "max_position_sigma_m", "max_speed_mps",
                      "init_max_gap_s"),
            nonnegative=("adsb_fresh_s",),
            probability=("gate_probability",),
        )  # fmt: skip
        if not 0.0 < self.gate_probability < 1.0:
            raise ValueError(f"TrackerConfig.gate_probability must lie in (0, 1), got {self.gate_probability}")
        for name in ("confirm_m", "confirm_n"):
            v = getattr(self, name)
            if not isinstance(v, int) or isinstance(v, bool) or v < 1:
                raise ValueError(f"TrackerConfig.{name} must be a positive integer, got {v!r}")
        if not 2 <= self.confirm_m <= self.confirm_n:
            raise ValueError(
                f"TrackerConfig needs 2 <= confirm_m <= confirm_n (two-point initiation), "
                f"got {self.confirm_m} of {self.confirm_n}"
            )


def tracker_config_from_mapping(table: Any, *, where: str, prefix: str = "tracker") -> TrackerConfig:
    """Build a :class:`TrackerConfig` from a scenario's ``[tracker]`` table.

    Raises
    ------
    ScenarioError
        One-line message naming ``where`` and the full key, for an unknown key, a wrong type,
        NaN/inf or an out-of-range value (including ``confirm_m > confirm_n`` and a gate
        probability of exactly 0 or 1).
    """
    from pncag_fdm.core.errors import ScenarioError

    v = parse_table(where, prefix, table, TRACKER_KEYS)
    if not 0.0 < v["gate_probability"] < 1.0:
        raise ScenarioError(
            f"{where}: key '{prefix}.gate_probability': expected a number in (0, 1), got {v['gate_probability']!r}"
        )
    if v["confirm_m"] > v["confirm_n"]:
        raise ScenarioError(
            f"{where}: key '{prefix}.confirm_m': expected at most confirm_n = {v['confirm_n']}, got {v['confirm_m']!r}"
        )
    if v["motion_model"] == "imm" and v["adaptive_process_noise"]:
        raise ScenarioError(
            f"{where}: key '{prefix}.adaptive_process_noise': expected false with motion_model = \"imm\" "
            "(the IMM's manoeuvring model does that job)"
        )
    return TrackerConfig(**config_values(TRACKER_KEYS, "tracker", v))
