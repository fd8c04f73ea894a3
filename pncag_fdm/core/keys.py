"""Key tables: one mechanism for every table of a scenario file (scenario, sensors, tracker).

A table's keys are :class:`Key` rows: the key's table and name (its unit in the name's suffix),
kind, default, check and meaning. :func:`parse_table` checks a parsed TOML table against them
and returns its values (defaults filled in, in the file's units); every mistake is a
:class:`~pncag_fdm.core.errors.ScenarioError` of one line naming the file (``where``), the full dotted
key and what was expected. The README's tables of keys are checked against these rows.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from .errors import ScenarioError, UnknownKeyError
from .limits import MAX_MAGNITUDE

__all__ = [
    "CHECKS", "KINDS", "REQUIRED", "Key", "check_fields", "config_defaults", "config_values", "default_cell",
    "key_error", "markdown_table", "parse_table", "unknown_key", "value_of",
]  # fmt: skip

REQUIRED = object()  #: marker of a key without a default

#: what a value can be: a string, a number, a whole number, true or false, three numbers, one of some strings,
#: a list of distinct ones of some strings, a number or a pair [low, high] of numbers (a range to draw from)
KINDS = ("str", "float", "int", "bool", "vec3", "choice", "choices", "range")
#: the checks of a number: ``(0, inf)``, ``[0, inf)``, ``(0, 1]``, ``[0, 1]``, ``(0, 1)``, ``0..7`` and ``(0, 180]``;
#: of a string: not empty
CHECKS = (
    "", "positive", "nonnegative", "fraction", "probability", "open_probability", "severity", "half_width_deg",
    "nonempty",
)  # fmt: skip

_EXPECTED = {
    "positive": ("a positive number", lambda x: x > 0.0),
    "nonnegative": ("a number >= 0", lambda x: x >= 0.0),
    "fraction": ("a number in (0, 1]", lambda x: 0.0 < x <= 1.0),
    "probability": ("a number in [0, 1]", lambda x: 0.0 <= x <= 1.0),
    "open_probability": ("a number in (0, 1)", lambda x: 0.0 < x < 1.0),
    "half_width_deg": ("a number in (0, 180]", lambda x: 0.0 < x <= 180.0),
}


@dataclass(frozen=True)
class Key:
    """One key of a scenario file.

    Attributes
    ----------
    section:
        The dotted name of its table: ``""`` at the top level, ``"guidance"``, ``"sensors.radar"``,
        ``"intruder"`` (an array of tables).
    name:
        The key.
    kind:
        One of :data:`KINDS`.
    default:
        The default value (in the file's units), ``None`` for an optional key with none, or
        :data:`REQUIRED`.
    doc:
        Its meaning, for the README.
    check:
        One of :data:`CHECKS` (numbers, and whole numbers for ``nonnegative`` and ``severity``).
    choices:
        The allowed strings of a ``choice`` or ``choices`` key, or the inclusive ``(low, high)`` range of
        an ``int``.
    unit:
        The unit, for the README's sensor and tracker tables (``"-"`` when dimensionless).
    field:
        The attribute of the configuration the key sets, when it is not the key's name (``azimuth_sigma_rad``
        for ``azimuth_sigma_deg``).
    scale:
        The factor from the file's unit to the configuration's (SI, radians): ``DEG`` for a ``_deg`` key.
    """

    section: str
    name: str
    kind: str
    default: object
    doc: str
    check: str = ""
    choices: tuple = ()
    unit: str = "-"
    field: str = ""
    scale: float = 1.0

    def __post_init__(self) -> None:
        if self.kind not in KINDS or self.check not in CHECKS:
            raise ValueError(f"key {self.dotted}: kind {self.kind!r} or check {self.check!r} unknown")

    @property
    def dotted(self) -> str:
        return f"{self.section}.{self.name}" if self.section else self.name

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    @property
    def attribute(self) -> str:
        """The configuration's attribute the key sets (its ``field``, else its name)."""
        return self.field or self.name

    def to_config(self, value):
        """``value`` (in the file's unit) in the configuration's unit."""
        return value if self.scale == 1.0 or value is None else value * self.scale


def config_defaults(keys: Iterable[Key], section: str) -> dict[str, Any]:
    """The defaults of ``section``'s keys as the configuration's attributes and units (a dataclass's defaults)."""
    return {k.attribute: k.to_config(k.default) for k in keys if k.section == section}


def config_values(keys: Iterable[Key], section: str, values: Mapping[str, Any]) -> dict[str, Any]:
    """:func:`parse_table`'s ``values`` of ``section`` as the configuration's keyword arguments."""
    return {k.attribute: k.to_config(values[k.name]) for k in keys if k.section == section}


def unknown_key(where: str, dotted: str, known: Iterable[str]) -> UnknownKeyError:
    """The error of a key no table declares: ``"{where}: key '{dotted}': unknown key (known: ...)"``."""
    return UnknownKeyError(f"{where}: key '{dotted}': unknown key (known: {', '.join(sorted(known))})", dotted)


def key_error(where: str, dotted: str, expected: str, got: object = REQUIRED) -> ScenarioError:
    """The error of a value: ``"{where}: key '{dotted}': expected {expected}, got {got!r}"``."""
    tail = "" if got is REQUIRED else f", got {got!r}"
    return ScenarioError(f"{where}: key '{dotted}': expected {expected}{tail}")


