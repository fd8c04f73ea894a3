"""Compare runs of one scenario on different models (JSBSim against the point-mass model).

Every figure is computed the same way for every model, from the recorded time
histories alone:

* the achieved inertial acceleration is the time derivative of the recorded velocity
  (central differences), so a point-mass run and a JSBSim run are measured alike;
* peak bank and load factor are the JSBSim attitude and body load factor where the run
  has them; for the point-mass model, load factor ``n = |a + g z_hat| / g`` and bank
  ``atan2(a_lat, a_up + g)`` follow from the achieved acceleration, ``a_lat`` being its
  horizontal component normal to the velocity (the bank of a coordinated turn);
* the commanded acceleration is the ENU command in force; its tracking error is the
  RMS of ``a_achieved - a_cmd`` over the avoidance, and its lag the time shift that
  best aligns the achieved with the commanded horizontal-normal component
  (cross-correlation over the avoidance);
* the trajectories are aligned in time (the second run interpolated at the first
  run's times over their common span) for the deviation between the two models.
"""

from __future__ import annotations

import math

import numpy as np

from ..core.units import G0
from ..guidance.types import Mode


def achieved_acceleration(columns: dict) -> np.ndarray:
    """ENU acceleration from the recorded velocity, shape (n, 3), m/s^2."""
    t = columns["t_s"]
    v = np.column_stack([columns[f"own_v{a}_mps"] for a in "xyz"])
    if len(t) < 3:
        return np.zeros_like(v)
    return np.gradient(v, t, axis=0)


def _horizontal_normal_component(columns: dict, acc: np.ndarray) -> np.ndarray:
    vx, vy = columns["own_vx_mps"], columns["own_vy_mps"]
    vxy = np.hypot(vx, vy)
    vxy = np.where(vxy > 0, vxy, 1.0)
    return (-vy * acc[:, 0] + vx * acc[:, 1]) / vxy


