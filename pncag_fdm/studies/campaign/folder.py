"""A campaign's folder: its file, the note of where that file was, its rows, and one encounter of it again."""

from __future__ import annotations

from pathlib import Path

from ...core.errors import PncagError
from .config import CampaignConfig, load_campaign
from .drawing import Unstartable, draw_spawn_key, encounter_model, first_start

#: the campaign folder's note of where its file was (its relative paths are relative to that)
SOURCE_FILE = "campaign-source.txt"


def open_folder(cfg: CampaignConfig, out: Path, save_trajectories: bool, *, grow: bool = True) -> str | None:
    """``out`` made a folder of this campaign (its ``campaign.toml``), or refused if it holds another.

    With ``grow``, a folder whose file differs from ``cfg``'s only in comments, layout or a smaller
    ``campaign.encounters`` (the same tables and values otherwise) holds this campaign: its file and source
    note are replaced by ``cfg``'s and its rows kept (encounter ``i``'s draws do not depend on the count);
    when the count grew, the line saying so is returned for the caller to tell. A campaign cannot shrink:
    its rows beyond the count would be lost.
    """
    from ...core.atomic import atomic_write_text

    marker = out / "campaign.toml"
    old_n = check_folder(cfg, out, grow=grow)
    grown = None
    if old_n is not None and cfg.encounters > old_n:
        grown = f"{out}: the campaign grows from {old_n} to {cfg.encounters} encounters; its rows are kept"
    if old_n is None and not marker.exists():
        try:
            (out / "flights").mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise PncagError(f"{out}: cannot make the campaign folder: {exc.strerror or exc}") from None
    if old_n is not None or not marker.exists():
        atomic_write_text(out / SOURCE_FILE, str(Path(cfg.path).resolve()) + "\n", what="campaign's source note")
        atomic_write_text(marker, cfg.text, what="campaign's file")
    for sub in ("flights", *(("trajectories",) if save_trajectories else ())):
        try:
            (out / sub).mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise PncagError(f"{out / sub}: cannot make the folder: {exc.strerror or exc}") from None
    return grown


def check_folder(cfg: CampaignConfig, out: Path, *, grow: bool = True) -> int | None:
    """Refuse ``out`` if it holds another campaign than ``cfg`` (:func:`open_folder`), writing nothing.

    Returns the folder's encounter count when its file differs from ``cfg``'s but ``cfg`` is its campaign,
    the same or grown (:func:`open_folder`); ``None`` when there is no folder yet or the files are the same.
    """
    marker = out / "campaign.toml"
    if not marker.exists():
        return None
    try:
        old_text = marker.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise PncagError(f"{marker}: cannot read the campaign's file: {exc}") from None
    if old_text == cfg.text:
        return None
    old_n = _grown_from(cfg, out, old_text) if grow else None
    if old_n is None:
        raise PncagError(f"{out}: the folder holds another campaign (its campaign.toml differs)")
    if cfg.encounters < old_n:
        raise PncagError(
            f"{cfg.path}: key 'campaign.encounters': expected at least {old_n}, the encounters of the campaign "
            f"in {out} (a campaign grows, it cannot shrink)"
        )
    return old_n


def _grown_from(cfg: CampaignConfig, out: Path, old_text: str) -> int | None:
    """The folder's campaign's encounter count if it is ``cfg`` but for that count, else ``None``.

    The two files are compared as parsed TOML with ``campaign.encounters`` left out; a CSV source must name
    the same file once resolved (a relative path is relative to each campaign file).
    """
    import tomllib

    try:
        old, new = tomllib.loads(old_text), tomllib.loads(cfg.text)
    except tomllib.TOMLDecodeError:
        return None
    old_n = old.get("campaign", {}).pop("encounters", None)
    new.get("campaign", {}).pop("encounters", None)
    if old != new or not isinstance(old_n, int):
        return None
    if cfg.source == "csv":
        source = out / SOURCE_FILE
        where = Path(source.read_text(encoding="utf-8").strip()) if source.is_file() else out / "campaign.toml"
        file = Path(old["encounters"]["file"])
        if (file if file.is_absolute() else where.parent / file).resolve() != Path(cfg.source_keys["file"]).resolve():
            return None
    return old_n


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
