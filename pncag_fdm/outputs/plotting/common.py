"""What every figure shares: its size, the decimation of long series, the helpers, saving."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..runio import RunData, write_folder

DPI = 100
FIG_SIZE_IN = (12.0, 8.0)
#: Size of every figure, pixels (width, height).
FIG_SIZE_PX = (int(FIG_SIZE_IN[0] * DPI), int(FIG_SIZE_IN[1] * DPI))
#: Longest time series drawn (about; see the module docstring).
MAX_POINTS = 5000

RUN_FIGURES = ("top_view", "altitude", "separation", "acceleration", "mode_timeline")
COMPARISON_FIGURES = (
    "comparison_top_view",
    "comparison_altitude",
    "comparison_normalized_separation",
    "comparison_acceleration",
)

#: Column triples holding an achieved (measured) ENU acceleration, m/s^2, in order of preference.
ACHIEVED_ACCEL_COLUMNS = (
    ("accel_x_mps2", "accel_y_mps2", "accel_z_mps2"),  # JSBSim runs (pncag_fdm.fdm.aircraft.SAMPLE_COLUMNS)
)
COMMAND_ACCEL_COLUMNS = ("a_cmd_x_mps2", "a_cmd_y_mps2", "a_cmd_z_mps2")

KM = 1e-3
AXES = ("x", "y", "z")
AXIS_LABEL = {"x": "east", "y": "north", "z": "up"}


def new_figure(title: str, nrows: int = 1, ncols: int = 1, **kw):
    fig = Figure(figsize=FIG_SIZE_IN, dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=False, **kw)
    fig.suptitle(title)
    return fig, axes


def keep_indices(n: int, series=(), steps=(), max_points: int = MAX_POINTS) -> np.ndarray:
    """Indices of the samples to draw: all when ``n <= max_points``, else a min/max decimation.

    Parameters
    ----------
    n:
        Number of samples.
    series:
        Continuous series (arrays of length ``n``) whose minimum and maximum in each
        bucket are kept.
    steps:
        Discrete series (modes, flags) whose every change is kept (the sample before
        and the sample at the change).
    max_points:
        Budget for the continuous series.

    Returns
    -------
    numpy.ndarray
        Sorted unique indices, including 0 and ``n - 1``.
    """
    if n <= max_points:
        return np.arange(n)
    series = [np.asarray(s, dtype=float) for s in series]
    n_buckets = max(1, max_points // max(1, 2 * len(series)))
    width = -(-n // n_buckets)  # ceil: every bucket but the last is full
    offsets = np.arange(n_buckets) * width
    offsets = offsets[offsets < n]
    parts = [np.array([0, n - 1]), offsets]
    pad = len(offsets) * width - n
    for s in series:
        grid = np.r_[s, np.full(pad, np.nan)].reshape(len(offsets), width)
        nan = np.isnan(grid)
        lo = np.where(nan, np.inf, grid).argmin(axis=1)
        hi = np.where(nan, -np.inf, grid).argmax(axis=1)
        parts += [offsets + lo, offsets + hi]
    for s in steps:
        ch = np.flatnonzero(np.diff(np.asarray(s)) != 0)
        parts += [ch, ch + 1]
    return np.unique(np.clip(np.concatenate(parts), 0, n - 1))


def _avoidance_spans(t: np.ndarray, mode: np.ndarray) -> list[tuple[float, float]]:
    """Time intervals in avoidance mode (a sample's mode holds over the step ending at it)."""
    on = np.r_[False, np.asarray(mode) == 1, False].astype(np.int8)
    d = np.diff(on)
    starts = np.flatnonzero(d == 1)
    ends = np.flatnonzero(d == -1) - 1
    return [(float(t[max(a - 1, 0)]), float(t[b])) for a, b in zip(starts, ends, strict=True)]


def shade_avoidance(ax, run: RunData, label: bool = True) -> None:
    for s, (a, b) in enumerate(_avoidance_spans(run.t, run.columns["mode"])):
        ax.axvspan(a, b, color="tab:red", alpha=0.08, lw=0, label="avoidance" if (label and s == 0) else None)


def cpa_index(run: RunData, i: int) -> int:
    return int(np.argmin(run.separation(i).range_m))


def achieved_columns(run: RunData):
    for names in ACHIEVED_ACCEL_COLUMNS:
        if run.has(*names):
            return [run.columns[n] for n in names]
    return None


def run_title(run: RunData, what: str) -> str:
    return f"{run.scenario} ({run.model}, {run.law} law): {what}"


def save_figures(figures: dict[str, Figure], out_dir) -> list[Path]:
    """Save ``figures`` as ``<name>.png`` in ``out_dir``, all or none (through a temporary folder)."""
    out = Path(out_dir)

    def write(folder: Path) -> None:
        for name, fig in figures.items():
            fig.savefig(folder / f"{name}.png", dpi=DPI, format="png")

    write_folder(out, write)
    return [out / f"{name}.png" for name in figures]
