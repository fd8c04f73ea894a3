"""Flying a campaign's encounters: every law on one encounter as rows, and the chunks a worker flies."""

from __future__ import annotations

import json
import math
from pathlib import Path

from ...core.errors import TrimError
from .config import CampaignConfig
from .drawing import Unstartable, draw_encounter, draw_spawn_key, encounter_model, first_startable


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

    ``model`` is the campaign's encounter model (:func:`encounter_model`), parsed by the caller once;
    ``aircraft`` the worker's JSBSim aircraft (:func:`worker_aircraft`). On the point-mass model a flight
    that :mod:`pncag_fdm.studies.compiled` covers flies compiled (column ``engine``: ``compiled`` or ``scalar``),
    unless ``campaign.compiled`` is false or its trajectory is kept; on JSBSim a flight flies the law's update
    compiled (:mod:`pncag_fdm.studies.compiled.jsbsim_loop`, the same flight; ``engine`` ``compiled-update``)
    unless ``campaign.compiled`` is false, its telemetry recorded only when its trajectory is kept. With
    ``trajectories`` (a folder)
    each flight's ``trajectory.csv`` is written there as ``<encounter>-<avoidance>.csv``, one sample
    every ``every_s`` seconds (all without).

    A draw that cannot start (:data:`UNSTARTABLE`) is drawn again or rejected; a flight that raises, or
    whose state became non-finite, is a row with its ``error``. ``hook(index, law)``, if given, is called
    before each flight in the process that flies it (fault injection in tests: it may raise, or end the
    process).
    """
    model = model if model is not None else encounter_model(cfg)
    reasons: list[str] = []
    failed_starts: set[tuple] = set()
    first_drawn: dict = {}
    for k in range(cfg.max_draws):
        try:
            sc, drawn = draw_encounter(cfg, index, model, k)
        except Unstartable as exc:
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
    from ...evaluation.metrics import summary_row
    from ...sim.loop import run
    from ..compiled import fly_laws, unsupported
    from ..compiled.jsbsim_loop import simulate_jsbsim
    from ..compiled.steps import compiled_law

    key = draw_spawn_key(index, k)
    lean = cfg.compiled and cfg.model == "jsbsim"
    fast = set()
    if cfg.compiled and trajectories is None and cfg.model == "point-mass":
        fast = {a for a in cfg.avoidance if unsupported(sc, a, cfg.sensor) is None}
    compiled = {}
    if fast and hook is None:
        try:
            laws = [a for a in cfg.avoidance if a in fast]
            flown = fly_laws(sc, laws, seed=cfg.seed, spawn_key=key, sensor=cfg.sensor)
            compiled = dict(zip(laws, flown, strict=True))
        except Exception:  # flown one by one below, each with its own error
            compiled = {}
    rows, trim = [], None
    for a in cfg.avoidance:
        row = _row(cfg, index, a, drawn, k)
        try:
            if hook is not None:
                hook(index, a)
            if a in fast:
                if a in compiled:
                    summary = compiled[a]
                else:
                    summary = fly_laws(sc, [a], seed=cfg.seed, spawn_key=key, sensor=cfg.sensor)[0]
            else:
                if lean:  # JSBSim: the law's update compiled, the telemetry only for a trajectory kept
                    how = {"law": compiled_law(sc, a), "telemetry": trajectories is not None, "flight": simulate_jsbsim}
                else:
                    how = {"avoidance": a}
                result = run(sc, model=cfg.model, sensor=cfg.sensor, seed=cfg.seed, spawn_key=key, aircraft=aircraft,
                             **how)  # fmt: skip
                summary = summary_row(result)
                if trajectories is not None:
                    _write_trajectory(result, trajectories / f"{index:09d}-{a}.csv", every_s)
            row.update({k2: v for k2, v in summary.items() if k2 not in ("avoidance", "model", "seed")})
            row["engine"] = "compiled" if a in fast else ("compiled-update" if lean else "scalar")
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
    from ...core.atomic import atomic_write
    from ...outputs.export import decimate_indices

    rows = decimate_indices(result.columns["t_s"], every_s)
    atomic_write(path, lambda tmp: result.to_csv(tmp, rows=rows), what="trajectory")


def worker_aircraft(cfg: CampaignConfig, model):
    """A worker's one JSBSim aircraft for the whole campaign (``None`` off JSBSim), warmed up on encounter 0.

    :func:`pncag_fdm.studies.pool.warm_jsbsim`: every counted flight is one on a used FDM.
    """
    if cfg.model != "jsbsim":
        return None
    from ..pool import warm_jsbsim

    return warm_jsbsim(first_startable(cfg, model))


class Chunks:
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
        model = encounter_model(self.cfg)
        return model, worker_aircraft(self.cfg, model)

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


def write_chunk(out: Path, cfg: CampaignConfig, schema, start: int, result: tuple[list[dict], dict[str, bytes]]):
    """A chunk flown by a worker, written here: its trajectory files, then its part file (each atomically)."""
    from ...core.atomic import atomic_write_bytes
    from ...outputs.parts import write_part

    rows, files = result
    for name, data in files.items():
        atomic_write_bytes(out / "trajectories" / Path(name).name, data, what="trajectory")
    write_part(out / "flights", start, rows, schema)