def load_factor_and_bank(columns: dict, acc: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Load factor (g) and bank angle (rad) implied by the achieved acceleration."""
    if acc is None:
        acc = achieved_acceleration(columns)
    lateral = _horizontal_normal_component(columns, acc)
    up = acc[:, 2] + G0
    n = np.sqrt(acc[:, 0] ** 2 + acc[:, 1] ** 2 + up**2) / G0
    return n, np.arctan2(lateral, up)


def _lag_s(t: np.ndarray, cmd: np.ndarray, ach: np.ndarray, max_lag_s: float = 10.0) -> float:
    """Shift of ``ach`` behind ``cmd`` maximising their correlation (uniform sampling assumed)."""
    if len(t) < 10 or np.allclose(cmd, cmd[0]):
        return 0.0
    dt = float(np.median(np.diff(t)))
    c = cmd - cmd.mean()
    a = ach - ach.mean()
    k_max = min(int(max_lag_s / dt), len(t) // 2)
    best, best_k = -math.inf, 0
    for k in range(0, k_max + 1, max(1, k_max // 400)):
        num = float(np.dot(c[: len(c) - k], a[k:]))
        if num > best:
            best, best_k = num, k
    return best_k * dt


def _time_saturated(columns: dict) -> float | None:
    """Time with any autopilot limit active (JSBSim runs), s; None without saturation flags."""
    flags = [k for k in columns if k.startswith("sat_")]
    if not flags:
        return None
    t = columns["t_s"]
    w = np.zeros_like(t)
    w[1:] = np.diff(t)
    return float(w[np.any([columns[k] > 0.5 for k in flags], axis=0)].sum())


def model_figures(columns: dict, summary: dict) -> dict:
    """Figures of one run that the comparison sets side by side."""
    t = columns["t_s"]
    acc = achieved_acceleration(columns)
    n, bank = load_factor_and_bank(columns, acc)
    cmd = np.column_stack([columns[f"a_cmd_{a}_mps2"] for a in "xyz"])
    avoid = columns["mode"] == Mode.AVOIDANCE
    # skip the first and last samples, where the difference quotient is one-sided
    inner = np.zeros_like(avoid)
    inner[1:-1] = True
    sel = avoid & inner
    err = np.linalg.norm(acc - cmd, axis=1)
    pos = np.column_stack([columns[f"own_{a}_m"] for a in "xyz"])
    # the straight line from the start to where the flight ended (within the goal radius of the goal)
    straight = math.dist(summary["start_m"], pos[-1])
    # closest approach: the intruder nearest overall
    best = None
    for i in range(len(summary.get("intruders", []))):
        d = np.column_stack([columns[f"int{i}_{a}_m"] for a in "xyz"]) - pos
        r = np.linalg.norm(d, axis=1)
        k = int(np.argmin(r))
        if best is None or r[k] < best[0]:
            best = (float(r[k]), float(t[k]), float(np.hypot(d[k, 0], d[k, 1])), float(abs(d[k, 2])))
    fig = {
        "min_normalized_separation": summary.get("min_normalized_separation"),
        "min_range_m": best[0] if best else None,
        "t_min_range_s": best[1] if best else None,
        "horizontal_miss_at_cpa_m": best[2] if best else None,
        "vertical_miss_at_cpa_m": best[3] if best else None,
        "time_in_avoidance_s": summary.get("time_in_avoidance_s"),
        "mode_switches": summary.get("mode_switches"),
        "reached_goal": summary.get("reached_goal"),
        "flight_time_s": float(t[-1]),
        "extra_path_length_m": float(np.sum(np.linalg.norm(np.diff(pos, axis=0), axis=1)) - straight),
        "peak_load_factor_g": float(np.max(columns["load_factor"]))
        if "load_factor" in columns
        else (float(n[inner].max()) if inner.any() else 1.0),
        "peak_bank_rad": float(np.abs(columns["phi_rad"]).max())
        if "phi_rad" in columns
        else (float(np.abs(bank[inner]).max()) if inner.any() else 0.0),
        "time_saturated_s": _time_saturated(columns),
        "accel_tracking_rms_mps2": float(np.sqrt(np.mean(err[sel] ** 2))) if sel.any() else 0.0,
        "accel_lag_s": _lag_s(
            t[sel], _horizontal_normal_component(columns, cmd)[sel], _horizontal_normal_component(columns, acc)[sel]
        )
        if sel.sum() > 10
        else 0.0,
    }
    return fig


def trajectory_deviation(a: dict, b: dict) -> dict:
    """Horizontal and vertical distance between two runs at equal times (max and RMS), m."""
    t = a["t_s"]
    t_end = min(t[-1], b["t_s"][-1])
    sel = t <= t_end
    ta = t[sel]
    dx = a["own_x_m"][sel] - np.interp(ta, b["t_s"], b["own_x_m"])
    dy = a["own_y_m"][sel] - np.interp(ta, b["t_s"], b["own_y_m"])
    dz = a["own_z_m"][sel] - np.interp(ta, b["t_s"], b["own_z_m"])
    dh = np.hypot(dx, dy)
    return {
        "common_span_s": float(t_end),
        "max_horizontal_deviation_m": float(dh.max()),
        "rms_horizontal_deviation_m": float(np.sqrt(np.mean(dh**2))),
        "max_vertical_deviation_m": float(np.abs(dz).max()),
        "rms_vertical_deviation_m": float(np.sqrt(np.mean(dz**2))),
    }


def compare_runs(runs: dict[str, tuple[dict, dict]], reference: str | None = None) -> dict:
    """Compare runs given as ``name -> (columns, summary)``.

    Returns ``{"models": {name: figures}, "differences": {name: {figure: value - reference's}},
    "deviation": {name: trajectory_deviation(reference, name)}, "reference": reference}``.
    """
    names = list(runs)
    if not names:
        raise ValueError("nothing to compare")
    reference = reference or names[0]
    figs = {name: model_figures(cols, summ) for name, (cols, summ) in runs.items()}
    diffs, devs = {}, {}
    for name in names:
        if name == reference:
            continue
        d = {}
        for k, v in figs[name].items():
            r = figs[reference][k]
            if isinstance(v, bool) or isinstance(r, bool) or v is None or r is None:
                continue
            d[k] = v - r
        d["goal_delay_s"] = figs[name]["flight_time_s"] - figs[reference]["flight_time_s"]
        diffs[name] = d
        devs[name] = trajectory_deviation(runs[reference][0], runs[name][0])
    return {"reference": reference, "models": figs, "differences": diffs, "deviation": devs}


# ----------------------------------------------------------------------------- flying and reporting

#: Figures of the report's table, with their labels and units.
REPORT_FIGURES = (
    ("min_normalized_separation", "min normalized separation", ""),
    ("min_range_m", "min range", "m"),
    ("t_min_range_s", "time of min range", "s"),
    ("horizontal_miss_at_cpa_m", "horizontal miss at CPA", "m"),
    ("vertical_miss_at_cpa_m", "vertical miss at CPA", "m"),
    ("time_in_avoidance_s", "time in avoidance", "s"),
    ("mode_switches", "mode switches", ""),
    ("flight_time_s", "flight time to the goal", "s"),
    ("extra_path_length_m", "extra path length", "m"),
    ("peak_load_factor_g", "peak load factor", "g"),
    ("peak_bank_rad", "peak bank", "rad"),
    ("accel_tracking_rms_mps2", "RMS acceleration tracking error in avoidance", "m/s^2"),
    ("accel_lag_s", "lag of achieved behind commanded acceleration", "s"),
    ("time_saturated_s", "time with an autopilot limit active", "s"),
)


def fly_models(scenario, *, models=("point-mass", "jsbsim"), airframe=None, aircraft=None, **options):
    """Fly ``scenario`` on each model; returns ``{label: (SimulationResult, summary)}``.

    The JSBSim label carries the airframe (``jsbsim-f16``). ``options`` go to every run:
    ``sensor`` and ``seed`` give each model a fresh information source with the same seed, so
    all models see the same draws. A ready-made ``intruder_source`` is refused: a tracked
    source keeps its tracker's state, so a second run would start where the first ended.
    """
    from ..evaluation.metrics import summarize
    from ..sim.loop import run

    if options.get("intruder_source") is not None:
        raise ValueError("fly_models builds one information source per model: pass sensor= and seed=, "
                         "not intruder_source=")  # fmt: skip

    out = {}
    for model in models:
        if model == "jsbsim":
            result = run(scenario, model=model, airframe=airframe, aircraft=aircraft, **options)
            label = f"jsbsim-{result.info['airframe']}"
        else:
            result = run(scenario, model=model, **options)
            label = model
        out[label] = (result, summarize(result))
    return out


def comparison_of(flown: dict) -> dict:
    """:func:`compare_runs` of the output of :func:`fly_models`, with the scenario named."""
    runs = {label: (res.columns, summ) for label, (res, summ) in flown.items()}
    comp = compare_runs(runs)
    first = next(iter(flown.values()))[1]
    comp["scenario"] = first["scenario"]
    comp["summaries"] = {label: summ for label, (_, summ) in flown.items()}
    return comp


def _fmt(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    return f"{v:.4g}"


def report_markdown(comp: dict, figures: list[str]) -> str:
    """The comparison as a Markdown report; ``figures`` are PNG names beside it."""
    names = list(comp["models"])
    ref = comp["reference"]
    lines = [
        f"# {comp['scenario']}: {' vs '.join(names)}",
        "",
        f"Differences are each model minus `{ref}`.",
        "",
        "| figure | " + " | ".join(names) + " | " + " | ".join(f"{n} - {ref}" for n in names if n != ref) + " |",
        "|---|" + "---|" * (len(names) + len(names) - 1),
    ]
    for key, label, unit in REPORT_FIGURES:
        row = [comp["models"][n].get(key) for n in names]
        diff = [comp["differences"][n].get(key) for n in names if n != ref]
        lines.append(
            f"| {label}{' (' + unit + ')' if unit else ''} | "
            + " | ".join(_fmt(v) for v in row)
            + " | "
            + " | ".join(_fmt(v) for v in diff)
            + " |"
        )
    for n, dev in comp["deviation"].items():
        lines += [
            "",
            f"Trajectory of `{n}` against `{ref}` at equal times, over {dev['common_span_s']:.1f} s: "
            f"horizontal max {dev['max_horizontal_deviation_m']:.1f} m, "
            f"RMS {dev['rms_horizontal_deviation_m']:.1f} m; "
            f"vertical max {dev['max_vertical_deviation_m']:.1f} m, RMS {dev['rms_vertical_deviation_m']:.1f} m; "
            f"goal reached {comp['differences'][n]['goal_delay_s']:+.2f} s later.",
        ]
    lines.append("")
    for f in figures:
        lines += [f"![{f}]({f})", ""]
    return "\n".join(lines)


def write_comparison(flown: dict, out_dir, *, trajectories: bool = True) -> dict:
    """Write ``comparison.json``, ``report.md``, the comparison figures and each run's folder
    (``runs/<label>/summary.json`` and, with ``trajectories``, ``trajectory.csv`` and the run's
    own figures) into ``out_dir`` (which must exist)."""
    from pathlib import Path

    from ..outputs.plotting import plot_comparison, plot_run
    from ..outputs.runio import COMPARISON_FILE, REPORT_FILE, RunData, write_json, write_run_files

    out = Path(out_dir)
    comp = comparison_of(flown)
    data = {}
    for label, (res, summ) in flown.items():
        run_dir = out / "runs" / label
        run_dir.mkdir(parents=True, exist_ok=True)
        write_run_files(run_dir, res, summ, trajectory=trajectories)
        data[label] = RunData.from_result(res, summ)
    figs = [p.name for p in plot_comparison(data, out)]
    if trajectories:
        for label, run_data in data.items():
            figs += [p.relative_to(out).as_posix() for p in plot_run(run_data, out / "runs" / label)]
    write_json(out / COMPARISON_FILE, comp)
    (out / REPORT_FILE).write_text(report_markdown(comp, figs))
    return comp