def _number(where: str, dotted: str, key: Key, raw: object, what: str | None = None) -> float:
    if isinstance(raw, bool) or not isinstance(raw, int | float):
        raise key_error(where, dotted, what or "a number", raw)
    x = float(raw)
    if not math.isfinite(x):
        raise key_error(where, dotted, what or "a finite number", raw)
    if abs(x) > MAX_MAGNITUDE:
        raise key_error(where, dotted, f"a number of magnitude at most {MAX_MAGNITUDE:g}", raw)
    if key.check in _EXPECTED:
        expected, ok = _EXPECTED[key.check]
        if not ok(x):
            raise key_error(where, dotted, expected, raw)
    return x


def value_of(where: str, dotted: str, key: Key, raw: object) -> object:
    """``raw`` checked against ``key`` and converted (numbers to float, arrays to tuples)."""
    if key.kind == "str":
        if not isinstance(raw, str) or (key.check == "nonempty" and not raw):
            raise key_error(where, dotted, "a string" if key.check != "nonempty" else "a non-empty string", raw)
        return raw
    if key.kind == "bool":
        if not isinstance(raw, bool):
            raise key_error(where, dotted, "true or false", raw)
        return raw
    if key.kind == "choice":
        if raw not in key.choices:
            raise key_error(where, dotted, "one of " + ", ".join(repr(c) for c in key.choices), raw)
        return raw
    if key.kind == "choices":
        ok = (
            isinstance(raw, list)
            and raw
            and len(set(map(repr, raw))) == len(raw)
            and all(x in key.choices for x in raw)
        )
        if not ok:
            raise key_error(where, dotted, "a list of distinct ones of " + ", ".join(key.choices), raw)
        return tuple(raw)
    if key.kind == "range":
        what = "a number or a pair [low, high]"
        pair = raw if isinstance(raw, list) else [raw, raw]
        if len(pair) != 2:
            raise key_error(where, dotted, what, raw)
        low, high = (_number(where, dotted, key, x, what) for x in pair)
        if low > high:
            raise key_error(where, dotted, what + " with low <= high", raw)
        return (low, high)
    if key.kind == "vec3":
        if not (isinstance(raw, list) and len(raw) == 3):
            raise key_error(where, dotted, "an array of 3 numbers [east, north, up]", raw)
        return tuple(_number(where, dotted, key, x, "an array of 3 finite numbers") for x in raw)
    if key.kind == "int":
        lo, hi = key.choices if key.choices else (None, None)
        if key.check == "severity":
            lo, hi = 0, 7
        if isinstance(raw, bool) or not isinstance(raw, int):
            raise key_error(where, dotted, "a whole number" if lo is None else f"a whole number from {lo} to {hi}", raw)
        if key.check == "nonnegative" and raw < 0:
            raise key_error(where, dotted, "a whole number >= 0", raw)
        if lo is not None and not lo <= raw <= hi:
            raise key_error(where, dotted, f"a whole number from {lo} to {hi}", raw)
        return raw
    return _number(where, dotted, key, raw)


def parse_table(where: str, label: str, table: object, keys: Iterable[Key], *, skip=()) -> dict[str, Any]:
    """Check ``table`` (named ``label`` in messages) against ``keys``; ``name -> value``, defaults filled in.

    Entries named in ``skip`` (sub-tables parsed on their own) are passed over.

    Raises
    ------
    ScenarioError
        The table is not a table, a key is unknown, a required key is missing, or a value is of the
        wrong kind, not finite, too large or out of range.
    """
    if not isinstance(table, Mapping):
        raise key_error(where, label or "(top level)", "a table", table)
    mine = {k.name: k for k in keys}
    out: dict[str, Any] = {}
    for name, raw in table.items():
        if name in skip:
            continue
        dotted = f"{label}.{name}" if label else name
        if name not in mine:
            raise unknown_key(where, dotted, mine)
        out[name] = value_of(where, dotted, mine[name], raw)
    for name, key in mine.items():
        if name not in out:
            if key.required:
                raise ScenarioError(f"{where}: missing key '{label + '.' if label else ''}{name}'")
            out[name] = key.default
    return out


def check_fields(obj: Any, *, positive=(), nonnegative=(), probability=()) -> None:
    """``__post_init__`` helper: raise ValueError naming the first field that is out of range."""
    cls = type(obj).__name__
    for group, test, what in (
        (positive, lambda v: v > 0, "a positive finite number"),
        (nonnegative, lambda v: v >= 0, "a non-negative finite number"),
        (probability, lambda v: 0 <= v <= 1, "a number in [0, 1]"),
    ):
        for name in group:
            v = getattr(obj, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) or not test(v):
                raise ValueError(f"{cls}.{name} must be {what}, got {v!r}")


def default_cell(key: Key) -> str:
    """A key's default as the README's tables write it: required, none, true/false, "text" or the number."""
    if key.required:
        return "required"
    if key.default is None:
        return "none"
    if isinstance(key.default, bool):
        return str(key.default).lower()
    if isinstance(key.default, str):
        return f'"{key.default}"'
    return repr(key.default)


def markdown_table(keys: Iterable[Key]) -> str:
    """``keys`` as the README's Markdown table: key, type (with the allowed values), default, meaning."""
    lines = ["| key | type | default | meaning |", "| --- | --- | --- | --- |"]
    for k in keys:
        kind = k.kind
        if k.kind in ("choice", "choices"):
            kind += ": " + ", ".join(f"`{c}`" for c in k.choices)
        elif k.kind == "int" and k.choices:
            kind += f" {k.choices[0]:,} to {k.choices[1]:,}"
        elif k.check == "nonnegative":
            kind += " >= 0"
        elif k.check == "positive":
            kind += " > 0"
        lines.append(f"| `{k.dotted}` | {kind} | {default_cell(k)} | {k.doc} |")
    return "\n".join(lines) + "\n"
