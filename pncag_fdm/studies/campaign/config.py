"""The campaign file: its keys checked once, its defaults, :class:`CampaignConfig`."""

from __future__ import annotations

import dataclasses
import functools
import tomllib
from pathlib import Path

from ...core.errors import ScenarioError
from ...core.keys import REQUIRED, Key, parse_table
from ...guidance.registry import AVOIDANCE_LAWS
from .drawing import Unstartable, encounter_model, first_start

SOURCES = ("mit-ll-uncor", "parametric", "csv")


MODELS = ("point-mass", "jsbsim")


#: encounters per part file (and per job of a worker); the environment variable PNCAG_CAMPAIGN_CHUNK
#: overrides it for the command line (smaller parts resume closer to where a run was stopped)
CHUNK = 50


#: a campaign's guidance unless its [guidance] says otherwise: the 3D law with its safety cylinder sized
#: 10 % above DO-365's well-clear thresholds (4000 ft, 450 ft), so that a flight that keeps the cylinder
#: clear keeps well clear too (with the paper's R_p = 1 km a grazing flight loses it by construction,
#: REFERENCE.md section 3), protected as DO-365's well-clear region (``region = "do365"``: the cylinder swept
#: the modified-tau horizon toward the ownship, so that its height is reached when well clear asks for it);
#: the paper's sizes and region are one [guidance] table away
WELL_CLEAR_MARGIN = 0.10
#: the well-clear region's margin (``guidance.region_margin``): a cylinder of 1.2 HMD* and 1.2 ZTHR swept the
#: modified-tau horizon. On 2,000 MIT LL encounters (docs/campaign/mitll-3d-wellclear.toml) the 3D law's LoWC
#: ratio is 0.050 with it and 0.114 with 0.1, for 2 m more of mean vertical deviation (README, "Results: the
#: well-clear region in 3D")
REGION_MARGIN = 0.20


GUIDANCE_DEFAULTS = {
    "law": "3d",
    "safety_radius_m": (1.0 + WELL_CLEAR_MARGIN) * 4000.0 * 0.3048,
    "safety_half_height_m": (1.0 + WELL_CLEAR_MARGIN) * 450.0 * 0.3048,
    "altitude_min_m": 0.0,
    "altitude_max_m": 15000.0,
    "region": "do365",
    "region_margin": REGION_MARGIN,
}


#: what a draw that cannot start (an intruder inside the safety region, an ownship JSBSim cannot trim)
#: becomes: ``redraw`` (the default for the random sources) draws encounter ``i`` again from
#: ``SeedSequence(seed, spawn_key=(i, k))``, k = 1, 2, ... up to ``max_draws`` draws in all, and flies the
#: first that starts (its rows record ``draw = k``); ``reject`` (the only choice for a CSV file) keeps the
#: encounter as a ``rejected`` row. An encounter with no draw that starts is rejected either way. Rejected
#: encounters are left out of the statistics, and ``campaign.json`` counts both (``draws``).
UNSTARTABLE = ("redraw", "reject")


MAX_DRAWS = 10


def campaign_keys() -> tuple[Key, ...]:
    """The ``[campaign]`` table's keys: the one declaration its check, the sweeps and the README's table use."""
    from ...sim.sources import SENSOR_CHOICES

    return (
        Key("campaign", "name", "str", REQUIRED, "The campaign's name (its flights' scenario names).", "nonempty"),
        Key("campaign", "encounters", "int", REQUIRED, "How many encounters (0 to N-1) are flown.",
            choices=(1, 10**8)),
        Key("campaign", "seed", "int", REQUIRED, "Seed of every draw: encounter i from SeedSequence(seed, (i,)).",
            "nonnegative"),
        Key("campaign", "avoidance", "choices", REQUIRED, "The laws flown on every encounter (none: the baseline "
            "of the ratios).", choices=AVOIDANCE_LAWS),
        Key("campaign", "model", "choice", "point-mass", "The ownship model.", choices=MODELS),
        Key("campaign", "sensor", "choice", "truth", "What the law knows of the intruders.",
            choices=SENSOR_CHOICES),
        Key("campaign", "compiled", "bool", True, "Point-mass flights the compiled path covers fly compiled; JSBSim "
            "flights fly the law's update compiled (the same flights, faster)."),
        Key("campaign", "unstartable", "choice", None, "A draw that cannot start is drawn again (redraw, the "
            "default for the random sources) or a rejected row (reject, the only choice for csv).",
            choices=UNSTARTABLE),
        Key("campaign", "max_draws", "int", MAX_DRAWS, "With redraw: the draws of one encounter tried before it "
            "is rejected.", choices=(1, 1000)),
    )  # fmt: skip


