"""Monte Carlo campaigns: many encounters, each flown unequipped and with avoidance, and their statistics.

A campaign is a TOML file:

* ``[campaign]``: ``name``, ``encounters`` (how many), ``seed``, ``avoidance`` (a list of laws, e.g.
  ``["none", "pncag"]``; ``none`` is the baseline of the ratios), ``model`` (``point-mass`` or
  ``jsbsim``), ``sensor`` (``truth`` or a tracked source);
* ``[encounters]``: ``source = "mit-ll-uncor"`` (:func:`pncag_fdm.encounters.pairing.pair_encounter`,
  keys ``own_speed_mps``, ``own_altitude_m``, ``t_cpa_s``, ``duration_s``), ``"parametric"``
  (:mod:`pncag_fdm.encounters.parametric` and its keys) or ``"csv"`` (``file``, relative to the campaign
  file: :mod:`pncag_fdm.encounters.table`);
* the scenario tables (``[guidance]``, ``[simulation]``, ...) as defaults for every flight, and the
  scenario's top-level ``origin_lat_deg``, ``origin_lon_deg``.

Encounter ``i`` is drawn from ``SeedSequence(seed, spawn_key=(i,))`` alone, so results do not depend
on the number of workers or on the order flights finish. Rows are written as chunks finish, as Parquet
part files written atomically under ``DIR/flights/``; run again on the same folder, the campaign flies
only the encounters that have no rows (a folder of another campaign is refused). ``DIR/campaign.json``
holds the statistics (:mod:`pncag_fdm.evaluation.statistics`) per avoidance law, ``DIR/campaign.md`` the laws side
by side (:func:`campaign_table`). Given a Dask scheduler, the
chunks fly on the cluster's workers and this process writes their parts (:mod:`pncag_fdm.studies.cluster`).
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import tomllib
from pathlib import Path

import numpy as np

from ..core.errors import PncagError, ScenarioError, StartError, TrimError
from ..guidance.registry import AVOIDANCE_LAWS

__all__ = [
    "CampaignConfig",
    "campaign_table",
    "load_campaign",
    "run_campaign",
    "summarize_campaign",
    "summarize_rows",
]

SOURCES = ("mit-ll-uncor", "parametric", "csv")
MODELS = ("point-mass", "jsbsim")
#: encounters per part file (and per job of a worker); the environment variable PNCAG_CAMPAIGN_CHUNK
#: overrides it for the command line (smaller parts resume closer to where a run was stopped)
CHUNK = 50
#: a campaign's guidance unless its [guidance] says otherwise: the 3D law with its safety cylinder sized
#: 10 % above DO-365's well-clear thresholds (4000 ft, 450 ft), so that a flight that keeps the cylinder
#: clear keeps well clear too (with the paper's R_p = 1 km a grazing flight loses it by construction,
#: REFERENCE.md section 3); the paper's sizes are one [guidance] table away
WELL_CLEAR_MARGIN = 0.10
GUIDANCE_DEFAULTS = {
    "law": "3d",
    "safety_radius_m": (1.0 + WELL_CLEAR_MARGIN) * 4000.0 * 0.3048,
    "safety_half_height_m": (1.0 + WELL_CLEAR_MARGIN) * 450.0 * 0.3048,
    "altitude_min_m": 0.0,
    "altitude_max_m": 15000.0,
}
#: what a draw that cannot start (an intruder inside the safety region, an ownship JSBSim cannot trim)
#: becomes: ``redraw`` (the default for the random sources) draws encounter ``i`` again from
#: ``SeedSequence(seed, spawn_key=(i, k))``, k = 1, 2, ... up to ``max_draws`` draws in all, and flies the
#: first that starts (its rows record ``draw = k``); ``reject`` (the only choice for a CSV file) keeps the
#: encounter as a ``rejected`` row. An encounter with no draw that starts is rejected either way. Rejected
#: encounters are left out of the statistics, and ``campaign.json`` counts both (``draws``).
UNSTARTABLE = ("redraw", "reject")
MAX_DRAWS = 10
#: the well-clear and NMAC events the statistics are computed for
EVENTS = ("nmac", "lowc_do365", "lowc_f3442")
#: the per-flight figures of a manoeuvre's size summarized per law (weighted mean, median, 95th percentile)
MANOEUVRE_COLUMNS = (
    "max_accel_cmd_avoidance_mps2",
    "max_lateral_deviation_m",
    "max_vertical_deviation_m",
    "goal_delay_s",
    "time_in_avoidance_s",
)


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
    compiled: bool = True  #: point-mass flights that :mod:`pncag_fdm.studies.compiled` covers fly compiled
    unstartable: str = "redraw"  #: what a draw that cannot start becomes: redrawn, or a rejected row
    max_draws: int = 10  #: draws of one encounter tried before it is rejected (1 unless redrawn)

    @property
    def schema(self):
        """The campaign's row schema (:mod:`pncag_fdm.evaluation.rows`)."""
        from ..evaluation.rows import campaign_columns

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
    known = {"name", "encounters", "seed", "avoidance", "model", "sensor", "compiled", "unstartable", "max_draws"}
    for k in c:
        if k not in known:
            raise ScenarioError(f"{path}: key 'campaign.{k}': unknown key (known: {', '.join(sorted(known))})")

    def need(key, ok, expected):
        v = c.get(key)
        if v is None or not ok(v):
            raise ScenarioError(f"{path}: key 'campaign.{key}': expected {expected}, got {v!r}")
        return v

    def is_int(v):
        return isinstance(v, int) and not isinstance(v, bool)

    name = need("name", lambda v: isinstance(v, str) and v, "a name")
    n = need("encounters", lambda v: is_int(v) and 1 <= v <= 10**8, "a whole number from 1 to 1e8")
    seed = need("seed", lambda v: is_int(v) and v >= 0, "a whole number >= 0")
    avoid = need(
        "avoidance",
        lambda v: isinstance(v, list) and v and len(set(v)) == len(v) and all(a in AVOIDANCE_LAWS for a in v),
        f"a list of distinct laws from {', '.join(AVOIDANCE_LAWS)}",
    )
    model = c.get("model", "point-mass")
    if model not in MODELS:
        raise ScenarioError(f"{path}: key 'campaign.model': expected one of {', '.join(MODELS)}, got {model!r}")
    sensor = c.get("sensor", "truth")
    from ..sim.sources import SENSOR_CHOICES

    if sensor not in SENSOR_CHOICES:
        raise ScenarioError(f"{path}: key 'campaign.sensor': expected one of {', '.join(SENSOR_CHOICES)}")
    compiled = c.get("compiled", True)
    if not isinstance(compiled, bool):
        raise ScenarioError(f"{path}: key 'campaign.compiled': expected true or false, got {compiled!r}")
    source = e.get("source")
    unstartable = c.get("unstartable", "reject" if source == "csv" else "redraw")
    if unstartable not in UNSTARTABLE:
        raise ScenarioError(
            f"{path}: key 'campaign.unstartable': expected one of {', '.join(UNSTARTABLE)}, got {unstartable!r}"
        )
    if unstartable == "redraw" and source == "csv":
        raise ScenarioError(f"{path}: key 'campaign.unstartable': expected \"reject\" (a CSV row cannot be redrawn)")
    max_draws = c.get("max_draws", MAX_DRAWS)
    if not is_int(max_draws) or not 1 <= max_draws <= 1000:
        raise ScenarioError(
            f"{path}: key 'campaign.max_draws': expected a whole number from 1 to 1000, got {max_draws!r}"
        )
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
    model = _model_of(cfg)
    reason = ""
    for k in range(cfg.max_draws):
        try:
            _draw(cfg, 0, model, k)
            return
        except _Unstartable as exc:
            reason = str(exc)
    if cfg.source == "csv":
        return  # the row is a rejected row of the campaign
    raise ScenarioError(f"{reason} (no draw of encounter 0 could start in campaign.max_draws = {cfg.max_draws})")


