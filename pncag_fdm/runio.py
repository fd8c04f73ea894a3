"""A finished run, read back from its folder or taken from memory, for plots and exports.

A run folder (written by ``pncag run ... --out DIR``) holds ``summary.json``
(:func:`pncag_fdm.metrics.summarize`) and ``trajectory.csv``
(:meth:`pncag_fdm.simulation.SimulationResult.to_csv`: a header of column names,
one row per integration step). :func:`load_run` reads both into a :class:`RunData`;
:meth:`RunData.from_result` builds the same object from an in-memory result without
touching the disk. Plotting (:mod:`pncag_fdm.plotting`) and exports
(:mod:`pncag_fdm.export`) consume :class:`RunData` only; neither runs a simulation.

Every problem with a folder is a :class:`~pncag_fdm.errors.PncagError` whose one-line
message names the folder (or file) and what is missing or invalid.

Columns the consumers need (:data:`REQUIRED_COLUMNS`) must be present; every other
column (the command's ENU vector, velocities, a JSBSim run's attitude, achieved
accelerations, surfaces, saturation flags) is optional and looked up with
:meth:`RunData.get`.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import PncagError

SUMMARY_FILE = "summary.json"
TRAJECTORY_FILE = "trajectory.csv"

#: Columns every run must have (SI units, ENU frame).
REQUIRED_COLUMNS = ("t_s", "own_x_m", "own_y_m", "own_z_m", "mode")
#: Summary keys every run must have.
REQUIRED_SUMMARY_KEYS = ("scenario", "model", "law", "safety_radius_m", "origin_lat_deg", "origin_lon_deg")

_INTRUDER_COLUMN = re.compile(r"^int(\d+)_([xyz])_m$")


@dataclass(frozen=True)
class Separation:
    """Separation of the ownship from one intruder over time (one value per sample).

    Attributes
    ----------
    range_m:
        3D range, m.
    horizontal_m:
        Horizontal range ``d_h``, m.
    vertical_m:
        Signed vertical offset of the intruder above the ownship ``d_z``, m.
    normalized:
        ``max(d_h / R_p, |d_z| / R_h)`` for the 3D law, ``d_h / R_p`` for the 2D law
        (the definition of :mod:`pncag_fdm.metrics`); at least 1 exactly when the
        ownship stays outside the safety region.
    """

    range_m: np.ndarray
    horizontal_m: np.ndarray
    vertical_m: np.ndarray
    normalized: np.ndarray


@dataclass(frozen=True, eq=False)
class RunData:
    """One finished run: its summary and its time histories.

    Attributes
    ----------
    summary:
        The contents of ``summary.json`` (see :func:`pncag_fdm.metrics.summarize`).
    columns:
        Column name -> float array over the samples (``t_s`` in s, positions in m,
        velocities in m/s, accelerations in m/s^2, angles in rad, local ENU frame).
    path:
        The run folder it was read from, or ``None`` for a run taken from memory.
    """

    summary: dict
    columns: dict[str, np.ndarray]
    path: Path | None = None

    def __post_init__(self):
        _validate(self.summary, self.columns, self.where)

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_result(cls, result, summary: dict) -> RunData:
        """Build from an in-memory :class:`~pncag_fdm.simulation.SimulationResult` and its summary.

        Parameters
        ----------
        result:
            The simulation result; its ``columns`` are copied as float arrays.
        summary:
            ``pncag_fdm.metrics.summarize(result)`` (or the same dict read from disk).

        Returns
        -------
        RunData
            With ``path=None``.
        """
        cols = {name: np.asarray(values, dtype=float) for name, values in result.columns.items()}
        return cls(summary=dict(summary), columns=cols, path=None)

    # ------------------------------------------------------------------ accessors
    @property
    def where(self) -> str:
        """Where the run came from, for messages: its folder, or its scenario/model when in memory."""
        if self.path is not None:
            return str(self.path)
        return f"run {self.summary.get('scenario', '?')!s}/{self.summary.get('model', '?')!s} (in memory)"

    @property
    def scenario(self) -> str:
        """Scenario name."""
        return str(self.summary["scenario"])

    @property
    def model(self) -> str:
        """Ownship model name (``point-mass``, ``jsbsim``, ...)."""
        return str(self.summary["model"])

    @property
    def law(self) -> str:
        """PNCAG law, ``"2d"`` or ``"3d"``."""
        return str(self.summary["law"])

    @property
    def t(self) -> np.ndarray:
        """Sample times, s."""
        return self.columns["t_s"]

    @property
    def n_intruders(self) -> int:
        """Number of intruders (``int{i}_x_m`` columns, i = 0, 1, ...)."""
        return _count_intruders(self.columns)

    @property
    def safety_radius_m(self) -> float:
        """R_p, m."""
        return float(self.summary["safety_radius_m"])

    @property
    def safety_half_height_m(self) -> float | None:
        """R_h, m (``None`` when the summary lacks it)."""
        v = self.summary.get("safety_half_height_m")
        return None if v is None else float(v)

    def has(self, *names: str) -> bool:
        """True when every named column is present."""
        return all(n in self.columns for n in names)

    def get(self, name: str) -> np.ndarray | None:
        """The named column, or ``None`` when the run does not carry it."""
        return self.columns.get(name)

    def intruder_name(self, i: int) -> str:
        """Label of intruder ``i`` (from the summary, else ``intruder<i>``)."""
        per = self.summary.get("intruders") or []
        if i < len(per) and isinstance(per[i], dict) and per[i].get("name"):
            return str(per[i]["name"])
        return f"intruder{i}"

    def own_position(self) -> np.ndarray:
        """Ownship positions, shape (n, 3), m."""
        c = self.columns
        return np.column_stack([c["own_x_m"], c["own_y_m"], c["own_z_m"]])

    def intruder_position(self, i: int) -> np.ndarray:
        """Positions of intruder ``i``, shape (n, 3), m."""
        c = self.columns
        return np.column_stack([c[f"int{i}_x_m"], c[f"int{i}_y_m"], c[f"int{i}_z_m"]])

    def separation(self, i: int) -> Separation:
        """Separation from intruder ``i``, as :mod:`pncag_fdm.metrics` defines it."""
        c = self.columns
        dx = c[f"int{i}_x_m"] - c["own_x_m"]
        dy = c[f"int{i}_y_m"] - c["own_y_m"]
        dz = c[f"int{i}_z_m"] - c["own_z_m"]
        dh = np.hypot(dx, dy)
        if self.law == "3d":
            norm = np.maximum(dh / self.safety_radius_m, np.abs(dz) / self.safety_half_height_m)
        else:
            norm = dh / self.safety_radius_m
        return Separation(range_m=np.hypot(dh, dz), horizontal_m=dh, vertical_m=dz, normalized=norm)


# ---------------------------------------------------------------------- loading
def load_run(run_dir: str | Path) -> RunData:
    """Read a run folder (``summary.json`` and ``trajectory.csv``).

    Parameters
    ----------
    run_dir:
        The folder written by ``pncag run ... --out DIR``.

    Returns
    -------
    RunData

    Raises
    ------
    PncagError
        The folder does not exist, a file is missing, unreadable or unparsable, or a
        required column or summary key is missing or invalid; the one-line message
        names the folder or file.
    """
    folder = Path(run_dir)
    if not folder.is_dir():
        raise PncagError(f"{folder}: not a run folder (does not exist or is not a folder)")
    summary_path = folder / SUMMARY_FILE
    trajectory_path = folder / TRAJECTORY_FILE
    for p in (summary_path, trajectory_path):
        if not p.is_file():
            raise PncagError(f"{folder}: no {p.name} in the run folder")
    summary = _read_summary(summary_path)
    columns = _read_trajectory(trajectory_path)
    return RunData(summary=summary, columns=columns, path=folder)


def _read_summary(path: Path) -> dict:
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise PncagError(f"{path}: cannot read: {exc}") from None
    try:
        summary = json.loads(text)
    except json.JSONDecodeError as exc:
        raise PncagError(f"{path}: not valid JSON (line {exc.lineno}, column {exc.colno}: {exc.msg})") from None
    if not isinstance(summary, dict):
        raise PncagError(f"{path}: expected a JSON object, got {type(summary).__name__}")
    return summary


def _read_trajectory(path: Path) -> dict[str, np.ndarray]:
    try:
        with open(path, encoding="utf-8") as fh:
            header = fh.readline().strip()
            if not header:
                raise PncagError(f"{path}: empty file (no header of column names)")
            names = [h.strip() for h in header.split(",")]
            if any(not n for n in names) or len(set(names)) != len(names):
                raise PncagError(f"{path}: header has empty or repeated column names")
            try:
                data = np.loadtxt(fh, delimiter=",", dtype=float, ndmin=2)
            except ValueError as exc:
                msg = str(exc).splitlines()[0] if str(exc) else "unparsable value"
                raise PncagError(f"{path}: not a numeric CSV table: {msg}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise PncagError(f"{path}: cannot read: {exc}") from None
    if data.shape[0] == 0:
        raise PncagError(f"{path}: no data rows")
    if data.shape[1] != len(names):
        raise PncagError(f"{path}: {data.shape[1]} values per row but {len(names)} column names in the header")
    return {n: data[:, k].copy() for k, n in enumerate(names)}


# ---------------------------------------------------------------------- validation
def _count_intruders(columns) -> int:
    found = set()
    for name in columns:
        m = _INTRUDER_COLUMN.match(name)
        if m:
            found.add(int(m.group(1)))
    n = 0
    while n in found:
        n += 1
    return n


def _validate(summary, columns, where: str) -> None:
    if not isinstance(summary, dict):
        raise PncagError(f"{where}: summary must be a dict, got {type(summary).__name__}")
    missing = [k for k in REQUIRED_SUMMARY_KEYS if k not in summary]
    if missing:
        raise PncagError(f"{where}: summary lacks {', '.join(missing)}")
    if summary["law"] not in ("2d", "3d"):
        raise PncagError(f"{where}: summary law must be '2d' or '3d', got {summary['law']!r}")
    for key in ("safety_radius_m", "origin_lat_deg", "origin_lon_deg") + (
        ("safety_half_height_m",) if summary["law"] == "3d" else ()
    ):
        v = summary.get(key)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise PncagError(f"{where}: summary {key} must be a finite number, got {v!r}")
    for key in ("safety_radius_m",) + (("safety_half_height_m",) if summary["law"] == "3d" else ()):
        if summary[key] <= 0:
            raise PncagError(f"{where}: summary {key} must be positive, got {summary[key]!r}")
    missing = [c for c in REQUIRED_COLUMNS if c not in columns]
    if missing:
        raise PncagError(f"{where}: trajectory lacks the required column(s) {', '.join(missing)}")
    n = len(columns["t_s"])
    for name, values in columns.items():
        if not isinstance(values, np.ndarray) or values.ndim != 1:
            raise PncagError(f"{where}: column {name} must be a 1-D array")
        if len(values) != n:
            raise PncagError(f"{where}: column {name} has {len(values)} samples, t_s has {n}")
    if n == 0:
        raise PncagError(f"{where}: trajectory has no samples")
    for name in REQUIRED_COLUMNS:
        if not np.all(np.isfinite(columns[name])):
            raise PncagError(f"{where}: column {name} holds NaN or infinite values")
    if n > 1 and np.any(np.diff(columns["t_s"]) <= 0.0):
        raise PncagError(f"{where}: t_s is not strictly increasing")
    n_int = _count_intruders(columns)
    for i in range(n_int):
        lacking = [f"int{i}_{a}_m" for a in "xyz" if f"int{i}_{a}_m" not in columns]
        if lacking:
            raise PncagError(f"{where}: trajectory lacks {', '.join(lacking)}")
    stray = sorted(name for name in columns if (m := _INTRUDER_COLUMN.match(name)) and int(m.group(1)) >= n_int)
    if stray:
        raise PncagError(f"{where}: intruder columns {', '.join(stray)} without the intruders before them")
