"""A campaign's folder: its file, the note of where that file was, its rows, and one encounter of it again."""

from __future__ import annotations

from pathlib import Path

from ...core.errors import PncagError
from .config import CampaignConfig, load_campaign
from .drawing import Unstartable, draw_spawn_key, encounter_model, first_start

#: the campaign folder's note of where its file was (its relative paths are relative to that)
SOURCE_FILE = "campaign-source.txt"


def open_folder(cfg: CampaignConfig, out: Path, save_trajectories: bool) -> None:
    """``out`` made a folder of this campaign (its ``campaign.toml``), or refused if it holds another."""
    from ...core.atomic import atomic_write_text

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


def campaign_encounter(folder: str | Path, index: int):
    """Encounter ``index`` of the campaign in ``folder``: ``(config, scenario, drawn values, spawn key)``.

    The draw is the one its rows record (``draw``), or, for an encounter not flown yet, the first that
    starts. Flown with ``run(scenario, model=config.model, sensor=config.sensor, seed=config.seed,
    spawn_key=spawn_key, avoidance=...)`` it is the flight of the campaign's row (JSBSim: up to the last
    bits of a reused FDM, :func:`worker_aircraft`). A rejected encounter is a :class:`PncagError`.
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
    try:
        k, scenario, drawn = first_start(cfg, index, encounter_model(cfg), [mine[0]["draw"]] if mine else None)
    except Unstartable as exc:
        raise PncagError(f"--encounter {index}: no draw of it can start ({exc})") from None
    return cfg, scenario, {**drawn, "draw": k}, draw_spawn_key(index, k)


def read_rows(out: str | Path) -> list[dict]:
    """Every flight's row of a campaign folder, each part checked whole (:func:`pncag_fdm.outputs.parts.read_parts`)."""
    from ...outputs.parts import read_parts

    return read_parts(Path(out) / "flights")