#: the keys of the encounter model's source and their defaults
MODEL_SOURCE_KEYS = {"own_speed_mps": 60.0, "own_altitude_m": 1500.0, "t_cpa_s": 150.0, "duration_s": 180.0}


def _check_source(source: str, raw: dict, where: str) -> dict:
    """The ``[encounters]`` keys checked once: parametric ranges, or the model source's numbers."""
    if source == "parametric":
        from ..encounters.parametric import check_parametric

        return check_parametric(raw, where=where)
    if source == "csv":
        from ..encounters.table import load_encounter_table

        unknown = sorted(set(raw) - {"file"})
        if unknown:
            raise ScenarioError(f"{where}: key 'encounters.{unknown[0]}': unknown key (known: file)")
        f = raw.get("file")
        if not isinstance(f, str) or not f:
            raise ScenarioError(f"{where}: key 'encounters.file': expected the name of a CSV file of encounters")
        p = Path(f)
        p = p if p.is_absolute() else Path(where).parent / p
        return {"file": str(p), "rows": load_encounter_table(p, key="encounters.file")}
    keys = dict(MODEL_SOURCE_KEYS)
    for k, v in raw.items():
        if k not in keys:
            raise ScenarioError(f"{where}: key 'encounters.{k}': unknown key (known: {', '.join(sorted(keys))})")
        if isinstance(v, bool) or not isinstance(v, int | float) or not v > 0:
            raise ScenarioError(f"{where}: key 'encounters.{k}': expected a positive number, got {v!r}")
        keys[k] = float(v)
    if not keys["t_cpa_s"] < keys["duration_s"]:
        raise ScenarioError(f"{where}: key 'encounters.t_cpa_s': expected a time before encounters.duration_s")
    return keys


def _model_of(cfg: CampaignConfig):
    """The encounter model a campaign samples (``None`` for the parametric source)."""
    if cfg.source != "mit-ll-uncor":
        return None
    from ..encounters import EncounterModel

    return EncounterModel.shipped()


class _Unstartable(Exception):
    """A draw that cannot start; ``drawn`` holds its drawn values."""

    def __init__(self, message: str, drawn: dict):
        super().__init__(message)
        self.drawn = drawn


def _spawn_key(index: int, draw: int) -> tuple[int, ...]:
    """The spawn key of encounter ``index``'s draw ``draw``: ``(index,)`` for the first, ``(index, draw)`` after."""
    return (index,) if draw == 0 else (index, draw)


