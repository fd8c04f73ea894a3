"""Files written whole or not at all.

:func:`atomic_write` writes to a hidden temporary file beside the target and moves it into place with
:func:`os.replace` (atomic on one file system), so a reader sees the old file or the new one, never a
part of one. A write that fails (a full disk, a folder that refuses it, an error of the writer) removes
the temporary file and raises one :class:`~pncag_fdm.core.errors.PncagError` line naming the target.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable
from pathlib import Path

from .errors import PncagError

__all__ = ["atomic_write", "atomic_write_bytes", "atomic_write_text"]


def atomic_write(path: str | Path, write: Callable[[Path], None], *, what: str = "file") -> Path:
    """Call ``write(tmp)`` to fill a temporary file, then move it to ``path``; returns ``path``.

    An :class:`OSError` of the writer or of the move is a :class:`PncagError`: ``"{path}: cannot write the
    {what}: {reason}"``; any other exception of the writer propagates. Either way no temporary file is left.
    """
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        write(tmp)
        os.replace(tmp, path)
    except OSError as exc:
        _remove(tmp)
        reason = exc.strerror or str(exc) or type(exc).__name__
        raise PncagError(f"{path}: cannot write the {what}: {reason}") from None
    except BaseException:
        _remove(tmp)
        raise
    return path


def atomic_write_text(path: str | Path, text: str, *, what: str = "file") -> Path:
    """:func:`atomic_write` of ``text`` (UTF-8)."""
    return atomic_write(path, lambda tmp: tmp.write_text(text, encoding="utf-8"), what=what)


def atomic_write_bytes(path: str | Path, data: bytes, *, what: str = "file") -> Path:
    """:func:`atomic_write` of ``data``."""
    return atomic_write(path, lambda tmp: tmp.write_bytes(data), what=what)


def _remove(tmp: Path) -> None:
    with contextlib.suppress(OSError):
        tmp.unlink()
