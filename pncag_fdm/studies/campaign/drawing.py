"""Drawing a campaign's encounters: encounter ``i``'s draw ``k`` from its own stream; draws that cannot start."""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

import numpy as np

from ...core.errors import PncagError, StartError

if TYPE_CHECKING:  # config imports this module: the type alone, for the annotations
    from .config import CampaignConfig


def encounter_model(cfg: CampaignConfig):
    """The encounter model a campaign samples (``None`` for the parametric source)."""
    if cfg.source != "mit-ll-uncor":
        return None
    from ...encounters import EncounterModel

    return EncounterModel.shipped()


def model_scenario(cfg: CampaignConfig):
    """The scenario every encounter of an encounter-model campaign shares, without its intruder.

    The template with the ownship at the origin at ``own_altitude_m``, flying north at ``own_speed_mps``
    toward a goal past the encounter, for ``duration_s``; checked once per campaign (held by ``cfg``), since
    only the encounter's name and its drawn intruder differ from draw to draw (``cfg.model_scenario`` holds it
    once it has been checked).
    """
    from ...scenarios.loader import from_mapping

    keys = cfg.source_keys
    alt, v = keys["own_altitude_m"], keys["own_speed_mps"]
    mapping = {k: (dict(x) if isinstance(x, dict) else x) for k, x in cfg.template.items()}
    mapping.update(name=cfg.name, source="pncag_fdm.encounters.pairing (drawn)")
    mapping["ownship"] = {**mapping.get("ownship", {}), "position_m": [0.0, 0.0, alt], "speed_mps": v,
                          "heading_deg": 0.0, "goal_m": [0.0, v * (keys["duration_s"] + 120.0), alt]}  # fmt: skip
    mapping["simulation"] = {**mapping.get("simulation", {}), "duration_s": keys["duration_s"]}
    mapping.pop("intruder", None)
    return from_mapping(mapping, where=cfg.path)


class Unstartable(Exception):
    """A draw that cannot start; ``drawn`` holds its drawn values."""

    def __init__(self, message: str, drawn: dict):
        super().__init__(message)
        self.drawn = drawn


def draw_spawn_key(index: int, draw: int) -> tuple[int, ...]:
    """The spawn key of encounter ``index``'s draw ``draw``: ``(index,)`` for the first, ``(index, draw)`` after."""
    return (index,) if draw == 0 else (index, draw)


def draw_encounter(cfg: CampaignConfig, index: int, model, draw: int = 0):
    """Encounter ``index``'s draw ``draw``: its scenario and its row of drawn values (including ``weight``).

    A draw that cannot start raises :class:`Unstartable` (a :class:`StartError` of the scenario).
    """
    from ...scenarios.loader import from_mapping, starts_inside

    rng = np.random.default_rng(np.random.SeedSequence(cfg.seed, spawn_key=draw_spawn_key(index, draw)))
    where = cfg.path
    if cfg.source == "parametric":
        from ...encounters.parametric import parametric_encounter

        mapping, drawn = parametric_encounter(rng, cfg.source_keys, cfg.template, name=f"{cfg.name}-{index}")
        drawn = {"weight": 1.0, **drawn}
        try:
            return from_mapping(mapping, where=where), drawn
        except StartError as exc:
            raise Unstartable(str(exc), drawn) from None
    if cfg.source == "csv":
        from ...encounters.table import table_encounter

        row = cfg.source_keys["rows"][index]
        mapping, drawn = table_encounter(row, cfg.template, name=f"{cfg.name}-{index}")
        try:
            return from_mapping(mapping, where=f"{cfg.source_keys['file']} (line {row['_line']})"), drawn
        except StartError as exc:
            raise Unstartable(str(exc), drawn) from None
    from ...encounters.pairing import pair_encounter
    from ...scenarios.intruders import TrajectoryIntruder

    keys = cfg.source_keys
    enc = pair_encounter(
        model, rng, own_speed_mps=keys["own_speed_mps"], own_altitude_m=keys["own_altitude_m"],
        t_cpa_s=keys["t_cpa_s"], duration_s=keys["duration_s"],
    )  # fmt: skip
    sc = dataclasses.replace(cfg.model_scenario, name=f"{cfg.name}-{index}")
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
    if starts_inside(sc.ownship.position_m, p0, g):
        raise Unstartable(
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
    from ...core.progress import Progress

    n = cfg.encounters if encounters is None else min(encounters, cfg.encounters)
    model = encounter_model(cfg)
    by_draw: dict[int, int] = {}
    rejected = failed = 0
    first_error = None
    bar = Progress(n, enabled=progress, unit="draws")
    for i in range(n):
        try:
            k = first_start(cfg, i, model)[0]
        except Unstartable:
            rejected += 1
        except Exception as exc:  # noqa: BLE001 - counted, as a campaign would have a row of it
            failed += 1
            first_error = first_error or f"encounter {i}: {type(exc).__name__}: {exc}"
        else:
            by_draw[k] = by_draw.get(k, 0) + 1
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


def first_start(cfg: CampaignConfig, index: int, model, draws=None):
    """Encounter ``index``'s first draw that starts, of ``draws`` (default: its ``max_draws`` draws in order):
    ``(k, scenario, drawn)``. When none starts, the last draw's :class:`Unstartable` is raised."""
    last = None
    for k in range(cfg.max_draws) if draws is None else draws:
        try:
            return (k, *draw_encounter(cfg, index, model, k))
        except Unstartable as exc:
            last = exc
    raise last


def first_startable(cfg: CampaignConfig, model):
    """The scenario of the campaign's first draw that starts (encounter 0's first such draw, as a rule)."""
    first = None
    for i in range(cfg.encounters):
        try:
            return first_start(cfg, i, model)[1]
        except Unstartable as exc:
            first = first or exc
    raise PncagError(f"no draw of the campaign can start ({first})")