@dataclasses.dataclass(frozen=True)
class CampaignConfig:
    """A checked campaign file."""

    path: str
    name: str
    encounters: int
    seed: int
    avoidance: tuple[str, ...]
    model: str
    sensor: str
    source: str
    source_keys: dict  #: the checked [encounters] keys (parametric ranges, or the model source's numbers)
    template: dict
    text: str  #: the file's text, which identifies the campaign in its folder
    compiled: bool = (
        True  #: point-mass flights that :mod:`pncag_fdm.studies.compiled` covers fly compiled (JSBSim: the update)
    )
    unstartable: str = "redraw"  #: what a draw that cannot start becomes: redrawn, or a rejected row
    max_draws: int = 10  #: draws of one encounter tried before it is rejected (1 unless redrawn)

    @functools.cached_property
    def model_scenario(self):
        """An encounter-model campaign's shared scenario (:func:`.drawing.model_scenario`), checked once."""
        from .drawing import model_scenario

        return model_scenario(self)

    @property
    def schema(self):
        """The campaign's row schema (:mod:`pncag_fdm.evaluation.rows`)."""
        from ...evaluation.rows import campaign_columns

        names = ()
        if self.source == "csv":
            rows = self.source_keys["rows"]
            names = sorted({k for r in rows for k, v in r.items() if isinstance(v, float) and k != "weight"})
        return campaign_columns(self.source, names)


def load_campaign(path: str | Path, *, text: str | None = None) -> CampaignConfig:
    """Read and check a campaign file; every mistake is a one-line :class:`ScenarioError`.

    With ``text``, that is the file's content and ``path`` only names it (and anchors its relative paths).
    """
    path = Path(path)
    try:
        if text is None:
            text = path.read_text(encoding="utf-8-sig")
        data = tomllib.loads(text)
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"{path}: cannot read the campaign file: {exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{path}: not valid TOML: {exc}") from None
    c = data.get("campaign")
    e = data.get("encounters")
    if not isinstance(c, dict) or not isinstance(e, dict):
        raise ScenarioError(f"{path}: expected the tables [campaign] and [encounters]")
    checked = parse_table(str(path), "campaign", c, campaign_keys())
    name, n, seed, avoid = checked["name"], checked["encounters"], checked["seed"], checked["avoidance"]
    model, sensor, compiled = checked["model"], checked["sensor"], checked["compiled"]
    source = e.get("source")
    unstartable = checked["unstartable"] or ("reject" if source == "csv" else "redraw")
    if unstartable == "redraw" and source == "csv":
        raise ScenarioError(f"{path}: key 'campaign.unstartable': expected \"reject\" (a CSV row cannot be redrawn)")
    max_draws = checked["max_draws"]
    if "max_draws" in c and unstartable != "redraw":
        raise ScenarioError(f"{path}: key 'campaign.max_draws': only with campaign.unstartable = \"redraw\"")
    if source not in SOURCES:
        raise ScenarioError(f"{path}: key 'encounters.source': expected one of {', '.join(SOURCES)}, got {source!r}")
    keys = _check_source(source, {k: v for k, v in e.items() if k != "source"}, str(path))
    if source == "csv" and n > len(keys["rows"]):
        raise ScenarioError(
            f"{path}: key 'campaign.encounters': expected at most the {len(keys['rows'])} rows of {keys['file']}"
        )
    template = {k: v for k, v in data.items() if k not in ("campaign", "encounters")}
    template.setdefault("origin_lat_deg", 40.0)
    template.setdefault("origin_lon_deg", -75.0)
    if not isinstance(template.get("guidance", {}), dict):
        raise ScenarioError(f"{path}: key 'guidance': expected a table [guidance]")
    template["guidance"] = {**GUIDANCE_DEFAULTS, **template.get("guidance", {})}
    cfg = CampaignConfig(
        str(path), name, n, seed, tuple(avoid), model, sensor, source, keys, template, text, compiled,
        unstartable, max_draws if unstartable == "redraw" else 1,
    )  # fmt: skip
    _check_first_draw(cfg)
    return cfg