def _draw(cfg: CampaignConfig, index: int, model, draw: int = 0):
    """Encounter ``index``'s draw ``draw``: its scenario and its row of drawn values (including ``weight``).

    A draw that cannot start raises :class:`_Unstartable` (a :class:`StartError` of the scenario).
    """
    from ..scenarios.loader import from_mapping

    rng = np.random.default_rng(np.random.SeedSequence(cfg.seed, spawn_key=_spawn_key(index, draw)))
    where = cfg.path
    if cfg.source == "parametric":
        from ..encounters.parametric import parametric_encounter

        mapping, drawn = parametric_encounter(rng, cfg.source_keys, cfg.template, name=f"{cfg.name}-{index}")
        drawn = {"weight": 1.0, **drawn}
        try:
            return from_mapping(mapping, where=where), drawn
        except StartError as exc:
            raise _Unstartable(str(exc), drawn) from None
    if cfg.source == "csv":
        from ..encounters.table import table_encounter

        row = cfg.source_keys["rows"][index]
        mapping, drawn = table_encounter(row, cfg.template, name=f"{cfg.name}-{index}")
        try:
            return from_mapping(mapping, where=f"{cfg.source_keys['file']} (line {row['_line']})"), drawn
        except StartError as exc:
            raise _Unstartable(str(exc), drawn) from None
    from ..encounters.pairing import pair_encounter
    from ..scenarios.intruders import TrajectoryIntruder

    keys = cfg.source_keys
    enc = pair_encounter(
        model, rng, own_speed_mps=keys["own_speed_mps"], own_altitude_m=keys["own_altitude_m"],
        t_cpa_s=keys["t_cpa_s"], duration_s=keys["duration_s"],
    )  # fmt: skip
    alt, v = keys["own_altitude_m"], keys["own_speed_mps"]
    mapping = {k: (dict(x) if isinstance(x, dict) else x) for k, x in cfg.template.items()}
    mapping.update(name=f"{cfg.name}-{index}", source="pncag_fdm.encounters.pairing (drawn)")
    mapping["ownship"] = {**mapping.get("ownship", {}), "position_m": [0.0, 0.0, alt], "speed_mps": v,
                          "heading_deg": 0.0, "goal_m": [0.0, v * (keys["duration_s"] + 120.0), alt]}  # fmt: skip
    mapping["simulation"] = {**mapping.get("simulation", {}), "duration_s": keys["duration_s"]}
    mapping.pop("intruder", None)
    sc = from_mapping(mapping, where=where)
    intruder = TrajectoryIntruder("intruder", enc.times_s, enc.positions_m, enc.velocities_mps)
    drawn = {
        "weight": enc.weight,
        "drawn_hmd_m": enc.hmd_m,
        "drawn_vmd_m": enc.vmd_m,
        "drawn_t_cpa_s": enc.t_cpa_s,
        "intruder_heading_at_cpa_deg": enc.intruder_heading_deg,
        "intruder_initial_speed_mps": enc.intruder_initial_speed_mps,
        "intruder_initial_altitude_m": enc.intruder_initial_altitude_m,
        "intruder_vertical_rate_mps": enc.intruder_vertical_rate_mps,
        "intruder_turn_rate_deg_s": enc.intruder_turn_rate_deg_s,
    }
    g = sc.guidance
    p0 = intruder.state_at(0.0).position_m
    dx, dy, dz = (p0[q] - sc.ownship.position_m[q] for q in range(3))
    if math.hypot(dx, dy) <= g.safety_radius_m and (g.law == "2d" or abs(dz) <= g.safety_half_height_m):
        raise _Unstartable(
            f"{where}: encounter {index}: the drawn intruder starts inside the ownship's safety region "
            f"(guidance.safety_radius_m{'' if g.law == '2d' else ', guidance.safety_half_height_m'}) "
            f"at {[float(p0[0]), float(p0[1]), float(p0[2])]}",
            drawn,
        )
    return dataclasses.replace(sc, intruders=(intruder,)), drawn


def draw_census(cfg: CampaignConfig, encounters: int | None = None, *, progress: bool = False) -> dict:
    """How the first ``encounters`` (default all) of the campaign's draws start, without flying them.

    Each encounter's draws are tried as :func:`fly_encounter` tries them, up to the draw's own check (an
    intruder inside the safety region); an ownship JSBSim cannot trim shows only in flight. Returns
    ``encounters``, ``redrawn`` (flown at a later draw), ``rejected`` (no draw starts), ``failed`` (a draw
    that raised something else, with the first such ``error``) and ``by_draw`` (draw index -> encounters).
    """
    from ..core.progress import Progress

    n = cfg.encounters if encounters is None else min(encounters, cfg.encounters)
    model = _model_of(cfg)
    by_draw: dict[int, int] = {}
    rejected = failed = 0
    first_error = None
    bar = Progress(n, enabled=progress, unit="draws")
    for i in range(n):
        for k in range(cfg.max_draws):
            try:
                _draw(cfg, i, model, k)
            except _Unstartable:
                continue
            except Exception as exc:  # noqa: BLE001 - counted, as a campaign would have a row of it
                failed += 1
                first_error = first_error or f"encounter {i}: {type(exc).__name__}: {exc}"
                break
            by_draw[k] = by_draw.get(k, 0) + 1
            break
        else:
            rejected += 1
        if i % 1000 == 999 or i == n - 1:
            bar.advance(1000 if i % 1000 == 999 else n % 1000)
    return {
        "encounters": n,
        "redrawn": sum(c for k, c in by_draw.items() if k > 0),
        "rejected": rejected,
        "failed": failed,
        "error": first_error,
        "by_draw": dict(sorted(by_draw.items())),
    }


