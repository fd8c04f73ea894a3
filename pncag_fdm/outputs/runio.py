"""A finished run, read back from its folder or taken from memory, for plots and exports.

A run folder (written by ``pncag run ... --out DIR``) holds ``summary.json``
(:func:`pncag_fdm.evaluation.metrics.summarize`) and ``trajectory.csv``
(:meth:`pncag_fdm.sim.loop.SimulationResult.to_csv`: a header of column names,
one row per integration step). :func:`load_run` reads both into a :class:`RunData`;
:meth:`RunData.from_result` builds the same object from an in-memory result without
touching the disk. Plotting (:mod:`pncag_fdm.outputs.plotting`) and exports
(:mod:`pncag_fdm.outputs.export`) consume :class:`RunData` only; neither runs a simulation.

Every problem with a folder is a :class:`~pncag_fdm.core.errors.PncagError` whose one-line
message names the folder (or file) and what is missing or invalid.

Columns the consumers need (:data:`REQUIRED_COLUMNS`) must be present; every other
column (the command's ENU vector, velocities, a JSBSim run's attitude, achieved
accelerations, surfaces, saturation flags) is optional and looked up with
:meth:`RunData.get`. The true states (``own_*`` and ``int{i}_*`` positions and, when
present, velocities; not the ``int{i}_est_*`` track estimates, which are NaN where the
law had no track) must be finite and within :data:`MAX_ABS_POSITION_M` and
:data:`MAX_ABS_SPEED_MPS`, ``t_s`` within :data:`MAX_ABS_TIME_S`, and the law's discrete
state (:data:`DISCRETE_COLUMNS`) whole numbers; the summary's fields that plots and exports read must have
the type and range :func:`pncag_fdm.evaluation.metrics.summarize` gives them.

:func:`write_folder` fills an output folder through a temporary folder next to it, so
that a failure leaves nothing half written; plots and exports write through it.
"""

from __future__ import annotations

import errno
import json
import math
import os
import re
import secrets
import shutil
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..core.errors import PncagError
from ..evaluation.metrics import normalized_separation
from ..scenarios.schema import MAX_MAGNITUDE

SUMMARY_FILE = "summary.json"
TRAJECTORY_FILE = "trajectory.csv"
#: the files of a comparison folder (:func:`pncag_fdm.studies.compare.write_comparison`)
COMPARISON_FILE = "comparison.json"
REPORT_FILE = "report.md"

#: Columns every run must have (SI units, ENU frame).
REQUIRED_COLUMNS = ("t_s", "own_x_m", "own_y_m", "own_z_m", "mode")
#: Summary keys every run must have.
REQUIRED_SUMMARY_KEYS = ("scenario", "model", "law", "safety_radius_m", "origin_lat_deg", "origin_lon_deg")

#: Largest magnitude of a position coordinate accepted, m (the scenario format's limit).
MAX_ABS_POSITION_M = MAX_MAGNITUDE
#: Largest magnitude of a velocity component accepted, m/s.
MAX_ABS_SPEED_MPS = 1e6
#: Largest magnitude of a sample time accepted, s.
MAX_ABS_TIME_S = 1e9
#: Columns of the law's discrete state (``mode`` required, the others optional): whole numbers.
DISCRETE_COLUMNS = ("mode", "threat", "plane", "side")
#: Largest magnitude of a discrete state value accepted.
MAX_ABS_CODE = 1e6

