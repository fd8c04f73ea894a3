"""The figures of one run (:data:`RUN_FIGURES`)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Circle

from ..runio import RunData
from .common import (
    AXES,
    AXIS_LABEL,
    COMMAND_ACCEL_COLUMNS,
    KM,
    RUN_FIGURES,
    achieved_columns,
    cpa_index,
    keep_indices,
    new_figure,
    run_title,
    save_figures,
    shade_avoidance,
)


def _fig_top_view(run: RunData) -> Figure:
    fig, axes = new_figure(run_title(run, "top view"))
    ax = axes[0, 0]
    c = run.columns
    own = run.own_position()
    idx = keep_indices(len(run.t), series=(own[:, 0], own[:, 1]), steps=(c["mode"],))
    ax.plot(own[idx, 0] * KM, own[idx, 1] * KM, color="tab:blue", lw=1.5, label="ownship", gid="own_track")
    avoid = np.where(c["mode"][idx] == 1, 1.0, np.nan)
    if np.any(avoid == 1.0):
        ax.plot(
            own[idx, 0] * KM * avoid,
            own[idx, 1] * KM * avoid,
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
            p[idx, 0] * KM,
            p[idx, 1] * KM,
            ls="--",
            color=f"C{(i + 3) % 10}",
            lw=1.2,
            label=f"{name}",
            gid=f"int{i}_track",
        )
        k = cpa_index(run, i)
        circle = Circle(
            (p[k, 0] * KM, p[k, 1] * KM),
            run.safety_radius_m * KM,
            fill=False,
            color=f"C{(i + 3) % 10}",
            lw=1.2,
            gid=f"int{i}_safety_circle",
            label=f"R_p = {run.safety_radius_m:g} m about {name} at closest approach, t = {run.t[k]:.1f} s",
        )
        ax.add_patch(circle)
        ax.plot([p[k, 0] * KM], [p[k, 1] * KM], marker="x", color=f"C{(i + 3) % 10}", ls="none")
        ax.plot(
            [own[k, 0] * KM],
            [own[k, 1] * KM],
            marker="o",
            mfc="none",
            color="tab:blue",
            ls="none",
            gid=f"own_at_cpa_int{i}",
        )
    start = run.summary.get("start_m") or own[0].tolist()
    ax.plot([start[0] * KM], [start[1] * KM], marker="^", ms=9, color="k", ls="none", label="start", gid="start")
    goal = run.summary.get("goal_m")
    if goal is not None:
        ax.plot(
            [goal[0] * KM], [goal[1] * KM], marker="*", ms=13, color="tab:green", ls="none", label="goal", gid="goal"
        )
    ax.set_xlabel("east x [km]")
    ax.set_ylabel("north y [km]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return fig


def _fig_altitude(run: RunData) -> Figure:
    fig, axes = new_figure(run_title(run, "altitude profile"))
    ax = axes[0, 0]
    t = run.t
    own_z = run.columns["own_z_m"]
    idx = keep_indices(len(t), series=(own_z, *[run.columns[f"int{i}_z_m"] for i in range(run.n_intruders)]))
    shade_avoidance(ax, run)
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
    fig, axes = new_figure(run_title(run, "separation"), 2, 1, sharex=True)
    top, bottom = axes[0, 0], axes[1, 0]
    t = run.t
    seps = [run.separation(i) for i in range(run.n_intruders)]
    series = [s for sep in seps for s in (sep.range_m, sep.horizontal_m, sep.normalized)]
    idx = keep_indices(len(t), series=series)
    for ax in (top, bottom):
        shade_avoidance(ax, run, label=ax is bottom)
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
    fig, axes = new_figure(run_title(run, "accelerations"), 2, 2, sharex=True)
    t = run.t
    c = run.columns
    achieved = achieved_columns(run)
    cmd = [c[n] for n in COMMAND_ACCEL_COLUMNS] if run.has(*COMMAND_ACCEL_COLUMNS) else None
    series = [c[n] for n in ("a_h_cmd_mps2", "a_v_cmd_mps2") if n in c]
    series += (cmd or []) + (achieved or [])
    idx = keep_indices(len(t), series=series)
    ax = axes[0, 0]
    shade_avoidance(ax, run)
    for name, label in (
        ("a_h_cmd_mps2", "a_h commanded (horizontal normal, + left)"),
        ("a_v_cmd_mps2", "a_v commanded (vertical normal, + up)"),
    ):
        if name in c:
            ax.plot(t[idx], c[name][idx], lw=1.2, label=label, gid=name)
    ax.set_ylabel("command [m/s^2]")
    ax.set_title("PNCAG command components")
    for ax, k in zip((axes[0, 1], axes[1, 0], axes[1, 1]), range(3), strict=True):
        axis = AXES[k]
        shade_avoidance(ax, run, label=False)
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
        ax.set_ylabel(f"{AXIS_LABEL[axis]} acceleration [m/s^2]")
        ax.set_title(f"{AXIS_LABEL[axis]} component" + ("" if achieved is not None else " (commanded only)"))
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
    fig, axes = new_figure(run_title(run, "mode timeline"), len(rows), 1, sharex=True)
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
    return save_figures(make_run_figures(run), out_dir)