def fly_encounter(
    cfg: CampaignConfig,
    index: int,
    model=None,
    *,
    aircraft=None,
    trajectories: Path | None = None,
    every_s: float | None = None,
    hook=None,
) -> list[dict]:
    """Encounter ``index`` flown with every avoidance law: one flat row per flight (:mod:`pncag_fdm.evaluation.rows`).

    ``model`` is the campaign's encounter model (:func:`_model_of`), parsed by the caller once;
    ``aircraft`` the worker's JSBSim aircraft (:func:`_worker_aircraft`). On the point-mass model a flight
    that :mod:`pncag_fdm.studies.compiled` covers flies compiled (column ``engine``: ``compiled`` or ``scalar``),
    unless ``campaign.compiled`` is false or its trajectory is kept: with ``trajectories`` (a folder)
    each flight's ``trajectory.csv`` is written there as ``<encounter>-<avoidance>.csv``, one sample
    every ``every_s`` seconds (all without).

    A draw that cannot start (:data:`UNSTARTABLE`) is drawn again or rejected; a flight that raises, or
    whose state became non-finite, is a row with its ``error``. ``hook(index, law)``, if given, is called
    before each flight in the process that flies it (fault injection in tests: it may raise, or end the
    process).
    """
    model = model if model is not None else _model_of(cfg)
    reasons: list[str] = []
    failed_starts: set[tuple] = set()
    first_drawn: dict = {}
    for k in range(cfg.max_draws):
        try:
            sc, drawn = _draw(cfg, index, model, k)
        except _Unstartable as exc:
            reasons.append(str(exc))
            first_drawn = first_drawn or exc.drawn
            continue
        except Exception as exc:  # a draw that fails is a row per law with its error; the campaign goes on
            return [_row(cfg, index, a, {}, k, error=f"{type(exc).__name__}: {exc}") for a in cfg.avoidance]
        start = (sc.ownship.speed_mps, sc.ownship.position_m[2], sc.ownship.gamma_rad)
        if start in failed_starts:  # the same ownship start cannot trim again
            reasons.append(reasons[-1])
            continue
        rows, trim = _fly_laws(cfg, index, sc, drawn, k, aircraft, trajectories, every_s, hook)
        if trim is None:
            return rows
        failed_starts.add(start)
        reasons.append(trim)
        first_drawn = first_drawn or drawn
    why = reasons[-1] if reasons else "no draw"
    tries = f" ({cfg.max_draws} draws)" if cfg.max_draws > 1 else ""
    return [
        _row(cfg, index, a, first_drawn, cfg.max_draws - 1, error=f"unstartable{tries}: {why}", rejected=True)
        for a in cfg.avoidance
    ]


def _row(cfg: CampaignConfig, index: int, law: str, drawn: dict, draw: int, *, error: str = "", rejected=False) -> dict:
    """A row's identity and draws (:data:`pncag_fdm.evaluation.rows.IDENTITY`), before its figures."""
    row = {"encounter": index, "avoidance": law, "model": cfg.model, "seed": cfg.seed, "weight": math.nan, **drawn}
    row.update(draw=draw, rejected=rejected, error=error)
    return row


def _fly_laws(cfg, index, sc, drawn, k, aircraft, trajectories, every_s, hook) -> tuple[list[dict], str | None]:
    """Draw ``k`` of encounter ``index`` (scenario ``sc``) flown with every law: one row each, and the error
    of a flight that could not be trimmed at its start (``None`` if none)."""
    from ..evaluation.metrics import summary_row
    from ..sim.loop import run
    from .compiled import fly_laws, unsupported

    key = _spawn_key(index, k)
    fast = set()
    if cfg.compiled and trajectories is None and cfg.model == "point-mass":
        fast = {a for a in cfg.avoidance if unsupported(sc, a, cfg.sensor) is None}
    compiled = {}
    if fast and hook is None:
        try:
            laws = [a for a in cfg.avoidance if a in fast]
            compiled = dict(zip(laws, fly_laws(sc, laws, seed=cfg.seed, spawn_key=key), strict=True))
        except Exception:  # flown one by one below, each with its own error
            compiled = {}
    rows, trim = [], None
    for a in cfg.avoidance:
        row = _row(cfg, index, a, drawn, k)
        try:
            if hook is not None:
                hook(index, a)
            if a in fast:
                summary = compiled[a] if a in compiled else fly_laws(sc, [a], seed=cfg.seed, spawn_key=key)[0]
            else:
                result = run(
                    sc, model=cfg.model, avoidance=a, sensor=cfg.sensor, seed=cfg.seed, spawn_key=key,
                    aircraft=aircraft,
                )  # fmt: skip
                summary = summary_row(result)
                if trajectories is not None:
                    _write_trajectory(result, trajectories / f"{index:09d}-{a}.csv", every_s)
            row.update({k2: v for k2, v in summary.items() if k2 not in ("avoidance", "model", "seed")})
            row["engine"] = "compiled" if a in fast else "scalar"
            if row.get("end_reason") == "non-finite":
                row["error"] = (
                    f"NonFiniteState: the model's state became non-finite at t = {row['flight_time_s']:.6g} s "
                    "(the figures are of the flight up to then)"
                )
        except Exception as exc:
            row["error"] = f"{type(exc).__name__}: {exc}"
            if isinstance(exc, TrimError):
                trim = trim or row["error"]
        rows.append(row)
    return rows, trim


