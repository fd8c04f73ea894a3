"""Figures of finished runs (PNG, matplotlib's Agg renderer, no display needed).

This is the only module of the package that imports matplotlib, and it uses the
object-oriented API only (``matplotlib.figure.Figure`` with a ``FigureCanvasAgg``):
it never touches pyplot's global figure manager or the process-wide backend.
Plotting consumes :class:`~pncag_fdm.outputs.runio.RunData` and never runs a simulation.

Every figure is :data:`FIG_SIZE_PX` = 1200 x 800 pixels (12 x 8 in at
:data:`DPI` = 100). Time series longer than :data:`MAX_POINTS` samples are drawn
from a min/max decimation: in each of a few thousand buckets the samples holding
the minimum and the maximum of every series of the figure are kept (with the first
and last samples, and every change of a discrete signal), so the extremes a reader
looks for (the minimum separation, the peak acceleration) are drawn exactly.

Figures of one run (:func:`plot_run`, file names in :data:`RUN_FIGURES`)
    ``top_view.png``
        Ground track (east, north, km) of the ownship, with its avoidance segments
        highlighted, the intruders' tracks, the safety circle of radius ``R_p`` about
        each intruder at the ownship's closest approach to it, start and goal.
    ``altitude.png``
        Altitude of the ownship and the intruders vs time, with the intruders' safety
        band ``z +- R_h`` (3D law), the goal altitude and the avoidance intervals.
    ``separation.png``
        Range, horizontal range (and vertical separation, 3D) vs time, with ``R_p``
        (and ``R_h``), log scale from 1 m; below, the normalized separation with the
        1.0 line and its minimum marked, log scale.
    ``acceleration.png``
        Commanded ``a_h``, ``a_v``; the commanded ENU vector and, when the run has
        those columns (JSBSim), the achieved acceleration, per axis.
    ``mode_timeline.png``
        Mode, avoidance plane, threat index and side vs time.

Figures comparing runs of one scenario (:func:`plot_comparison`, :data:`COMPARISON_FIGURES`)
    ``comparison_top_view.png``, ``comparison_altitude.png``,
    ``comparison_normalized_separation.png`` (the minimum over the intruders) and
    ``comparison_acceleration.png`` (commanded solid, achieved dashed, per axis).

Every plotted series carries a ``gid`` naming it (for instance ``normalized:int0``,
``own_track``, ``a_cmd:x``), so a test or a caller can read back exactly what was
drawn from the figures returned by :func:`make_run_figures` and
:func:`make_comparison_figures`.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Circle

from ..core.errors import PncagError
from .runio import RunData, write_folder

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

_KM = 1e-3
_AXES = ("x", "y", "z")
_AXIS_LABEL = {"x": "east", "y": "north", "z": "up"}


# ---------------------------------------------------------------------- helpers
def _new_figure(title: str, nrows: int = 1, ncols: int = 1, **kw):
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


def _shade_avoidance(ax, run: RunData, label: bool = True) -> None:
    for s, (a, b) in enumerate(_avoidance_spans(run.t, run.columns["mode"])):
        ax.axvspan(a, b, color="tab:red", alpha=0.08, lw=0, label="avoidance" if (label and s == 0) else None)


def _cpa_index(run: RunData, i: int) -> int:
    return int(np.argmin(run.separation(i).range_m))


def _achieved(run: RunData):
    for names in ACHIEVED_ACCEL_COLUMNS:
        if run.has(*names):
            return [run.columns[n] for n in names]
    return None


def _title(run: RunData, what: str) -> str:
    return f"{run.scenario} ({run.model}, {run.law} law): {what}"


def _save(figures: dict[str, Figure], out_dir) -> list[Path]:
    """Save ``figures`` as ``<name>.png`` in ``out_dir``, all or none (through a temporary folder)."""
    out = Path(out_dir)

    def write(folder: Path) -> None:
        for name, fig in figures.items():
            fig.savefig(folder / f"{name}.png", dpi=DPI, format="png")

    write_folder(out, write)
    return [out / f"{name}.png" for name in figures]


# ---------------------------------------------------------------------- one run
def _fig_top_view(run: RunData) -> Figure:
    fig, axes = _new_figure(_title(run, "top view"))
    ax = axes[0, 0]
    c = run.columns
    own = run.own_position()
    idx = keep_indices(len(run.t), series=(own[:, 0], own[:, 1]), steps=(c["mode"],))
    ax.plot(own[idx, 0] * _KM, own[idx, 1] * _KM, color="tab:blue", lw=1.5, label="ownship", gid="own_track")
    avoid = np.where(c["mode"][idx] == 1, 1.0, np.nan)
    if np.any(avoid == 1.0):
        ax.plot(
            own[idx, 0] * _KM * avoid,
            own[idx, 1] * _KM * avoid,
            color="tab:red",
            lw=3.0,
            alpha=0.7,
            label="ownship in avoidance",
            gid="own_avoidance",
        )
    for i in range(run.n_intruders):
        p = run.intruder_position(i)
        name = run.intruder_name(i)
        ax.plot(
            p[idx, 0] * _KM,
            p[idx, 1] * _KM,
            ls="--",
            color=f"C{(i + 3) % 10}",
            lw=1.2,
            label=f"{name}",
            gid=f"int{i}_track",
        )
        k = _cpa_index(run, i)
        circle = Circle(
            (p[k, 0] * _KM, p[k, 1] * _KM),
            run.safety_radius_m * _KM,
            fill=False,
            color=f"C{(i + 3) % 10}",
            lw=1.2,
            gid=f"int{i}_safety_circle",
            label=f"R_p = {run.safety_radius_m:g} m about {name} at closest approach, t = {run.t[k]:.1f} s",
        )
        ax.add_patch(circle)
        ax.plot([p[k, 0] * _KM], [p[k, 1] * _KM], marker="x", color=f"C{(i + 3) % 10}", ls="none")
        ax.plot(
            [own[k, 0] * _KM],
            [own[k, 1] * _KM],
            marker="o",
            mfc="none",
            color="tab:blue",
            ls="none",
            gid=f"own_at_cpa_int{i}",
        )
    start = run.summary.get("start_m") or own[0].tolist()
    ax.plot([start[0] * _KM], [start[1] * _KM], marker="^", ms=9, color="k", ls="none", label="start", gid="start")
    goal = run.summary.get("goal_m")
    if goal is not None:
        ax.plot(
            [goal[0] * _KM], [goal[1] * _KM], marker="*", ms=13, color="tab:green", ls="none", label="goal", gid="goal"
        )
    ax.set_xlabel("east x [km]")
    ax.set_ylabel("north y [km]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return fig


def _fig_altitude(run: RunData) -> Figure:
    fig, axes = _new_figure(_title(run, "altitude profile"))
    ax = axes[0, 0]
    t = run.t
    own_z = run.columns["own_z_m"]
    idx = keep_indices(len(t), series=(own_z, *[run.columns[f"int{i}_z_m"] for i in range(run.n_intruders)]))
    _shade_avoidance(ax, run)
    ax.plot(t[idx], own_z[idx], color="tab:blue", lw=1.5, label="ownship", gid="own_z")
    r_h = run.safety_half_height_m
    for i in range(run.n_intruders):
        z = run.columns[f"int{i}_z_m"]
        color = f"C{(i + 3) % 10}"
        ax.plot(t[idx], z[idx], ls="--", color=color, lw=1.2, label=run.intruder_name(i), gid=f"int{i}_z")
        if run.law == "3d" and r_h is not None:
            ax.fill_between(
                t[idx],
                z[idx] - r_h,
                z[idx] + r_h,
                color=color,
                alpha=0.12,
                label=f"{run.intruder_name(i)} +- R_h = {r_h:g} m",
            )
    goal = run.summary.get("goal_m")
    if goal is not None:
        ax.axhline(goal[2], color="tab:green", ls=":", lw=1.0, label="goal altitude")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("altitude z [m]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return fig


def _fig_separation(run: RunData) -> Figure:
    fig, axes = _new_figure(_title(run, "separation"), 2, 1, sharex=True)
    top, bottom = axes[0, 0], axes[1, 0]
    t = run.t
    seps = [run.separation(i) for i in range(run.n_intruders)]
    series = [s for sep in seps for s in (sep.range_m, sep.horizontal_m, sep.normalized)]
    idx = keep_indices(len(t), series=series)
    for ax in (top, bottom):
        _shade_avoidance(ax, run, label=ax is bottom)
    for i, sep in enumerate(seps):
        name = run.intruder_name(i)
        color = f"C{(i + 3) % 10}"
        top.plot(t[idx], sep.range_m[idx], color=color, lw=1.4, label=f"range to {name}", gid=f"range:int{i}")
        top.plot(
            t[idx],
            sep.horizontal_m[idx],
            color=color,
            lw=1.0,
            ls="--",
            label=f"horizontal range to {name}",
            gid=f"horizontal:int{i}",
        )
        if run.law == "3d":
            top.plot(
                t[idx],
                np.abs(sep.vertical_m[idx]),
                color=color,
                lw=1.0,
                ls=":",
                label=f"vertical separation from {name}",
                gid=f"vertical:int{i}",
            )
        bottom.plot(t[idx], sep.normalized[idx], color=color, lw=1.4, label=f"{name}", gid=f"normalized:int{i}")
        k = int(np.argmin(sep.normalized))
        bottom.plot(
            [t[k]],
            [sep.normalized[k]],
            marker="o",
            color=color,
            ls="none",
            label=f"minimum {sep.normalized[k]:.4f} at t = {t[k]:.1f} s",
            gid=f"normalized_min:int{i}",
        )
    top.axhline(run.safety_radius_m, color="k", ls="-.", lw=1.0, label=f"R_p = {run.safety_radius_m:g} m")
    if run.law == "3d" and run.safety_half_height_m is not None:
        top.axhline(
            run.safety_half_height_m, color="grey", ls="-.", lw=1.0, label=f"R_h = {run.safety_half_height_m:g} m"
        )
    bottom.axhline(1.0, color="k", ls="-.", lw=1.0, label="1.0 (edge of the safety region)", gid="unit_line")
    top.set_ylabel("separation [m]")
    top.set_yscale("log", nonpositive="clip")
    top.set_ylim(bottom=1.0)
    bottom.set_yscale("log", nonpositive="clip")
    lowest = min((float(np.min(sep.normalized)) for sep in seps), default=1.0)
    bottom.set_ylim(bottom=min(0.5, 0.8 * lowest) if lowest > 0 else 1e-3)
    definition = "max(d_h / R_p, |d_z| / R_h)" if run.law == "3d" else "d_h / R_p"
    bottom.set_ylabel(f"normalized separation {definition} [-]")
    bottom.set_xlabel("time t [s]")
    for ax in (top, bottom):
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    return fig


def _fig_acceleration(run: RunData) -> Figure:
    fig, axes = _new_figure(_title(run, "accelerations"), 2, 2, sharex=True)
    t = run.t
    c = run.columns
    achieved = _achieved(run)
    cmd = [c[n] for n in COMMAND_ACCEL_COLUMNS] if run.has(*COMMAND_ACCEL_COLUMNS) else None
    series = [c[n] for n in ("a_h_cmd_mps2", "a_v_cmd_mps2") if n in c]
    series += (cmd or []) + (achieved or [])
    idx = keep_indices(len(t), series=series)
    ax = axes[0, 0]
    _shade_avoidance(ax, run)
    for name, label in (
        ("a_h_cmd_mps2", "a_h commanded (horizontal normal, + left)"),
        ("a_v_cmd_mps2", "a_v commanded (vertical normal, + up)"),
    ):
        if name in c:
            ax.plot(t[idx], c[name][idx], lw=1.2, label=label, gid=name)
    ax.set_ylabel("command [m/s^2]")
    ax.set_title("PNCAG command components")
    for ax, k in zip((axes[0, 1], axes[1, 0], axes[1, 1]), range(3), strict=True):
        axis = _AXES[k]
        _shade_avoidance(ax, run, label=False)
        if cmd is not None:
            ax.plot(t[idx], cmd[k][idx], lw=1.2, color="tab:blue", label="commanded", gid=f"a_cmd:{axis}")
        if achieved is not None:
            ax.plot(
                t[idx],
                achieved[k][idx],
                lw=1.0,
                ls="--",
                color="tab:orange",
                label="achieved",
                gid=f"a_achieved:{axis}",
            )
        if cmd is None and achieved is None:
            ax.text(
                0.5, 0.5, "no ENU acceleration columns in this run", ha="center", va="center", transform=ax.transAxes
            )
        ax.set_ylabel(f"{_AXIS_LABEL[axis]} acceleration [m/s^2]")
        ax.set_title(f"{_AXIS_LABEL[axis]} component" + ("" if achieved is not None else " (commanded only)"))
    for ax in axes[1, :]:
        ax.set_xlabel("time t [s]")
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="best", fontsize=8)
    return fig


def _fig_mode_timeline(run: RunData) -> Figure:
    rows = [
        ("mode", "mode", {0: "navigation", 1: "avoidance"}),
        ("plane", "plane", {0: "none", 1: "horizontal", 2: "vertical"}),
        ("threat", "threat", {-1: "none"}),
        ("side", "side", {-1: "right", 0: "none", 1: "left"}),
    ]
    rows = [r for r in rows if r[0] in run.columns]
    fig, axes = _new_figure(_title(run, "mode timeline"), len(rows), 1, sharex=True)
    t = run.t
    idx = keep_indices(len(t), steps=[run.columns[r[0]] for r in rows])
    for ax, (name, label, ticks) in zip(axes[:, 0], rows, strict=True):
        y = run.columns[name]
        ax.plot(t[idx], y[idx], drawstyle="steps-pre", lw=1.5, gid=f"timeline:{name}", label=label)
        values = sorted(set(ticks) | set(np.unique(y).astype(int).tolist()))
        names = dict(ticks)
        if name == "threat":
            names.update({v: run.intruder_name(v) for v in values if v >= 0})
        ax.set_yticks(values, [f"{names.get(v, v)}" for v in values])
        ax.set_ylim(min(values) - 0.5, max(values) + 0.5)
        ax.set_ylabel(f"{label} [-]")
        ax.grid(True, alpha=0.3)
    axes[-1, 0].set_xlabel("time t [s]")
    return fig


_RUN_BUILDERS = {
    "top_view": _fig_top_view,
    "altitude": _fig_altitude,
    "separation": _fig_separation,
    "acceleration": _fig_acceleration,
    "mode_timeline": _fig_mode_timeline,
}


def make_run_figures(run: RunData) -> dict[str, Figure]:
    """Build (without saving) the figures of one run, keyed by the names of :data:`RUN_FIGURES`.

    Parameters
    ----------
    run:
        The run to draw.

    Returns
    -------
    dict of str to matplotlib.figure.Figure
        Figures of :data:`FIG_SIZE_PX` pixels; plotted series carry ``gid`` names.
    """
    return {name: _RUN_BUILDERS[name](run) for name in RUN_FIGURES}


def plot_run(run: RunData, out_dir) -> list[Path]:
    """Draw the figures of one run (see the module docstring) as PNG files in ``out_dir``.

    Parameters
    ----------
    run:
        The run to draw.
    out_dir:
        Output folder, created if needed; files ``<name>.png`` for ``name`` in :data:`RUN_FIGURES`,
        written to a temporary folder next to it and moved into it only when all are drawn.

    Returns
    -------
    list of pathlib.Path
        The files written, in the order of :data:`RUN_FIGURES`.

    Raises
    ------
    PncagError
        The folder or a file cannot be written.
    """
    return _save(make_run_figures(run), out_dir)


# ---------------------------------------------------------------------- several runs
def _check_runs(runs: dict[str, RunData]) -> None:
    if not isinstance(runs, dict) or not runs:
        raise PncagError("plot_comparison needs a non-empty dict of label -> RunData")
    scenarios = {r.scenario for r in runs.values()}
    if len(scenarios) != 1:
        raise PncagError(f"plot_comparison compares runs of one scenario, got {', '.join(sorted(scenarios))}")
    counts = {r.n_intruders for r in runs.values()}
    if len(counts) != 1:
        raise PncagError(f"plot_comparison: the runs of {scenarios.pop()} differ in their number of intruders")


def _cmp_title(runs: dict[str, RunData], what: str) -> str:
    first = next(iter(runs.values()))
    return f"{first.scenario} ({first.law} law): {what}, " + " vs ".join(runs)


def _closest_intruder(run: RunData) -> int:
    """The intruder of the run's minimum normalized separation."""
    return int(np.argmin([np.min(run.separation(i).normalized) for i in range(run.n_intruders)]))


