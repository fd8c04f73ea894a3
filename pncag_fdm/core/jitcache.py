"""numba's on-disk cache, kept from going stale across modules.

numba (``njit(cache=True)``) invalidates a cached function by the time stamp and size of the file that
defines it, not by those of the compiled functions it calls from other files, nor of the constants it
froze at compile time. After an edit of such a callee (``tracking/kernels.py``, say) the callers' caches
still load, and a kernel may read the wrong slot of a parameter vector with no error.

:func:`purge_stale` guards against it: it hashes the package's compiled sources (every module that uses
numba, and every module of the package those import, transitively), and when the hash differs from the
one it recorded, deletes the package's cached functions (``__pycache__/*.nbi``, ``*.nbc``) before any is
loaded, so that each is compiled afresh. An installed package never changes, so it pays only the hash
(a few milliseconds at import). A read-only install, or ``NUMBA_CACHE_DIR`` pointing elsewhere, is left
alone.
"""

from __future__ import annotations

import hashlib
import os
import re
from pathlib import Path

#: the file, under the package's ``__pycache__``, that records the compiled sources' hash
FINGERPRINT = "numba-sources.sha256"
_FROM = re.compile(r"^\s*from\s+(\.+|pncag_fdm\b)([\w.]*)\s+import\s+([^#\n]+)", re.MULTILINE)


def _module_file(root: Path, parts: list[str]) -> Path | None:
    base = root.joinpath(*parts)
    for f in (base.with_suffix(".py"), base / "__init__.py"):
        if f.is_file():
            return f
    return None


def _imports(root: Path, path: Path, text: str) -> set[Path]:
    """The package's modules that ``path`` imports with ``from ... import`` (relative or absolute)."""
    here = path.relative_to(root).parent.parts
    out: set[Path] = set()
    for dots, mod, names in _FROM.findall(text):
        if dots == "pncag_fdm":
            parts = [p for p in mod.split(".") if p]
        else:
            up = len(dots) - 1
            if up > len(here):
                continue
            parts = list(here[: len(here) - up]) + [p for p in mod.split(".") if p]
        f = _module_file(root, parts)
        if f is not None:
            out.add(f)
        for name in names.replace("(", " ").replace(")", " ").split(","):
            word = name.split(" as ")[0].strip()
            if word.isidentifier():
                g = _module_file(root, parts + [word])
                if g is not None:
                    out.add(g)
    return out


def _compiled_texts(root: Path) -> dict[Path, str]:
    texts = {p: p.read_text(encoding="utf-8") for p in root.rglob("*.py")}
    todo = [p for p, t in texts.items() if "numba" in t or "njit" in t]
    seen: dict[Path, str] = {}
    while todo:
        p = todo.pop()
        if p in seen or p not in texts:
            continue
        seen[p] = texts[p]
        todo.extend(_imports(root, p, texts[p]) - seen.keys())
    return seen


def compiled_sources(root: Path) -> list[Path]:
    """The modules under ``root`` that use numba, and those they import from the package, transitively."""
    return sorted(_compiled_texts(root))


def fingerprint(root: Path) -> str:
    """SHA-256 of the compiled sources' relative paths and contents."""
    h = hashlib.sha256()
    for p, text in sorted(_compiled_texts(root).items()):
        h.update(p.relative_to(root).as_posix().encode())
        h.update(b"\0")
        h.update(text.encode("utf-8"))
        h.update(b"\0")
    return h.hexdigest()


def purge_stale(root: Path | None = None) -> bool:
    """Delete the cached compiled functions under ``root`` (the package) if its compiled sources changed
    since the hash was last recorded; record the new hash. True when something was deleted."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return False
    root = Path(__file__).resolve().parents[1] if root is None else Path(root)
    record = root / "__pycache__" / FINGERPRINT
    try:
        now = fingerprint(root)
        if record.is_file() and record.read_text(encoding="ascii").strip() == now:
            return False
        deleted = False
        for f in list(root.rglob("__pycache__/*.nbi")) + list(root.rglob("__pycache__/*.nbc")):
            try:
                f.unlink()
                deleted = True
            except FileNotFoundError:  # another process got there first
                pass
        record.parent.mkdir(exist_ok=True)
        tmp = record.with_name(f"{FINGERPRINT}.{os.getpid()}.tmp")
        tmp.write_text(now + "\n", encoding="ascii")
        os.replace(tmp, record)
        return deleted
    except OSError:  # a read-only install: nothing of ours can go stale there
        return False