def _write_trajectory(result, path: Path, every_s: float | None) -> None:
    """``result``'s columns as CSV at ``path``, thinned to one sample every ``every_s`` s, written atomically."""
    from ..core.atomic import atomic_write
    from ..outputs.export import decimate_indices

    rows = decimate_indices(result.columns["t_s"], every_s)
    atomic_write(path, lambda tmp: result.to_csv(tmp, rows=rows), what="trajectory")


def _worker_aircraft(cfg: CampaignConfig, model):
    """A worker's one JSBSim aircraft for the whole campaign (``None`` off JSBSim), warmed up on encounter 0.

    :func:`pncag_fdm.studies.pool.warm_jsbsim`: every counted flight is one on a used FDM.
    """
    if cfg.model != "jsbsim":
        return None
    from .pool import warm_jsbsim

    return warm_jsbsim(_first_startable(cfg, model))


def _first_startable(cfg: CampaignConfig, model):
    """The scenario of the campaign's first draw that starts (encounter 0's first such draw, as a rule)."""
    first = None
    for i in range(cfg.encounters):
        for k in range(cfg.max_draws):
            try:
                return _draw(cfg, i, model, k)[0]
            except _Unstartable as exc:
                first = first or exc
    raise PncagError(f"no draw of the campaign can start ({first})")


class _Chunks:
    """A campaign's chunks as a worker flies them, for every executor (:mod:`pncag_fdm.studies.pool`,
    :mod:`pncag_fdm.studies.cluster`): no file is written there.

    ``setup`` builds what a worker needs once (the encounter model, the JSBSim aircraft); ``fly`` returns
    a chunk's rows and, with ``save_trajectories``, its trajectory files as ``{name: bytes}`` (written on
    the worker to a temporary folder, then read back), for the campaign's process to write.
    """

    def __init__(self, cfg: CampaignConfig, save_trajectories: bool, every_s: float | None, hook=None):
        self.cfg, self.save_trajectories, self.every_s, self.hook = cfg, save_trajectories, every_s, hook

    def identity(self) -> str:
        """The campaign (its file, where it was read, the trajectory options, the hook) as a short digest."""
        import hashlib

        hook = None if self.hook is None else repr(self.hook)
        key = json.dumps(
            [self.cfg.text, str(Path(self.cfg.path).resolve()), self.save_trajectories, self.every_s, hook]
        )
        return hashlib.sha256(key.encode("utf-8")).hexdigest()[:16]

    def setup(self):
        model = _model_of(self.cfg)
        return model, _worker_aircraft(self.cfg, model)

    def fly(self, state, start: int, stop: int) -> tuple[list[dict], dict[str, bytes]]:
        model, aircraft = state
        kw = {"aircraft": aircraft, "hook": self.hook}
        if not self.save_trajectories:
            return [r for i in range(start, stop) for r in fly_encounter(self.cfg, i, model, **kw)], {}
        import tempfile

        with tempfile.TemporaryDirectory(prefix="pncag-chunk-") as tmp:
            folder = Path(tmp)
            rows = [
                r
                for i in range(start, stop)
                for r in fly_encounter(self.cfg, i, model, trajectories=folder, every_s=self.every_s, **kw)
            ]
            return rows, {p.name: p.read_bytes() for p in sorted(folder.glob("*.csv"))}


def _write_chunk(out: Path, cfg: CampaignConfig, schema, start: int, result: tuple[list[dict], dict[str, bytes]]):
    """A chunk flown by a worker, written here: its trajectory files, then its part file (each atomically)."""
    from ..core.atomic import atomic_write_bytes
    from ..outputs.parts import write_part

    rows, files = result
    for name, data in files.items():
        atomic_write_bytes(out / "trajectories" / Path(name).name, data, what="trajectory")
    write_part(out / "flights", start, rows, schema)


def _jobs(missing: list[int], chunk: int) -> list[tuple[int, int]]:
    """``(start, stop)`` ranges of at most ``chunk`` consecutive missing encounters (sorted ``missing``)."""
    jobs: list[tuple[int, int]] = []
    for i in missing:
        if jobs and jobs[-1][1] == i and i - jobs[-1][0] < chunk:
            jobs[-1] = (jobs[-1][0], i + 1)
        else:
            jobs.append((i, i + 1))
    return jobs


