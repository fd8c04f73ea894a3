"""TOML text from a mapping: the one writer of the package (sweeps' campaign files, drawn conflicts).

:func:`dumps` writes what :func:`tomllib.loads` reads back as the same mapping.
"""

from __future__ import annotations

import math
import re

__all__ = ["dumps"]

_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")
_ESCAPES = {'"': '\\"', "\\": "\\\\", "\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f", "\r": "\\r"}


def _string(s: str) -> str:
    out = []
    for ch in s:
        if ch in _ESCAPES:
            out.append(_ESCAPES[ch])
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04x}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def _key(k) -> str:
    if not isinstance(k, str):
        raise TypeError(f"a TOML key is a string, got {k!r}")
    return k if _BARE_KEY.fullmatch(k) else _string(k)


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0.0 else "-inf"
        return repr(v)  # the shortest text that reads back as the same float, valid TOML
    if isinstance(v, str):
        return _string(v)
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(f"cannot write {type(v).__name__} {v!r} as TOML")


def _is_array_of_tables(v) -> bool:
    return isinstance(v, list) and len(v) > 0 and all(isinstance(x, dict) for x in v)


def _write_table(lines: list[str], path: tuple[str, ...], table: dict, header: str | None) -> None:
    if header is not None:
        if lines:
            lines.append("")
        lines.append(header)  # even for an empty table, which reads back as {}
    for k, v in table.items():  # a table's own values before its sub-tables, which would take them
        if not isinstance(v, dict) and not _is_array_of_tables(v):
            lines.append(f"{_key(k)} = {_value(v)}")
    for k, v in table.items():
        name = ".".join(_key(p) for p in (*path, k))
        if isinstance(v, dict):
            _write_table(lines, (*path, k), v, f"[{name}]")
        elif _is_array_of_tables(v):
            for item in v:
                _write_table(lines, (*path, k), item, f"[[{name}]]")


def dumps(mapping: dict) -> str:
    """``mapping`` (as :func:`tomllib.loads` returns it) as TOML text: ``tomllib.loads(dumps(m)) == m``.

    Strings, whole numbers, floats (their shortest round-trip ``repr``; ``nan``, ``inf``), booleans,
    arrays, tables (``[a.b]``), arrays of tables (``[[a]]``) and inline tables inside arrays; no
    dates. Comments and layout of a file are not kept: the mapping is.
    """
    lines: list[str] = []
    _write_table(lines, (), mapping, None)
    return "\n".join(lines) + "\n"
