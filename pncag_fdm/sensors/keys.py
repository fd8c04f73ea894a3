"""Key tables for scenario mappings: one row per key with its default, unit and meaning.

Both :mod:`pncag_fdm.sensors` and :mod:`pncag_fdm.tracking` describe their scenario
keys with :class:`KeySpec` rows and parse a TOML table against them with
:func:`parse_table`, which raises :class:`~pncag_fdm.errors.ScenarioError` with a
one-line message naming the file (``where``) and the full dotted key.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from pncag_fdm.errors import ScenarioError
from pncag_fdm.limits import MAX_MAGNITUDE

__all__ = ["KeySpec", "parse_table", "check_fields"]

#: kinds a key value can be checked against
KINDS = ("positive", "nonnegative", "probability", "open_probability", "bool", "int", "choice", "angle_half_width_deg")


@dataclass(frozen=True, slots=True)
class KeySpec:
    """One scenario key.

    Attributes
    ----------
    key:
        Full dotted key, e.g. ``"sensors.radar.range_sigma_m"``; the suffix names the unit.
    default:
        Default value, in the key's unit (degrees for ``_deg`` keys).
    unit:
        Unit of the value as written in the scenario (``"-"`` when dimensionless).
    meaning:
        One-line description, for the README table.
    kind:
        How the value is checked: one of ``KINDS``.
    choices:
        Allowed values for ``kind="choice"``, or the inclusive ``(low, high)`` range for ``kind="int"``.
    """

    key: str
    default: Any
    unit: str
    meaning: str
    kind: str
    choices: tuple = ()

    @property
    def name(self) -> str:
        """The last component of the dotted key."""
        return self.key.rsplit(".", 1)[-1]


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def _check(spec: KeySpec, value: Any) -> str | None:
    """The expectation a value fails, or None when it is acceptable."""
    k = spec.kind
    if k == "bool":
        return None if isinstance(value, bool) else "expected true or false"
    if k == "choice":
        ok = isinstance(value, str) and value in spec.choices
        return None if ok else "expected one of " + ", ".join(repr(c) for c in spec.choices)
    if k == "int":
        lo, hi = spec.choices
        ok = isinstance(value, int) and not isinstance(value, bool) and lo <= value <= hi
        return None if ok else f"expected an integer in [{lo}, {hi}]"
    if not _is_number(value) or not math.isfinite(value):
        names = {
            "positive": "a positive number",
            "nonnegative": "a non-negative number",
            "probability": "a number in [0, 1]",
            "open_probability": "a number in (0, 1)",
            "angle_half_width_deg": "a number in (0, 180]",
        }
        return "expected " + names[k]
    if abs(value) > MAX_MAGNITUDE:
        return f"expected a number of magnitude at most {MAX_MAGNITUDE:g}"
    if k == "positive" and not value > 0:
        return "expected a positive number"
    if k == "nonnegative" and not value >= 0:
        return "expected a non-negative number"
    if k == "probability" and not 0.0 <= value <= 1.0:
        return "expected a number in [0, 1]"
    if k == "open_probability" and not 0.0 < value < 1.0:
        return "expected a number in (0, 1)"
    if k == "angle_half_width_deg" and not 0.0 < value <= 180.0:
        return "expected a number in (0, 180]"
    return None


def parse_table(table: Any, specs: tuple[KeySpec, ...], prefix: str, *, where: str) -> dict[str, Any]:
    """Check a table against the specs whose key starts with ``prefix + '.'`` (no deeper dots).

    Returns a dict ``name -> value`` with defaults filled in (values in scenario units).

    Raises
    ------
    ScenarioError
        On a key not in the specs, a value of the wrong type, a non-finite number or
        a value out of range.
    """
    if not isinstance(table, Mapping):
        raise ScenarioError(f"{where}: key '{prefix}': expected a table, got {table!r}")
    mine = {s.name: s for s in specs if s.key.rsplit(".", 1)[0] == prefix}
    out: dict[str, Any] = {}
    for name, value in table.items():
        spec = mine.get(name)
        if spec is None:
            raise ScenarioError(f"{where}: key '{prefix}.{name}': unknown key (known: {', '.join(sorted(mine))})")
        problem = _check(spec, value)
        if problem is not None:
            raise ScenarioError(f"{where}: key '{spec.key}': {problem}, got {value!r}")
        out[name] = float(value) if _is_number(value) and spec.kind != "int" else value
    for name, spec in mine.items():
        out.setdefault(name, spec.default)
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
            if not _is_number(v) or not math.isfinite(v) or not test(v):
                raise ValueError(f"{cls}.{name} must be {what}, got {v!r}")