def run_campaign(
    cfg: CampaignConfig,
    out: str | Path,
    *,
    workers: int = 1,
    progress: bool = True,
    chunk: int | None = None,
    save_trajectories: bool = False,
    every_s: float | None = None,
    figures: str | Path | bool | None = None,
    scheduler: str | None = None,
    connect_timeout_s: float = 10.0,
    security=None,
    notice=None,
    hook=None,
) -> dict:
    """Fly what ``out`` lacks of the campaign, then write and return ``campaign.json``'s contents.

    ``workers`` processes (1: in this process; :mod:`pncag_fdm.studies.pool`) each fly chunks of ``chunk``
    encounters, and this process writes each chunk's rows as a part file as it arrives
    (:mod:`pncag_fdm.outputs.parts`); a worker that dies has its chunk flown by a new one.
    ``save_trajectories`` keeps every flight's trajectory under ``out/trajectories/`` (thinned to
    ``every_s``), flying the scalar path. The figures go to ``out/figures`` (``figures``: another
    folder, or ``False`` for none).

    Run again on the same folder, it flies only the encounters that have no rows; a part that cannot
    be read whole (truncated, corrupted) is moved to ``out/quarantine/`` and its encounters flown again,
    each move told to ``notice(line)`` (default: standard error).

    With ``scheduler`` (the address of a Dask scheduler, e.g. ``tcp://host:8786``; needs the ``cluster``
    extra) the cluster's workers fly the chunks instead and ``workers`` is not used: this process
    connects first (waiting at most ``connect_timeout_s``; a scheduler that does not answer is a
    :class:`PncagError` and no folder is made), then writes each chunk's part file as its rows come
    back (:mod:`pncag_fdm.studies.cluster`). The rows are those of the local pool. ``security`` (a
    ``distributed.Security``, or ``None`` for the Dask configuration's) is how it connects to a
    ``tls://`` scheduler (:func:`pncag_fdm.studies.cluster.connect`).

    ``hook(encounter, law)`` is called before each flight where it flies (:func:`fly_encounter`): a
    picklable callable for fault injection in tests.
    """
    client = None
    if scheduler is not None:
        try:
            from .cluster import connect
        except ImportError as exc:
            raise PncagError(
                f"--scheduler: needs the 'cluster' extra (pip install 'pncag_fdm[cluster]'): {exc}"
            ) from None
        client = connect(scheduler, timeout_s=connect_timeout_s, security=security)
    if notice is None:
        import sys

        def notice(line: str) -> None:
            print(line, file=sys.stderr, flush=True)

    flyer = _Chunks(cfg, save_trajectories, every_s, hook)
    try:
        return _fly_campaign(cfg, Path(out), client, workers, progress, chunk, flyer, figures, notice)
    finally:
        if client is not None:
            client.close()


def _open_folder(cfg: CampaignConfig, out: Path, save_trajectories: bool) -> None:
    """``out`` made a folder of this campaign (its ``campaign.toml``), or refused if it holds another."""
    from ..core.atomic import atomic_write_text

    marker = out / "campaign.toml"
    if marker.exists():
        try:
            same = marker.read_text(encoding="utf-8") == cfg.text
        except (OSError, UnicodeDecodeError) as exc:
            raise PncagError(f"{marker}: cannot read the campaign's file: {exc}") from None
        if not same:
            raise PncagError(f"{out}: the folder holds another campaign (its campaign.toml differs)")
    else:
        try:
            (out / "flights").mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise PncagError(f"{out}: cannot make the campaign folder: {exc.strerror or exc}") from None
        atomic_write_text(out / SOURCE_FILE, str(Path(cfg.path).resolve()) + "\n", what="campaign's source note")
        atomic_write_text(marker, cfg.text, what="campaign's file")
    for sub in ("flights", *(("trajectories",) if save_trajectories else ())):
        try:
            (out / sub).mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise PncagError(f"{out / sub}: cannot make the folder: {exc.strerror or exc}") from None


def _fly_campaign(cfg, out: Path, client, workers, progress, chunk, flyer: _Chunks, figures, notice) -> dict:
    """:func:`run_campaign`, on ``client``'s cluster when it is not ``None``."""
    from ..core.atomic import atomic_write_text
    from ..core.progress import Progress
    from ..outputs.parts import scan_parts
    from .pool import fly_here, fly_pool

    if chunk is None:
        raw = os.environ.get("PNCAG_CAMPAIGN_CHUNK", "")
        chunk = int(raw) if raw.isdigit() and int(raw) > 0 else CHUNK
    _open_folder(cfg, out, flyer.save_trajectories)
    schema = cfg.schema
    done_encounters, moved = scan_parts(out, schema, cfg.avoidance, cfg.encounters)
    for old, new, why in moved:
        notice(f"{old}: {why}; moved to {new}, its encounters are flown again")
    # a part is named by its first encounter, which no other part holds: parts written with another chunk
    # size resume as well
    starts = _jobs([i for i in range(cfg.encounters) if i not in done_encounters], chunk)
    bar = Progress(sum(b - a for a, b in starts), enabled=progress, unit="encounters")

    def arrived(start: int, stop: int, result) -> None:
        _write_chunk(out, cfg, schema, start, result)
        bar.advance(stop - start, f"encounters {start}-{stop - 1}")

    if client is not None:
        from .cluster import fly_chunks

        fly_chunks(client, flyer, starts, arrived, identity=flyer.identity())
    elif workers <= 1 or len(starts) <= 1:
        fly_here(flyer, starts, arrived)
    else:
        fly_pool(flyer, starts, arrived, workers=workers)
    stats = summarize_campaign(out)
    atomic_write_text(out / "campaign.json", json.dumps(stats, indent=2) + "\n", what="campaign's statistics")
    atomic_write_text(out / "campaign.md", campaign_table(stats), what="campaign's table")
    if figures is not False:
        write_campaign_figures(out, stats, out / "figures" if figures in (None, True) else Path(figures))
    return stats


