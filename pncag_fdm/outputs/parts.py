"""A campaign's rows on disk: Parquet part files under ``DIR/flights/``, each written whole and checked when read.

A part ``part-<start>.parquet`` holds the rows of a chunk of consecutive encounters, every row in the
campaign's one schema (:mod:`pncag_fdm.evaluation.rows`), written atomically (:mod:`pncag_fdm.core.atomic`) with a CRC
of every data page. Read, a part is taken whole or not at all: it must open, pass its checksums, have
the campaign's columns and types, and hold each of its encounters once per avoidance law. A part that
fails is a :class:`PartError` naming the file; a campaign resumed on its folder moves such a part to
``DIR/quarantine/`` and flies its encounters again (:func:`scan_parts`).
"""

from __future__ import annotations

import os
from pathlib import Path

from ..core.atomic import atomic_write
from ..core.errors import PncagError

__all__ = ["PART_GLOB", "PartError", "part_name", "read_part", "read_parts", "scan_parts", "write_part"]

PART_GLOB = "part-*.parquet"
#: the folder (beside ``flights/``) where a resumed campaign moves the parts it cannot read whole
QUARANTINE = "quarantine"


class PartError(PncagError):
    """A part file that cannot be read whole: unreadable, corrupted, or of another schema."""

    def __init__(self, path: Path, reason: str, *, foreign: bool = False):
        super().__init__(f"{path}: {reason}")
        self.path, self.reason = Path(path), reason
        #: the part reads, but holds columns other than the campaign's (another version wrote it)
        self.foreign = foreign


def part_name(start: int) -> str:
    """The file name of the part whose first encounter is ``start``."""
    return f"part-{start:09d}.parquet"


def write_part(folder: Path, start: int, rows: list[dict], schema) -> Path:
    """The part of ``rows``, written atomically: each row completed to ``schema``
    (a :class:`~pncag_fdm.evaluation.rows.RowSchema`).

    A failed write (a full disk, a folder that refuses it) is one :class:`PncagError` line naming the part;
    nothing is left half-written.
    """
    import pyarrow.parquet as pq

    table = schema.table(rows)
    return atomic_write(
        Path(folder) / part_name(start),
        lambda tmp: pq.write_table(table, tmp, write_page_checksum=True),
        what="campaign part",
    )


def read_part(path: Path, schema=None, *, laws=None, encounters: int | None = None):
    """Part ``path`` as a ``pyarrow.Table``, checked whole; a :class:`PartError` if it is not.

    With ``schema`` its columns and types must be the schema's; with ``laws`` each encounter must have
    one row per law, and with ``encounters`` every encounter must be below it.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    path = Path(path)
    try:
        table = pq.read_table(path, page_checksum_verification=True)
    except (OSError, pa.ArrowException, ValueError) as exc:
        raise PartError(path, f"not a whole part file ({_one_line(exc)})") from None
    if schema is not None:
        want = schema.arrow()
        if table.schema.names != want.names or table.schema.types != want.types:
            got = dict(zip(table.schema.names, table.schema.types, strict=True))
            missing = [n for n in want.names if n not in got]
            extra = [n for n in got if n not in want.names]
            typed = [n for n, t in zip(want.names, want.types, strict=True) if n in got and got[n] != t]
            what = "; ".join(
                f"{label} {', '.join(names[:5])}{' ...' if len(names) > 5 else ''}"
                for label, names in (("lacks", missing), ("has unknown", extra), ("mistypes", typed))
                if names
            )
            raise PartError(path, f"its columns are not the campaign's ({what or 'another order'})", foreign=True)
    cols = set(table.schema.names)
    if "encounter" not in cols or "avoidance" not in cols:
        raise PartError(path, "no encounter or avoidance column", foreign=True)
    enc = table.column("encounter").to_pylist()
    avoid = table.column("avoidance").to_pylist()
    if any(e is None or e < 0 or (encounters is not None and e >= encounters) for e in enc):
        raise PartError(path, f"an encounter index outside 0 to {encounters - 1 if encounters else 'n'}")
    seen: dict[int, list[str]] = {}
    for e, a in zip(enc, avoid, strict=True):
        seen.setdefault(e, []).append(a)
    if laws is not None:
        bad = next((e for e, got in seen.items() if sorted(got) != sorted(laws)), None)
        if bad is not None:
            raise PartError(path, f"encounter {bad} has rows {sorted(seen[bad])}, expected one per law {list(laws)}")
    elif any(len(set(got)) != len(got) for got in seen.values()):
        raise PartError(path, "an encounter has two rows of one law")
    return table


def read_parts(folder: Path) -> list[dict]:
    """Every row of the parts in ``folder``, each part checked whole and all of one schema.

    A part that is not whole, of another schema than the first, or holding an encounter another part
    holds too is a :class:`PartError`.
    """
    rows: list[dict] = []
    first = None
    owner: dict[int, Path] = {}
    for p in sorted(Path(folder).glob(PART_GLOB)):
        table = read_part(p)
        if first is None:
            first = table.schema
        elif not table.schema.equals(first):
            raise PartError(p, "its columns differ from the other parts'", foreign=True)
        for e in set(table.column("encounter").to_pylist()):
            if e in owner:
                raise PartError(p, f"encounter {e} is in {owner[e].name} too")
            owner[e] = p
        rows.extend(table.to_pylist())
    return rows


def scan_parts(out: Path, schema, laws, encounters: int) -> tuple[set[int], list[tuple[Path, Path, str]]]:
    """The encounters that ``out/flights`` holds whole, and the parts moved to ``out/quarantine``.

    A part that cannot be read whole, or that holds an encounter an earlier part holds, is moved to
    ``out/quarantine/`` (its name kept, a number added if taken) so that its encounters are flown again:
    returned as ``(old path, new path, reason)``. A part of another schema (written by another version)
    is not moved: it is a :class:`PartError`, for the user to decide.
    """
    done: set[int] = set()
    moved: list[tuple[Path, Path, str]] = []
    for p in sorted((Path(out) / "flights").glob(PART_GLOB)):
        try:
            table = read_part(p, schema, laws=laws, encounters=encounters)
            held = set(table.column("encounter").to_pylist())
            twice = sorted(held & done)
            if twice:
                raise PartError(p, f"encounter {twice[0]} is in an earlier part too")
        except PartError as exc:
            if exc.foreign:
                raise PartError(
                    p, exc.reason + ": another version of pncag_fdm wrote it; fly the campaign into a new folder"
                ) from None
            moved.append((p, _quarantine(p, Path(out) / QUARANTINE), exc.reason))
            continue
        done |= held
    return done, moved


def _quarantine(path: Path, folder: Path) -> Path:
    folder.mkdir(exist_ok=True)
    target = folder / path.name
    n = 1
    while target.exists():
        target = folder / f"{path.stem}.{n}{path.suffix}"
        n += 1
    os.replace(path, target)
    return target


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= 200 else text[:197] + "..."
