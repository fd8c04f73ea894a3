"""The figures comparing runs of one scenario (:data:`COMPARISON_FIGURES`)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Circle

from ...core.errors import PncagError
from ..runio import RunData
from .common import (
    AXES,
    AXIS_LABEL,
    COMMAND_ACCEL_COLUMNS,
    COMPARISON_FIGURES,
    KM,
    achieved_columns,
    cpa_index,
    keep_indices,
    new_figure,
    save_figures,
)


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
        fig, axes = new_figure(_cmp_title(runs, what), 1, 2)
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
            own[idx, 0] * KM,
            own[idx, 1] * KM,
            color=f"C{j}",
            lw=1.5,
            label=f"ownship, {label}",
            gid=f"own_track:{label}",
        )
        for i in range(run.n_intruders):
            k = cpa_index(run, i)
            p = run.intruder_position(i)
            ax.add_patch(
                Circle(
                    (p[k, 0] * KM, p[k, 1] * KM),
                    run.safety_radius_m * KM,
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
            p[idx, 0] * KM,
            p[idx, 1] * KM,
            ls="--",
            color="grey",
            lw=1.0,
            label=first.intruder_name(i),
            gid=f"int{i}_track",
        )
    start = first.summary.get("start_m")
    goal = first.summary.get("goal_m")
    if start is not None:
        ax.plot([start[0] * KM], [start[1] * KM], marker="^", ms=9, color="k", ls="none", label="start")
    if goal is not None:
        ax.plot([goal[0] * KM], [goal[1] * KM], marker="*", ms=13, color="tab:green", ls="none", label="goal")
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
    fig, axes = new_figure(_cmp_title(runs, "commanded (solid) vs achieved (dashed) acceleration"), 3, 1, sharex=True)
    for k, axis in enumerate(AXES):
        ax = axes[k, 0]
        for j, (label, run) in enumerate(runs.items()):
            cmd = [run.columns[n] for n in COMMAND_ACCEL_COLUMNS] if run.has(*COMMAND_ACCEL_COLUMNS) else None
            ach = achieved_columns(run)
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
        ax.set_ylabel(f"{AXIS_LABEL[axis]} [m/s^2]")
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
    return save_figures(make_comparison_figures(runs), out_dir)