_INTRUDER_COLUMN = re.compile(r"^int(\d+)_([xyz])_m$")
_COLUMN_NAME = re.compile(r"^\S+$")  # and printable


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
        (the definition of :mod:`pncag_fdm.evaluation.metrics`); at least 1 exactly when the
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
        The contents of ``summary.json`` (see :func:`pncag_fdm.evaluation.metrics.summarize`).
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
        _validate(self.summary, self.columns, self.where, self.path)

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_result(cls, result, summary: dict) -> RunData:
        """Build from an in-memory :class:`~pncag_fdm.sim.loop.SimulationResult` and its summary.

        Parameters
        ----------
        result:
            The simulation result; its ``columns`` are copied as float arrays.
        summary:
            ``pncag_fdm.evaluation.metrics.summarize(result)`` (or the same dict read from disk).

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
        """Separation from intruder ``i``, as :mod:`pncag_fdm.evaluation.metrics` defines it."""
        c = self.columns
        dx = c[f"int{i}_x_m"] - c["own_x_m"]
        dy = c[f"int{i}_y_m"] - c["own_y_m"]
        dz = c[f"int{i}_z_m"] - c["own_z_m"]
        dh = np.hypot(dx, dy)
        norm = normalized_separation(dh, dz, self.law, self.safety_radius_m, self.safety_half_height_m)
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
            body = fh.read()
    except (OSError, UnicodeDecodeError) as exc:
        raise PncagError(f"{path}: cannot read: {exc}") from None
    if not header:
        raise PncagError(f"{path}: empty file (no header of column names)")
    names = [h.strip() for h in header.split(",")]
    bad = [n for n in names if not (_COLUMN_NAME.match(n) and n.isprintable())]
    if bad:
        raise PncagError(f"{path}: line 1: expected a header of comma-separated column names, got {bad[0]!r}")
    if len(set(names)) != len(names):
        raise PncagError(f"{path}: line 1: header has repeated column names")
    lines = body.splitlines()
    if not any(ln.strip() for ln in lines):
        raise PncagError(f"{path}: no data rows after the header")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # numpy's warnings; a problem is reported below as one line
            data = np.loadtxt(lines, delimiter=",", dtype=float, ndmin=2)
    except ValueError:
        raise PncagError(_bad_row(path, names, lines)) from None
    if data.shape[0] == 0:
        raise PncagError(f"{path}: no data rows after the header")
    if data.shape[1] != len(names):
        raise PncagError(_bad_row(path, names, lines))
    return {n: data[:, k].copy() for k, n in enumerate(names)}


def _bad_row(path: Path, names: list[str], lines: list[str]) -> str:
    """One-line message naming the first data line of ``lines`` that is not a row of numbers of ``names``."""
    for k, line in enumerate(lines):
        if not line.strip():
            continue
        fields = line.split(",")
        where = f"{path}: line {k + 2}"  # line 1 is the header
        if len(fields) != len(names):
            return (
                f"{where}: not a numeric CSV table: {len(fields)} values, "
                f"expected {len(names)}, one for each of the column names in the header"
            )
        for name, field in zip(names, fields, strict=True):
            try:
                float(field)
            except ValueError:
                return f"{where}: not a numeric CSV table: column {name}: expected a number, got {field.strip()!r}"
    return f"{path}: not a numeric CSV table"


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


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _validate(summary, columns, where: str, path: Path | None = None) -> None:
    """Check what plots and exports read; raise a one-line :class:`PncagError` naming the file and key."""
    if not isinstance(summary, dict):
        raise PncagError(f"{where}: summary must be a dict, got {type(summary).__name__}")
    _validate_summary(summary, f"{path / SUMMARY_FILE}" if path is not None else f"{where} summary")
    _validate_columns(columns, f"{path / TRAJECTORY_FILE}" if path is not None else where)


def _validate_summary(summary: dict, src: str) -> None:
    def fail(key: str, expected: str) -> PncagError:
        return PncagError(f"{src}: key {key!r}: expected {expected}, got {summary[key]!r}")

    missing = [k for k in REQUIRED_SUMMARY_KEYS if k not in summary]
    if missing:
        raise PncagError(f"{src}: lacks {', '.join(missing)}")
    for key in ("scenario", "model"):
        if not isinstance(summary[key], str) or not summary[key]:
            raise fail(key, "a non-empty string")
    if summary["law"] not in ("2d", "3d"):
        raise fail("law", "'2d' or '3d'")
    positive = ("safety_radius_m",) + (("safety_half_height_m",) if summary["law"] == "3d" else ())
    if summary["law"] == "3d" and "safety_half_height_m" not in summary:
        raise PncagError(f"{src}: lacks safety_half_height_m (needed by the 3d law)")
    for key in positive:
        v = summary[key]
        if not (_is_number(v) and math.isfinite(v) and v > 0):
            raise fail(key, "a finite positive number (m)")
    ranges = {"origin_lat_deg": (-90.0, 90.0, "a latitude"), "origin_lon_deg": (-180.0, 360.0, "a longitude")}
    for key, (lo, hi, what) in ranges.items():
        v = summary[key]
        if not (_is_number(v) and math.isfinite(v) and lo <= v <= hi):
            raise fail(key, f"{what} in [{lo:g}, {hi:g}] degrees")
    for key in ("start_m", "goal_m"):
        v = summary.get(key)
        if v is None:
            continue
        ok = isinstance(v, list) and len(v) == 3 and all(_is_number(x) and math.isfinite(x) for x in v)
        if not (ok and all(abs(x) <= MAX_ABS_POSITION_M for x in v)):
            raise fail(key, f"an array of 3 finite numbers [east, north, up] (m, |x| <= {MAX_ABS_POSITION_M:g})")
    v = summary.get("min_normalized_separation")
    if v is not None and not (_is_number(v) and math.isfinite(v) and v >= 0):
        raise fail("min_normalized_separation", "a finite non-negative number or null")
    per = summary.get("intruders")
    if per is not None:
        if not isinstance(per, list):
            raise fail("intruders", "an array of objects, one per intruder")
        for i, entry in enumerate(per):
            if not isinstance(entry, dict):
                raise PncagError(f"{src}: key 'intruders[{i}]': expected an object, got {entry!r}")
            name = entry.get("name")
            if name is not None and not isinstance(name, str):
                raise PncagError(f"{src}: key 'intruders[{i}].name': expected a string, got {name!r}")


def _true_state_columns(columns, n_int: int):
    """``(name, bound, unit)`` of the true-state columns present: positions, and velocities when present."""
    for prefix in ["own"] + [f"int{i}" for i in range(n_int)]:
        for a in "xyz":
            yield f"{prefix}_{a}_m", MAX_ABS_POSITION_M, "m"
        for a in "xyz":
            name = f"{prefix}_v{a}_mps"
            if name in columns:
                yield name, MAX_ABS_SPEED_MPS, "m/s"


def _validate_columns(columns, src: str) -> None:
    missing = [c for c in REQUIRED_COLUMNS if c not in columns]
    if missing:
        raise PncagError(f"{src}: trajectory lacks the required column(s) {', '.join(missing)}")
    n = len(columns["t_s"])
    for name, values in columns.items():
        if not isinstance(values, np.ndarray) or values.ndim != 1:
            raise PncagError(f"{src}: column {name} must be a 1-D array")
        if len(values) != n:
            raise PncagError(f"{src}: column {name} has {len(values)} samples, t_s has {n}")
    if n == 0:
        raise PncagError(f"{src}: trajectory has no samples")
    n_int = _count_intruders(columns)
    for i in range(n_int):
        lacking = [f"int{i}_{a}_m" for a in "xyz" if f"int{i}_{a}_m" not in columns]
        if lacking:
            raise PncagError(f"{src}: trajectory lacks {', '.join(lacking)}")
    stray = sorted(name for name in columns if (m := _INTRUDER_COLUMN.match(name)) and int(m.group(1)) >= n_int)
    if stray:
        raise PncagError(f"{src}: intruder columns {', '.join(stray)} without the intruders before them")
    checks = [("t_s", MAX_ABS_TIME_S, "s")]
    checks += [(name, MAX_ABS_CODE, "") for name in DISCRETE_COLUMNS if name in columns]
    checks += list(_true_state_columns(columns, n_int))
    for name, bound, unit in checks:
        values = columns[name]
        finite = np.isfinite(values)
        if not np.all(finite):
            k = int(np.argmin(finite))
            raise PncagError(f"{src}: column {name}: expected finite values, got {float(values[k])!r} at sample {k}")
        if bound is not None and np.any(np.abs(values) > bound):
            k = int(np.argmax(np.abs(values) > bound))
            within = f"+-{bound:g} {unit}".rstrip()
            raise PncagError(
                f"{src}: column {name}: expected values within {within}, got {float(values[k])!r} at sample {k}"
            )
    for name in DISCRETE_COLUMNS:
        values = columns.get(name)
        if values is not None and np.any(values != np.round(values)):
            k = int(np.argmax(values != np.round(values)))
            raise PncagError(f"{src}: column {name}: expected whole numbers, got {float(values[k])!r} at sample {k}")
    if n > 1 and np.any(np.diff(columns["t_s"]) <= 0.0):
        raise PncagError(f"{src}: t_s is not strictly increasing")


# ---------------------------------------------------------------------- writing
def write_run_files(folder: str | Path, result, summary: dict, *, trajectory: bool = True) -> None:
    """Write a run folder's files into ``folder`` (which must exist): the summary and the trajectory.

    The one writer of run folders: ``pncag run --out``, the comparisons and the paper command
    all write through it, and :func:`load_run` reads what it writes.
    """
    import json

    folder = Path(folder)
    (folder / SUMMARY_FILE).write_text(json.dumps(summary, indent=2) + "\n")
    if trajectory:
        result.to_csv(folder / TRAJECTORY_FILE)


def write_json(path: str | Path, data) -> None:
    """Write ``data`` as indented JSON with a final newline."""
    import json

    Path(path).write_text(json.dumps(data, indent=2) + "\n")


def write_folder(out: str | Path, write: Callable[[Path], None], *, what: str = "the output path") -> None:
    """Have ``write(folder)`` fill a new temporary folder next to ``out``, then move its entries into ``out``.

    Nothing is left behind if ``write`` raises. ``out`` is created if needed; if it
    exists, its entries of the same names as those written are replaced and the others
    kept.

    Parameters
    ----------
    out:
        The output folder.
    write:
        Called with the temporary folder (empty, already created).
    what:
        How messages call ``out`` (for instance a command-line option, ``--out``).

    Raises
    ------
    PncagError
        ``out`` exists and is not a folder, or a folder or file cannot be created or
        moved; whatever ``write`` raises is passed on.
    """
    out = Path(out).resolve()
    parent = out.parent
    if out.exists() and not out.is_dir():
        raise PncagError(f"{out}: {what} exists and is not a folder")
    try:
        parent.mkdir(parents=True, exist_ok=True)
        tmp = _new_folder(parent, f".{out.name}.")
    except OSError as exc:
        raise PncagError(f"{out}: cannot create the output folder: {exc.strerror}") from None
    try:
        write(tmp)
        if not out.exists():
            os.replace(tmp, out)
        else:
            for entry in tmp.iterdir():
                target = out / entry.name
                if target.is_dir() and not target.is_symlink():
                    shutil.rmtree(target)
                os.replace(entry, target)
    except OSError as exc:
        raise PncagError(f"{out}: cannot write the output: {exc.strerror}") from None
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)


def _new_folder(parent: Path, prefix: str) -> Path:
    """A new empty folder ``parent/prefix<random>``, with the ordinary permissions of the process's umask."""
    for _ in range(100):
        path = parent / f"{prefix}{secrets.token_hex(4)}"
        try:
            path.mkdir(mode=0o777)
        except FileExistsError:
            continue
        return path
    raise FileExistsError(errno.EEXIST, "no free temporary name", str(parent))