def _zoom_window(run: RunData, i: int) -> tuple[float, float]:
    """A time window about the minimum normalized separation from intruder ``i``: +-4 R_p at the relative speed."""
    sep = run.separation(i).normalized
    k = int(np.argmin(sep))
    rel = np.column_stack([run.columns[f"own_v{a}_mps"] - run.columns[f"int{i}_v{a}_mps"] for a in "xy"])
    speed = max(float(np.hypot(*rel[k])), 1.0)
    half = max(20.0, 4.0 * run.safety_radius_m / speed)
    return float(run.t[k] - half), float(run.t[k] + half)


def _two_panel(what: str, overview, zoom):
    """A comparison figure: ``overview(ax, runs)`` on the left, ``zoom(ax, runs)`` on the right.

    The zoom is about the closest approach to the intruder the first run came closest to; without
    intruders the right panel stays empty.
    """

    def build(runs: dict[str, RunData]) -> Figure:
        fig, axes = _new_figure(_cmp_title(runs, what), 1, 2)
        overview(axes[0, 0], runs)
        if next(iter(runs.values())).n_intruders:
            zoom(axes[0, 1], runs)
        else:
            axes[0, 1].set_axis_off()
        return fig

    return build


def _draw_cmp_relative_top_view(ax, runs: dict[str, RunData]) -> None:
    """The ownship relative to the intruder it came closest to, near the closest approach (zoom)."""
    first = next(iter(runs.values()))
    i = _closest_intruder(first)
    r_p = first.safety_radius_m
    for j, (label, run) in enumerate(runs.items()):
        rel = run.own_position()[:, :2] - run.intruder_position(i)[:, :2]
        near = np.hypot(rel[:, 0], rel[:, 1]) <= 4.0 * r_p
        ax.plot(rel[near, 0], rel[near, 1], ".", ms=1.5, color=f"C{j}", label=f"ownship, {label}",
                gid=f"zoom_rel_track:{label}")  # fmt: skip
    ax.add_patch(Circle((0.0, 0.0), r_p, fill=False, color="k", ls=":", lw=1.2, label=f"R_p = {r_p:g} m"))
    ax.plot([0.0], [0.0], marker="x", color="grey", ls="none", label=first.intruder_name(i))
    ax.set_xlim(-3.0 * r_p, 3.0 * r_p)
    ax.set_ylim(-3.0 * r_p, 3.0 * r_p)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(f"east of {first.intruder_name(i)} [m]")
    ax.set_ylabel(f"north of {first.intruder_name(i)} [m]")
    ax.set_title("relative to the intruder, near the closest approach", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)


