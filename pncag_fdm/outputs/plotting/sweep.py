"""The figures of a sweep: each metric against the swept value, one line per law."""

from __future__ import annotations

import math
from pathlib import Path

from matplotlib.figure import Figure

from .common import new_figure, save_figures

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
        fig, axes = new_figure(f"Sweep of {key}: weighted over the encounters, with 95 % intervals", nrows, ncols)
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
    return save_figures(make_sweep_figures(rows, key, marks=marks), out_dir)