def _check_first_draw(cfg: CampaignConfig) -> None:
    """The scenario tables checked on encounter 0: a mistake in them is an error now, not a row per flight.

    A draw that cannot start (:class:`StartError`) is no mistake, unless no draw of encounter 0 can:
    then the ranges make every encounter unstartable.
    """
    try:
        first_start(cfg, 0, encounter_model(cfg))
    except Unstartable as exc:
        if cfg.source != "csv":  # a CSV row that cannot start is a rejected row of the campaign
            raise ScenarioError(
                f"{exc} (no draw of encounter 0 could start in campaign.max_draws = {cfg.max_draws})"
            ) from None


#: the keys of the encounter model's source and their defaults
MODEL_SOURCE_KEYS = {"own_speed_mps": 60.0, "own_altitude_m": 1500.0, "t_cpa_s": 150.0, "duration_s": 180.0}


def encounter_keys(source: str | None = None) -> tuple[Key, ...]:
    """The ``[encounters]`` table's keys: ``source``, then those of one source (all three without ``source``)."""
    from ...encounters.parametric import PARAMETRIC_KEYS

    docs = {
        "own_speed_mps": ("the ownship's cruise speed, north", "m/s"),
        "own_altitude_m": ("the ownship's altitude", "m"),
        "t_cpa_s": ("the time of the unequipped closest approach", "s"),
        "duration_s": ("the flight's duration", "s"),
    }
    by_source = {
        "mit-ll-uncor": tuple(
            Key("encounters", k, "float", v, docs[k][0], "positive", unit=docs[k][1])
            for k, v in MODEL_SOURCE_KEYS.items()
        ),
        "parametric": PARAMETRIC_KEYS,
        "csv": (Key("encounters", "file", "str", REQUIRED, "the CSV file of encounters, relative to the campaign "
                    "file (pncag_fdm.encounters.table)", "nonempty"),),
    }  # fmt: skip
    head = (Key("encounters", "source", "choice", REQUIRED, "where the encounters come from", choices=SOURCES),)
    if source is None:
        return head + tuple(k for ks in by_source.values() for k in ks)
    return head + by_source[source]


def _check_source(source: str, raw: dict, where: str) -> dict:
    """The ``[encounters]`` keys checked once: parametric ranges, the CSV file, or the model source's numbers."""
    if source == "parametric":
        from ...encounters.parametric import check_parametric

        return check_parametric(raw, where=where)
    values = parse_table(where, "encounters", {"source": source, **raw}, encounter_keys(source))
    if source == "csv":
        from ...encounters.table import load_encounter_table

        p = Path(values["file"])
        p = p if p.is_absolute() else Path(where).parent / p
        return {"file": str(p), "rows": load_encounter_table(p, key="encounters.file")}
    keys = {k: values[k] for k in MODEL_SOURCE_KEYS}
    if not keys["t_cpa_s"] < keys["duration_s"]:
        raise ScenarioError(f"{where}: key 'encounters.t_cpa_s': expected a time before encounters.duration_s")
    return keys