def _draw_cmp_top_view(ax, runs: dict[str, RunData]) -> None:
    first = next(iter(runs.values()))
    for j, (label, run) in enumerate(runs.items()):
        own = run.own_position()
        idx = keep_indices(len(run.t), series=(own[:, 0], own[:, 1]))
        ax.plot(
            own[idx, 0] * _KM,
            own[idx, 1] * _KM,
            color=f"C{j}",
            lw=1.5,
            label=f"ownship, {label}",
            gid=f"own_track:{label}",
        )
        for i in range(run.n_intruders):
            k = _cpa_index(run, i)
            p = run.intruder_position(i)
            ax.add_patch(
                Circle(
                    (p[k, 0] * _KM, p[k, 1] * _KM),
                    run.safety_radius_m * _KM,
                    fill=False,
                    color=f"C{j}",
                    ls=":",
                    lw=1.0,
                    label=f"R_p about {run.intruder_name(i)} at closest approach, {label}",
                )
            )
    idx = keep_indices(len(first.t))
    for i in range(first.n_intruders):
        p = first.intruder_position(i)
        ax.plot(
            p[idx, 0] * _KM,
            p[idx, 1] * _KM,
            ls="--",
            color="grey",
            lw=1.0,
            label=first.intruder_name(i),
            gid=f"int{i}_track",
        )
    start = first.summary.get("start_m")
    goal = first.summary.get("goal_m")
    if start is not None:
        ax.plot([start[0] * _KM], [start[1] * _KM], marker="^", ms=9, color="k", ls="none", label="start")
    if goal is not None:
        ax.plot([goal[0] * _KM], [goal[1] * _KM], marker="*", ms=13, color="tab:green", ls="none", label="goal")
    ax.set_xlabel("east x [km]")
    ax.set_ylabel("north y [km]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)


def _draw_cmp_relative_altitude(ax, runs: dict[str, RunData]) -> None:
    """Height above the closest intruder about the closest approach, with its +-R_h band (zoom)."""
    first = next(iter(runs.values()))
    i = _closest_intruder(first)
    t0, t1 = _zoom_window(first, i)
    lo, hi = math.inf, -math.inf
    for j, (label, run) in enumerate(runs.items()):
        keep = (run.t >= t0) & (run.t <= t1)
        dz = run.columns["own_z_m"] - run.columns[f"int{i}_z_m"]
        ax.plot(run.t[keep], dz[keep], color=f"C{j}", lw=1.5, label=f"ownship, {label}", gid=f"zoom_dz:{label}")
        if keep.any():
            lo, hi = min(lo, float(dz[keep].min())), max(hi, float(dz[keep].max()))
    if first.law == "3d" and first.safety_half_height_m is not None and math.isfinite(lo):
        r_h = first.safety_half_height_m
        ax.axhspan(-r_h, r_h, color="grey", alpha=0.12, label=f"inside +- R_h = {r_h:g} m")
        for y in (-r_h, r_h):
            ax.axhline(y, color="k", ls=":", lw=1.0)
        # the ownship's path and the face it passes, not the whole band
        face = r_h if 0.5 * (lo + hi) >= 0.0 else -r_h
        lo, hi = min(lo, face), max(hi, face)
        pad = max(0.05 * r_h, 0.1 * (hi - lo))
        ax.set_ylim(lo - pad, hi + pad)
    ax.set_xlim(t0, t1)
    ax.set_xlabel("time t [s]")
    ax.set_ylabel(f"height above {first.intruder_name(i)} [m]")
    ax.set_title("relative to the intruder, near the closest approach", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)


def _draw_cmp_altitude(ax, runs: dict[str, RunData]) -> None:
    first = next(iter(runs.values()))
    for j, (label, run) in enumerate(runs.items()):
        z = run.columns["own_z_m"]
        idx = keep_indices(len(run.t), series=(z,))
        ax.plot(run.t[idx], z[idx], color=f"C{j}", lw=1.5, label=f"ownship, {label}", gid=f"own_z:{label}")
    idx = keep_indices(len(first.t))
    for i in range(first.n_intruders):
        z = first.columns[f"int{i}_z_m"]
        ax.plot(first.t[idx], z[idx], ls="--", color="grey", lw=1.0, label=first.intruder_name(i), gid=f"int{i}_z")
        if first.law == "3d" and first.safety_half_height_m is not None:
            r_h = first.safety_half_height_m
            ax.fill_between(
                first.t[idx],
                z[idx] - r_h,
                z[idx] + r_h,
                color="grey",
                alpha=0.12,
                label=f"{first.intruder_name(i)} +- R_h = {r_h:g} m",
            )
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("altitude z [m]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)


def _min_normalized(run: RunData) -> np.ndarray:
    if run.n_intruders == 0:
        return np.full(len(run.t), np.nan)
    return np.min(np.vstack([run.separation(i).normalized for i in range(run.n_intruders)]), axis=0)


def _draw_cmp_normalized_zoom(ax, runs: dict[str, RunData]) -> None:
    """The same curves about their minimum, on an axis from 0.9 (or below the minimum) to 1.5 (zoom)."""
    first = next(iter(runs.values()))
    t0, t1 = _zoom_window(first, _closest_intruder(first))
    low = 0.9
    for j, (label, run) in enumerate(runs.items()):
        norm = _min_normalized(run)
        keep = (run.t >= t0) & (run.t <= t1)
        ax.plot(run.t[keep], norm[keep], color=f"C{j}", lw=1.4, label=label, gid=f"zoom_normalized:{label}")
        low = min(low, float(np.nanmin(norm)) - 0.02)
    ax.axhline(1.0, color="k", ls="-.", lw=1.0, label="1.0 (edge of the safety region)")
    ax.axhline(0.95, color="tab:red", ls=":", lw=0.8, label="0.95")
    ax.set_xlim(t0, t1)
    ax.set_ylim(max(low, 0.0), 1.5)
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("normalized separation [-]")
    ax.set_title("about the minimum", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)


def _draw_cmp_normalized(ax, runs: dict[str, RunData]) -> None:
    for j, (label, run) in enumerate(runs.items()):
        norm = _min_normalized(run)
        idx = keep_indices(len(run.t), series=(norm,))
        ax.plot(run.t[idx], norm[idx], color=f"C{j}", lw=1.4, label=label, gid=f"normalized:{label}")
        if np.any(np.isfinite(norm)):
            k = int(np.nanargmin(norm))
            ax.plot(
                [run.t[k]],
                [norm[k]],
                marker="o",
                color=f"C{j}",
                ls="none",
                label=f"minimum {norm[k]:.4f} at t = {run.t[k]:.1f} s, {label}",
            )
    ax.axhline(1.0, color="k", ls="-.", lw=1.0, label="1.0 (edge of the safety region)", gid="unit_line")
    first = next(iter(runs.values()))
    definition = "max(d_h / R_p, |d_z| / R_h)" if first.law == "3d" else "d_h / R_p"
    ax.set_xlabel("time t [s]")
    ax.set_ylabel(f"normalized separation {definition} [-]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)


def _fig_cmp_acceleration(runs: dict[str, RunData]) -> Figure:
    fig, axes = _new_figure(_cmp_title(runs, "commanded (solid) vs achieved (dashed) acceleration"), 3, 1, sharex=True)
    for k, axis in enumerate(_AXES):
        ax = axes[k, 0]
        for j, (label, run) in enumerate(runs.items()):
            cmd = [run.columns[n] for n in COMMAND_ACCEL_COLUMNS] if run.has(*COMMAND_ACCEL_COLUMNS) else None
            ach = _achieved(run)
            idx = keep_indices(len(run.t), series=[s[k] for s in (cmd, ach) if s is not None])
            if cmd is not None:
                ax.plot(
                    run.t[idx],
                    cmd[k][idx],
                    color=f"C{j}",
                    lw=1.2,
                    label=f"commanded, {label}",
                    gid=f"a_cmd:{axis}:{label}",
                )
            if ach is not None:
                ax.plot(
                    run.t[idx],
                    ach[k][idx],
                    color=f"C{j}",
                    lw=1.0,
                    ls="--",
                    label=f"achieved, {label}",
                    gid=f"a_achieved:{axis}:{label}",
                )
        ax.set_ylabel(f"{_AXIS_LABEL[axis]} [m/s^2]")
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="best", fontsize=8)
    axes[-1, 0].set_xlabel("time t [s]")
    return fig


_fig_cmp_top_view = _two_panel("top view", _draw_cmp_top_view, _draw_cmp_relative_top_view)
_fig_cmp_altitude = _two_panel("altitude", _draw_cmp_altitude, _draw_cmp_relative_altitude)
_fig_cmp_normalized = _two_panel(
    "normalized separation (minimum over the intruders)", _draw_cmp_normalized, _draw_cmp_normalized_zoom
)

_CMP_BUILDERS = {
    "comparison_top_view": _fig_cmp_top_view,
    "comparison_altitude": _fig_cmp_altitude,
    "comparison_normalized_separation": _fig_cmp_normalized,
    "comparison_acceleration": _fig_cmp_acceleration,
}


def make_comparison_figures(runs: dict[str, RunData]) -> dict[str, Figure]:
    """Build (without saving) the comparison figures, keyed by the names of :data:`COMPARISON_FIGURES`.

    Parameters
    ----------
    runs:
        Label (e.g. ``"point-mass"``, ``"jsbsim"``) -> run; all of one scenario.

    Returns
    -------
    dict of str to matplotlib.figure.Figure

    Raises
    ------
    PncagError
        No runs, or runs of different scenarios.
    """
    _check_runs(runs)
    return {name: _CMP_BUILDERS[name](runs) for name in COMPARISON_FIGURES}


def plot_comparison(runs: dict[str, RunData], out_dir) -> list[Path]:
    """Overlay several runs of one scenario (see the module docstring) as PNG files in ``out_dir``.

    Parameters
    ----------
    runs:
        Label -> run; all of one scenario (for instance ``{"point-mass": a, "jsbsim": b}``).
    out_dir:
        Output folder, created if needed; files ``<name>.png`` for ``name`` in :data:`COMPARISON_FIGURES`,
        written to a temporary folder next to it and moved into it only when all are drawn.

    Returns
    -------
    list of pathlib.Path
        The files written, in the order of :data:`COMPARISON_FIGURES`.

    Raises
    ------
    PncagError
        No runs, runs of different scenarios, or an output that cannot be written.
    """
    return _save(make_comparison_figures(runs), out_dir)


# ---------------------------------------------------------------------- campaigns
#: at most about this many kept-clear encounters drawn in a campaign's HMD-VMD scatter
MAX_SCATTER = 10_000


def make_campaign_figures(rows: list[dict], stats: dict) -> dict[str, Figure]:
    """A campaign's figures from its rows and its statistics (:func:`pncag_fdm.studies.campaign.summarize_campaign`).

    * ``separation``: weighted histograms of the minimum horizontal range, each law against ``none``;
    * ``hmd_vmd``: the unequipped encounters' HMD and VMD at closest approach, marked by the equipped
      outcome (NMAC, loss of DO-365 well clear, or neither), one panel per equipped law;
    * ``risk_ratio``: each equipped law's risk ratio and loss-of-well-clear ratio with their analytic 95 %
      intervals;
    * ``manoeuvre``: per law the weighted mean and 95th percentile of the peak avoidance command, the
      lateral and vertical deviations and the delay to the goal (the statistics' ``manoeuvre`` entries).
    """
    good = [r for r in rows if not r.get("error")]
    laws = sorted({r["avoidance"] for r in good}, key=lambda a: (a != "none", a))
    by = {a: {r["encounter"]: r for r in good if r["avoidance"] == a} for a in laws}
    figures = {}
    fig, ax = _new_figure("Minimum horizontal range, weighted by the encounters' importance weights")
    ax = ax[0][0]
    values = [np.array([r["min_horizontal_range_m"] for r in by[a].values()]) for a in laws]
    top = max((float(np.nanpercentile(v, 99)) for v in values if len(v)), default=1.0)
    bins = np.linspace(0.0, max(top, 1.0), 60)
    for a, v in zip(laws, values, strict=True):
        w = np.array([r["weight"] for r in by[a].values()])
        ax.hist(np.clip(v, 0.0, bins[-1]), bins=bins, weights=w / w.sum(), histtype="step", lw=1.5, label=a)
    ax.set_xlabel("minimum horizontal range, m")
    ax.set_ylabel("weighted fraction of encounters")
    ax.legend()
    figures["separation"] = fig
    equipped = [a for a in laws if a != "none"]
    if "none" in by and equipped:
        fig, axes = _new_figure("Unequipped HMD and VMD, and the outcome with each law", 1, len(equipped))
        for ax, law in zip(axes[0], equipped, strict=True):
            common = [i for i in by["none"] if i in by[law]]
            hmd = np.array([_row_figure(by["none"][i], "hmd_m") for i in common])
            vmd = np.array([_row_figure(by["none"][i], "vmd_m") for i in common])
            eq = [by[law][i] for i in common]
            nmac = np.array([bool(r["nmac"]) for r in eq], dtype=bool)
            lowc = np.array([bool(r["lowc_do365"]) for r in eq], dtype=bool) & ~nmac
            clear = ~(nmac | lowc)
            # a large campaign draws every k-th kept-clear encounter (the counts are of all of them), so the
            # figure stays small; the events are all drawn
            k = max(1, int(clear.sum()) // MAX_SCATTER)
            shown = clear & (np.cumsum(clear) % k == 0)
            for mask, count, label, style in (
                (shown, clear.sum(), "kept well clear" + (f", every {k}th shown" if k > 1 else ""), "."),
                (lowc, lowc.sum(), "lost DO-365 well clear", "x"),
                (nmac, nmac.sum(), "NMAC", "o"),
            ):
                if mask.any():
                    ax.plot(hmd[mask], vmd[mask], style, ms=3, label=f"{label} ({int(count)})")
            ax.set_title(law)
            ax.set_xlabel("unequipped HMD, m")
            ax.set_ylabel("unequipped VMD, m")
            ax.legend(fontsize="small")
        figures["hmd_vmd"] = fig
        fig, ax = _new_figure("Risk ratios against the unequipped flights, 95 % intervals")
        ax = ax[0][0]
        labels, ys, lo, hi = [], [], [], []
        for a in equipped:
            e = stats["avoidance"].get(a, {})
            for key, name in (("risk_ratio", "NMAC"), ("lowc_ratio", "LoWC DO-365")):
                if e.get(key) is None:
                    continue
                ci = e.get(f"{key}_ci95") or [e[key], e[key]]
                labels.append(f"{a}: {name}")
                ys.append(e[key])
                lo.append(e[key] - ci[0])
                hi.append(ci[1] - e[key])
        if ys:
            ax.errorbar(range(len(ys)), ys, yerr=[lo, hi], fmt="o", capsize=6)
        ax.axhline(1.0, color="0.5", lw=0.8, ls="--")
        ax.set_xlim(-0.5, max(len(ys), 1) - 0.5)
        ax.set_xticks(range(len(labels)), labels)
        ax.set_ylabel("ratio (equipped / unequipped)")
        ax.set_ylim(bottom=0.0)
        figures["risk_ratio"] = fig

    def _m(a: str, col: str) -> dict:
        return stats["avoidance"].get(a, {}).get("manoeuvre", {}).get(col, {})

    manoeuvres = [(col, label) for col, label in MANOEUVRE_FIGURES if any(_m(a, col).get("n") for a in laws)]
    if manoeuvres:
        fig, axes = _new_figure("Manoeuvres: weighted mean (bar) and 95th percentile (mark) per flight",
                                1, len(manoeuvres))  # fmt: skip
        for ax, (col, label) in zip(axes[0], manoeuvres, strict=True):
            for j, a in enumerate(laws):
                m = _m(a, col)
                if not m.get("n"):
                    continue
                ax.bar(j, m["mean"], color=f"C{j}", label=a)
                ax.plot([j], [m["p95"]], "k_", ms=18, mew=2)
            ax.set_xticks(range(len(laws)), laws)
            ax.set_title(label, fontsize="medium")
        figures["manoeuvre"] = fig
    return figures


#: the campaign statistics' manoeuvre figures drawn by :func:`make_campaign_figures`, and their labels
MANOEUVRE_FIGURES = (
    ("max_accel_cmd_avoidance_mps2", "peak avoidance\ncommand, m/s^2"),
    ("max_lateral_deviation_m", "lateral\ndeviation, m"),
    ("max_vertical_deviation_m", "vertical\ndeviation, m"),
    ("goal_delay_s", "delay to\nthe goal, s"),
)


def _row_figure(row: dict, key: str) -> float:
    """A row's figure, from the closest intruder's column in rows written before the top-level one existed."""
    value = row.get(key)
    return float(row[f"int0_{key}"] if value is None else value)


def plot_campaign(rows: list[dict], stats: dict, out_dir) -> list[Path]:
    """Write :func:`make_campaign_figures` as PNG files in ``out_dir`` (all or none)."""
    return _save(make_campaign_figures(rows, stats), out_dir)


# ---------------------------------------------------------------------- sweeps
#: a sweep's figures: name -> panels (column of the sweep rows, label); a panel the rows lack is left out
SWEEP_FIGURES = {
    "sweep_events": (
        ("p_nmac", "P(NMAC)"),
        ("p_lowc_do365", "P(LoWC DO-365)"),
        ("p_lowc_f3442", "P(LoWC F3442)"),
        ("risk_ratio", "risk ratio (NMAC)"),
        ("lowc_ratio", "LoWC ratio (DO-365)"),
        ("min_normalized_separation", "min. normalized separation"),
    ),
    "sweep_commands": (
        ("max_accel_cmd_avoidance_mps2", "peak command in avoidance, m/s^2"),
        ("max_accel_cmd_mps2", "peak command, m/s^2"),
        ("time_in_avoidance_s", "time in avoidance, s"),
        ("mode_switches", "mode switches"),
    ),
    "sweep_path": (
        ("max_lateral_deviation_m", "largest lateral deviation, m"),
        ("max_vertical_deviation_m", "largest vertical deviation, m"),
        ("goal_delay_s", "goal delay, s"),
        ("p_avoidance", "fraction of flights that avoided"),
    ),
}
#: a sweep panel's y axis is logarithmic when its positive values span at least this factor
SWEEP_LOG_SPAN = 100.0


def _number_or_none(v):
    return None if v is None or (isinstance(v, float) and not math.isfinite(v)) else float(v)


def _sweep_series(rows: list[dict], column: str, law: str):
    """``(x index, y, low, high, tail)`` of ``column`` for ``law``: the value with its 95 % interval, and for a
    per-flight metric its tail percentile (p95; p05 of the minimum separation)."""
    out = []
    for r in rows:
        if r["avoidance"] != law:
            continue
        if f"{column}_mean" in r:
            tail = "p05" if column == "min_normalized_separation" else "p95"
            y = r.get(f"{column}_mean")
            lo, hi, t = r.get(f"{column}_mean_ci95_low"), r.get(f"{column}_mean_ci95_high"), r.get(f"{column}_{tail}")
        else:
            y, lo, hi, t = r.get(column), r.get(f"{column}_ci95_low"), r.get(f"{column}_ci95_high"), None
        out.append(tuple(_number_or_none(v) for v in (y, lo, hi, t)))
    return out


def make_sweep_figures(rows: list[dict], key: str, *, marks: dict | None = None) -> dict[str, Figure]:
    """A sweep's figures (:data:`SWEEP_FIGURES`) from its rows (:func:`pncag_fdm.studies.sweep.sweep_row`).

    Each panel draws a figure against the swept value, one line per avoidance law: the campaign's value
    (event probabilities and ratios with their 95 % intervals) or a per-flight metric's weighted mean with
    its bootstrap 95 % interval (solid, gid ``sweep:<column>:mean:<law>``) and its 95th percentile (the 5th
    of the minimum separation; dashed, gid ``sweep:<column>:tail:<law>``). Numbers are placed at their
    value, other values (strings) side by side. A panel whose positive values span at least
    :data:`SWEEP_LOG_SPAN` has a log axis, on which zeros are not drawn. ``marks`` are vertical lines
    ``{x: label}`` (e.g. a stability bound).
    """
    values = []
    for r in rows:
        if r["value"] not in values:
            values.append(r["value"])
    numeric = all(isinstance(v, int | float) and not isinstance(v, bool) for v in values)
    xs = [float(v) for v in values] if numeric else list(range(len(values)))
    laws = []
    for r in rows:
        if r["avoidance"] not in laws:
            laws.append(r["avoidance"])
    colors = {law: f"C{i}" for i, law in enumerate(laws)}
    figures = {}
    for name, panels in SWEEP_FIGURES.items():
        present = [(c, label) for c, label in panels if any(c in r or f"{c}_mean" in r for r in rows)]
        if not present:
            continue
        ncols = 3 if len(present) > 4 else 2
        nrows = math.ceil(len(present) / ncols)
        fig, axes = _new_figure(f"Sweep of {key}: weighted over the encounters, with 95 % intervals", nrows, ncols)
        flat = [ax for row in axes for ax in row]
        for ax in flat[len(present) :]:
            ax.set_visible(False)
        for ax, (column, label) in zip(flat, present, strict=False):
            series = {law: _sweep_series(rows, column, law) for law in laws}
            # the axis follows the values and the tails drawn, not the intervals' ends; on a log axis a value
            # below 1e-9 of the largest (a navigation command's round-off) counts as zero
            ys = [v for s in series.values() for p in s for v in (p[0], p[3]) if v is not None]
            floor = 1e-9 * max((abs(v) for v in ys), default=0.0)
            pos = [v for v in ys if v > floor]
            log = bool(pos) and max(pos) / min(pos) >= SWEEP_LOG_SPAN
            floor = floor if log else -math.inf
            for law, s in series.items():
                keep = [i for i, p in enumerate(s) if p[0] is not None and (not log or p[0] > floor)]
                if not keep:
                    continue
                x = [xs[i] for i in keep]
                y = [s[i][0] for i in keep]
                lo = [y[k] - (s[i][1] if s[i][1] is not None else y[k]) for k, i in enumerate(keep)]
                hi = [(s[i][2] if s[i][2] is not None else y[k]) - y[k] for k, i in enumerate(keep)]
                if log:  # a bar down to zero ends at the axis
                    lo = [min(d, 0.999 * y[k]) for k, d in enumerate(lo)]
                bars = ax.errorbar(x, y, yerr=[lo, hi], fmt="o-", capsize=4, color=colors[law], label=law)
                bars.lines[0].set_gid(f"sweep:{column}:mean:{law}")  # the line of the values, not its caps
                tail = [(xs[i], s[i][3]) for i in keep if s[i][3] is not None and s[i][3] > floor]
                if tail:
                    ax.plot(*zip(*tail, strict=True), "--", color=colors[law], lw=1.0, gid=f"sweep:{column}:tail:{law}")
            if log:
                ax.set_yscale("log")
            for x0 in (marks or {}) if numeric else ():
                ax.axvline(x0, color="0.4", lw=0.8, ls=":")
            if column == "min_normalized_separation":
                label += " (dashed: p05)"
            ax.set_title(label + (" (log; zeros not drawn)" if log and any(v <= floor for v in ys) else ""))
            ax.set_xlabel(key)
            if not numeric:
                ax.set_xticks(xs, [str(v) for v in values])
        from matplotlib.lines import Line2D

        handles = [Line2D([], [], color=colors[law], marker="o", label=law) for law in laws]
        handles.append(Line2D([], [], color="0.3", ls="--", lw=1.0, label="95th percentile of the flights"))
        if numeric:
            handles += [Line2D([], [], color="0.4", ls=":", lw=0.8, label=text) for text in (marks or {}).values()]
        fig.legend(handles=handles, loc="outside lower center", ncols=len(handles), fontsize="small")
        figures[name] = fig
    return figures


def plot_sweep(rows: list[dict], key: str, out_dir, *, marks: dict | None = None) -> list[Path]:
    """Write :func:`make_sweep_figures` as PNG files in ``out_dir`` (all or none)."""
    return _save(make_sweep_figures(rows, key, marks=marks), out_dir)