def write_campaign_figures(out: str | Path, stats: dict | None = None, folder: str | Path | None = None) -> list:
    """The campaign's figures (:func:`pncag_fdm.outputs.plotting.plot_campaign`) in ``folder``
    (default ``out/figures``).

    Needs matplotlib (the ``plot`` extra); without it, nothing is drawn and ``[]`` is returned.
    """
    try:
        from ..outputs.plotting import plot_campaign
    except ImportError:
        return []
    stats = stats if stats is not None else summarize_campaign(out)
    return plot_campaign(read_rows(out), stats, Path(folder) if folder is not None else Path(out) / "figures")


#: the campaign folder's note of where its file was (its relative paths are relative to that)
SOURCE_FILE = "campaign-source.txt"


def campaign_encounter(folder: str | Path, index: int):
    """Encounter ``index`` of the campaign in ``folder``: ``(config, scenario, drawn values, spawn key)``.

    The draw is the one its rows record (``draw``), or, for an encounter not flown yet, the first that
    starts. Flown with ``run(scenario, model=config.model, sensor=config.sensor, seed=config.seed,
    spawn_key=spawn_key, avoidance=...)`` it is the flight of the campaign's row (JSBSim: up to the last
    bits of a reused FDM, :func:`_worker_aircraft`). A rejected encounter is a :class:`PncagError`.
    """
    folder = Path(folder)
    marker = folder / "campaign.toml"
    if not marker.is_file():
        raise PncagError(f"{folder}: not a campaign folder (no campaign.toml)")
    source = folder / SOURCE_FILE
    path = Path(source.read_text(encoding="utf-8").strip()) if source.is_file() else marker
    cfg = load_campaign(path, text=marker.read_text(encoding="utf-8"))
    if not 0 <= index < cfg.encounters:
        raise PncagError(f"--encounter {index}: expected 0 to {cfg.encounters - 1} (the campaign's encounters)")
    mine = [r for r in read_rows(folder) if r["encounter"] == index]
    if mine and mine[0]["rejected"]:
        raise PncagError(f"--encounter {index}: the campaign rejected it ({mine[0]['error']})")
    model = _model_of(cfg)
    draws = [mine[0]["draw"]] if mine else range(cfg.max_draws)
    for k in draws:
        try:
            scenario, drawn = _draw(cfg, index, model, k)
            return cfg, scenario, {**drawn, "draw": k}, _spawn_key(index, k)
        except _Unstartable as exc:
            reason = str(exc)
    raise PncagError(f"--encounter {index}: no draw of it can start ({reason})")


def read_rows(out: str | Path) -> list[dict]:
    """Every flight's row of a campaign folder, each part checked whole (:func:`pncag_fdm.outputs.parts.read_parts`)."""
    from ..outputs.parts import read_parts

    return read_parts(Path(out) / "flights")


def summarize_campaign(out: str | Path, *, bootstrap: int = 2000, encounters=None) -> dict:
    """The statistics of a campaign folder (module docstring), per avoidance law against ``none``.

    ``encounters`` (a set of encounter ids) restricts them to those encounters, e.g. the ones two
    campaigns share (``scripts/compare_campaigns.py``).
    """
    rows = read_rows(out)
    if encounters is not None:
        rows = [r for r in rows if r["encounter"] in encounters]
    return summarize_rows(rows, bootstrap=bootstrap)


