"""Running a campaign: what a folder lacks flown on an executor, then the statistics, table and figures."""

from __future__ import annotations

import json
import os
from pathlib import Path

from ...core.errors import PncagError
from .config import CHUNK, CampaignConfig
from .flying import Chunks, write_chunk
from .folder import open_folder, read_rows
from .report import campaign_table
from .statistics import summarize_campaign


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

    Run again on the same folder, it flies only the encounters that have no rows (with a larger
    ``campaign.encounters`` and nothing else changed, the campaign grows: :func:`.folder.open_folder`); a
    part that cannot be read whole (truncated, corrupted) is moved to ``out/quarantine/`` and its
    encounters flown again, each move told to ``notice(line)`` (default: standard error).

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
            from ..cluster import connect
        except ImportError as exc:
            raise PncagError(
                f"--scheduler: needs the 'cluster' extra (pip install 'pncag_fdm[cluster]'): {exc}"
            ) from None
        client = connect(scheduler, timeout_s=connect_timeout_s, security=security)
    if notice is None:
        import sys

        def notice(line: str) -> None:
            print(line, file=sys.stderr, flush=True)

    flyer = Chunks(cfg, save_trajectories, every_s, hook)
    try:
        return _fly_campaign(cfg, Path(out), client, workers, progress, chunk, flyer, figures, notice)
    finally:
        if client is not None:
            client.close()


def _fly_campaign(cfg, out: Path, client, workers, progress, chunk, flyer: Chunks, figures, notice) -> dict:
    """:func:`run_campaign`, on ``client``'s cluster when it is not ``None``."""
    from ...core.progress import Progress
    from ...outputs.parts import scan_parts
    from ..pool import fly_here, fly_pool

    if chunk is None:
        raw = os.environ.get("PNCAG_CAMPAIGN_CHUNK", "")
        chunk = int(raw) if raw.isdigit() and int(raw) > 0 else CHUNK
    grown = open_folder(cfg, out, flyer.save_trajectories)
    if grown is not None:
        notice(grown)
    schema = cfg.schema
    done_encounters, moved = scan_parts(out, schema, cfg.avoidance, cfg.encounters)
    for old, new, why in moved:
        notice(f"{old}: {why}; moved to {new}, its encounters are flown again")
    # a part is named by its first encounter, which no other part holds: parts written with another chunk
    # size resume as well
    starts = _jobs([i for i in range(cfg.encounters) if i not in done_encounters], chunk)
    bar = Progress(sum(b - a for a, b in starts), enabled=progress, unit="encounters")

    def arrived(start: int, stop: int, result) -> None:
        write_chunk(out, cfg, schema, start, result)
        bar.advance(stop - start, f"encounters {start}-{stop - 1}")

    if client is not None:
        from ..cluster import fly_chunks

        fly_chunks(client, flyer, starts, arrived, identity=flyer.identity())
    elif workers <= 1 or len(starts) <= 1:
        fly_here(flyer, starts, arrived)
    else:
        fly_pool(flyer, starts, arrived, workers=workers)
    return _write_results(out, figures)


def _write_results(out: Path, figures) -> dict:
    """``campaign.json``, ``campaign.md`` and the figures of the rows ``out`` holds; their statistics."""
    from ...core.atomic import atomic_write_text

    stats = summarize_campaign(out)
    atomic_write_text(out / "campaign.json", json.dumps(stats, indent=2) + "\n", what="campaign's statistics")
    atomic_write_text(out / "campaign.md", campaign_table(stats), what="campaign's table")
    if figures is not False:
        write_campaign_figures(out, stats, out / "figures" if figures in (None, True) else Path(figures))
    return stats


def report_campaign(cfg: CampaignConfig, out: str | Path, *, figures: str | Path | bool | None = None) -> dict:
    """The statistics, table and figures of the encounters ``out`` holds so far, flying nothing.

    For a campaign under way (its parts are written whole, each with every law's rows of its encounters) or
    stopped: ``campaign.json``, ``campaign.md`` and the figures are written as :func:`run_campaign` writes them
    at its end, over the encounters flown; ``stats["encounters"]`` says how many of ``cfg.encounters``. The
    folder must be this campaign's and hold at least one part.
    """
    out = Path(out)
    marker = out / "campaign.toml"
    if not marker.exists():
        raise PncagError(f"{out}: not a campaign folder (no campaign.toml): nothing flown to report")
    open_folder(cfg, out, False, grow=False)  # refuses another campaign's folder, a grown one too
    if not any((out / "flights").glob("part-*.parquet")):
        raise PncagError(f"{out}: no flight written yet: nothing to report")
    return _write_results(out, figures)


def write_campaign_figures(out: str | Path, stats: dict | None = None, folder: str | Path | None = None) -> list:
    """The campaign's figures (:func:`pncag_fdm.outputs.plotting.plot_campaign`) in ``folder``
    (default ``out/figures``).

    Needs matplotlib (the ``plot`` extra); without it, nothing is drawn and ``[]`` is returned.
    """
    try:
        from ...outputs.plotting import plot_campaign
    except ImportError:
        return []
    stats = stats if stats is not None else summarize_campaign(out)
    return plot_campaign(read_rows(out), stats, Path(folder) if folder is not None else Path(out) / "figures")