def campaign_table(stats: dict) -> str:
    """The laws of a campaign's statistics side by side, as Markdown (``DIR/campaign.md``, printed by the CLI).

    Per law: P(NMAC) and P(LoWC DO-365) with their 95 % intervals, the risk and loss-of-well-clear ratios
    against ``none`` with their analytic intervals and the induced / resolved events, and the manoeuvres'
    weighted means and 95th percentiles.
    """

    def ci(v, c, f="{:.3g}"):
        if v is None:
            return "n/a"
        return f.format(v) + ("" if not c else " [" + f.format(c[0]) + ", " + f.format(c[1]) + "]")

    def man(e, col):
        m = e.get("manoeuvre", {}).get(col, {})
        return "-" if not m.get("n") else f"{m['mean']:.3g} / {m['p95']:.3g}"

    head = (
        "| law | P(NMAC) | P(LoWC DO-365) | risk ratio | NMAC induced / resolved | LoWC ratio | "
        "LoWC induced / resolved | peak avoidance cmd (m/s^2) | lateral dev. (m) | vertical dev. (m) | "
        "delay to goal (s) |"
    )
    lines = [head, "|" + "---|" * 11]
    for law, e in stats.get("avoidance", {}).items():
        cells = [law, ci(e["p_nmac"], e["p_nmac_ci95"]), ci(e["p_lowc_do365"], e["p_lowc_do365_ci95"])]
        if "risk_ratio" in e:
            cells += [
                ci(e["risk_ratio"], e.get("risk_ratio_ci95")),
                f"{e['induced_nmac']} / {e['resolved_nmac']}",
                ci(e["lowc_ratio"], e.get("lowc_ratio_ci95")),
                f"{e['induced_lowc']} / {e['resolved_lowc']}",
            ]
        else:
            cells += ["-"] * 4
        cells += [man(e, c) for c in MANOEUVRE_COLUMNS[:4]]
        lines.append("| " + " | ".join(cells) + " |")
    note = "Manoeuvres: weighted mean / 95th percentile per flight; intervals: 95 %."
    note += _left_out(stats)
    n_eff = [m.get("n_eff") for e in stats.get("avoidance", {}).values() for m in e.get("manoeuvre", {}).values()]
    n_eff = [x for x in n_eff if x]
    if n_eff:
        note += f" The weights' effective sample size (Kish) is {min(n_eff):.0f} flights"
        note += (
            f" of {stats.get('paired', stats['encounters'] - stats['failed'])}: the weighted figures rest on that many."
        )
    return "\n".join(lines) + "\n\n" + note + "\n"


def _left_out(stats: dict) -> str:
    """The sentence of what the figures leave out and what they are conditional on (empty if nothing)."""
    d = stats.get("draws", {})
    out = ""
    if stats.get("paired") is not None and stats["paired"] < stats["encounters"]:
        out += (
            f" The figures are over the {stats['paired']} of {stats['encounters']} encounters that every law flew:"
            f" {stats.get('failed', 0)} with a failed flight and {stats.get('rejected', 0)} rejected (no draw could"
            " start) are left out."
        )
    if d.get("redrawn"):
        out += (
            f" {d['redrawn']} encounters were drawn again because their first draw could not start"
            f" ({d['refused']} draws refused in all): the probabilities are conditional on a draw that starts."
        )
    return out


def _number(value) -> float:
    return math.nan if value is None else float(value)


def summarize_rows(rows: list[dict], *, bootstrap: int = 2000) -> dict:
    """:func:`summarize_campaign` of a list of rows."""
    from ..evaluation.statistics import ratio, weighted_proportion, weighted_summary

    by_law: dict[str, dict[int, dict]] = {}
    for r in rows:
        by_law.setdefault(r["avoidance"], {})[r["encounter"]] = r
    encounters = sorted({r["encounter"] for r in rows})
    rejected = {r["encounter"] for r in rows if r.get("rejected")}
    failed = {r["encounter"] for r in rows if r.get("error") and r["encounter"] not in rejected}
    good = [i for i in encounters if i not in failed and i not in rejected]
    first = {i: r for r in rows for i in (r["encounter"],)}  # one row per encounter (its draws are the same)
    redrawn = sum(1 for i in good if (first[i].get("draw") or 0) > 0)
    refused = sum(first[i].get("draw") or 0 for i in encounters) + len(rejected)
    stats: dict = {
        "encounters": len(encounters),
        "failed": len(failed),
        "rejected": len(rejected),
        "paired": len(good),
        "draws": {"redrawn": redrawn, "refused": refused, "rejected": len(rejected)},
        "failed_flights": {
            law: sum(1 for r in t.values() if r.get("error") and not r.get("rejected")) for law, t in by_law.items()
        },  # fmt: skip
        "avoidance": {},
    }
    if not good:
        return stats
    w = np.array([by_law[next(iter(by_law))][i]["weight"] for i in good], dtype=float)
    rng = np.random.default_rng(np.random.SeedSequence(0))
    base = by_law.get("none")
    for law, table in by_law.items():
        entry: dict = {"flights": len(good)}
        for ev in EVENTS:
            x = np.array([bool(table[i][ev]) for i in good])
            p = weighted_proportion(x, w)
            entry[f"p_{ev}"], entry[f"p_{ev}_ci95"] = p.p, list(p.ci95)
        if base is not None and law != "none":
            for ev, label in (("nmac", "risk_ratio"), ("lowc_do365", "lowc_ratio")):
                a = np.array([bool(table[i][ev]) for i in good])
                b = np.array([bool(base[i][ev]) for i in good])
                r = ratio(a, b, w, rng=rng, bootstrap=bootstrap)
                entry[label] = r.ratio
                entry[f"{label}_ci95"] = None if r.ci95_analytic is None else list(r.ci95_analytic)
                entry[f"{label}_ci95_bootstrap"] = None if r.ci95_bootstrap is None else list(r.ci95_bootstrap)
                short = "nmac" if ev == "nmac" else "lowc"
                entry[f"induced_{short}"], entry[f"resolved_{short}"] = r.induced, r.resolved
                entry.setdefault("warnings", []).extend(f"{label}: {m}" for m in r.warnings)
        entry["manoeuvre"] = {
            col: weighted_summary([_number(table[i].get(col)) for i in good], w) for col in MANOEUVRE_COLUMNS
        }
        stats["avoidance"][law] = entry
    return stats
