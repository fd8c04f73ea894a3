"""Figures of one encounter, computed from a :class:`~pncag_fdm.sim.loop.SimulationResult`.

Separation (REFERENCE: a single figure that works for a cylinder): the normalized
separation is ``max(d_h / R_p, |d_z| / R_h)`` for the 3D law and ``d_h / R_p`` for the
2D law; its minimum over time is at least 1 exactly when the ownship never entered
the safety region. NMAC: horizontal < 500 ft and vertical < 100 ft at the same time.

Well clear (per intruder, and with any intruder at the top): ``lowc_do365`` and ``lowc_f3442`` (lost at
some sample), ``t_first_lowc_<name>_s`` and ``time_in_lowc_<name>_s``, by :data:`DO365` and :data:`F3442`
(:func:`loss_of_well_clear`); ``hmd_m`` and ``vmd_m`` are the horizontal and vertical separations at the
closest approach.

Alerting (per intruder): ``first_track_time_s`` is the first sample at which the law had
an entry associated with the intruder (:func:`pncag_fdm.sim.loop.associate_tracks`; 0 on
perfect information), ``time_tracked_s`` the time it had one, ``tracks`` the track slots
associated with it over the run; ``time_to_cpa_at_first_track_s`` and
``time_to_cpa_at_first_avoidance_s`` (the alerting time) count back from the time of closest
approach to the first track and to the first update at which it was the law's threat. Each
is ``None`` where there was none (the intruder never tracked, or never avoided).

Deviations are measured from the straight course from the start to the goal: the
lateral one horizontally, normal to that course; the vertical one from the straight
altitude profile between start and goal altitudes along the course. The goal delay
``goal_delay_s`` is the time the flight ends behind a straight flight along that course
at the initial horizontal ground speed: ``t_end - along_end / v0``, with ``along_end``
the progress along the course at the end (the time lost to avoidance, whether or not the
goal was reached; ``None`` without a course or a speed).
"""

from __future__ import annotations

import math

import numpy as np

from ..core.standards import DO365, F3442, NMAC_HORIZONTAL_M, NMAC_VERTICAL_M, WELL_CLEAR, WellClear
from ..guidance.types import Mode, Plane

__all__ = [
    "DO365", "F3442", "NMAC_HORIZONTAL_M", "NMAC_VERTICAL_M", "WELL_CLEAR", "WellClear", "flatten_summary",
    "flight_entry", "intruder_entry", "intruder_figures", "loss_entry", "loss_of_well_clear", "normalized_separation",
    "summarize", "summary_row",
]  # fmt: skip


def normalized_separation(dh_m, dz_m, law: str, safety_radius_m: float, safety_half_height_m: float):
    """``max(d_h / R_p, |d_z| / R_h)`` for the 3D law, ``d_h / R_p`` for the 2D law (arrays or scalars).

    At least 1 exactly when the ownship is outside the safety region (REFERENCE: a single figure
    that works for a cylinder). The one implementation of the concept in the package.
    """
    if law == "3d":
        return np.maximum(np.asarray(dh_m) / safety_radius_m, np.abs(dz_m) / safety_half_height_m)
    return np.asarray(dh_m) / safety_radius_m


def loss_of_well_clear(sx, sy, vx, vy, dz, wc: WellClear) -> np.ndarray:
    """Where well clear ``wc`` is lost (arrays over the samples, relative intruder minus ownship, m and m/s)."""
    sx, sy, vx, vy, dz = (np.asarray(a, dtype=float) for a in (sx, sy, vx, vy, dz))
    s2 = sx * sx + sy * sy
    near = np.abs(dz) <= wc.zthr_m
    inside = s2 <= wc.dmod_m * wc.dmod_m
    if wc.taumod_s is None:
        return near & inside
    sv = sx * vx + sy * vy
    closing = sv < 0.0
    v2 = vx * vx + vy * vy
    with np.errstate(divide="ignore", invalid="ignore"):
        tau_mod = np.where(closing, (wc.dmod_m * wc.dmod_m - s2) / sv, np.inf)
        t_cpa = np.where(closing & (v2 > 0.0), -sv / v2, 0.0)
    hmd = np.hypot(sx + vx * t_cpa, sy + vy * t_cpa)
    soon = closing & (tau_mod >= 0.0) & (tau_mod <= wc.taumod_s) & (hmd <= wc.hmd_star_m)
    return near & (inside | soon)


def _step_weights(t: np.ndarray) -> np.ndarray:
    """Duration each sample's command was in force (the step ending at the sample)."""
    w = np.zeros_like(t)
    w[1:] = np.diff(t)
    return w


def intruder_figures(result, i: int) -> dict:
    """Figures of intruder ``i``: minimum ranges, time of closest approach, separation."""
    return _intruder_figures(result, i)[0]


def loss_entry(name: str, t_first_s: float | None, time_in_s: float) -> dict:
    """``lowc_<name>``, ``t_first_lowc_<name>_s`` and ``time_in_lowc_<name>_s`` of a summary: lost iff there is
    a first time of loss (``None``: never lost). The one place these keys are written."""
    return {
        f"lowc_{name}": t_first_s is not None,
        f"t_first_lowc_{name}_s": t_first_s,
        f"time_in_lowc_{name}_s": time_in_s,
    }


def _loss_figures(name: str, t: np.ndarray, w: np.ndarray, loss: np.ndarray) -> dict:
    """:func:`loss_entry` of a loss mask over the samples ``t`` with step weights ``w``."""
    return loss_entry(name, float(t[np.argmax(loss)]) if loss.any() else None, float(w[loss].sum()))


def _intruder_figures(result, i: int) -> tuple[dict, dict[str, np.ndarray]]:
    """:func:`intruder_figures` and the intruder's loss-of-well-clear masks, by definition name."""
    c = result.columns
    p = result.scenario.guidance
    dx = c[f"int{i}_x_m"] - c["own_x_m"]
    dy = c[f"int{i}_y_m"] - c["own_y_m"]
    dz = c[f"int{i}_z_m"] - c["own_z_m"]
    dh = np.hypot(dx, dy)
    rng = np.hypot(dh, dz)
    norm = normalized_separation(dh, dz, p.law, p.safety_radius_m, p.safety_half_height_m)
    k = int(np.argmin(rng))
    t = c["t_s"]
    w = _step_weights(t)
    # on tracks the law's threat is a track: the evaluation's association says which intruder it followed
    owner = c["threat_intruder"] if "threat_intruder" in c else c["threat"]
    threat = (c["mode"] == Mode.AVOIDANCE) & (owner == i)
    if f"int{i}_track" in c:
        tracked = c[f"int{i}_track"] >= 0
        tracks = sorted({int(v) for v in c[f"int{i}_track"][tracked]})
    else:  # perfect information: known throughout
        tracked = np.ones_like(t, dtype=bool)
        tracks = None
    t_cpa = float(t[k])
    first_track = float(t[np.argmax(tracked)]) if tracked.any() else None
    first_avoid = float(t[np.argmax(threat)]) if threat.any() else None
    vx = c[f"int{i}_vx_mps"] - c["own_vx_mps"]
    vy = c[f"int{i}_vy_mps"] - c["own_vy_mps"]
    losses = {wc.name: loss_of_well_clear(dx, dy, vx, vy, dz, wc) for wc in WELL_CLEAR}
    well_clear = {}
    for name, loss in losses.items():
        well_clear.update(_loss_figures(name, t, w, loss))
    nmac = (dh < NMAC_HORIZONTAL_M) & (np.abs(dz) < NMAC_VERTICAL_M)
    from ..sim.sources import track_errors_at

    figures = intruder_entry(
        result.scenario.intruders[i].name,
        track_errors=track_errors_at(result, i, k),
        min_range_m=float(rng[k]),
        t_cpa_s=t_cpa,
        min_horizontal_range_m=float(dh.min()),
        hmd_m=float(dh[k]),
        vmd_m=float(abs(dz[k])),
        min_normalized_separation=float(norm.min()),
        t_min_normalized_separation_s=float(c["t_s"][int(np.argmin(norm))]),
        time_as_threat_s=float(w[threat].sum()),
        tracks=tracks,
        first_track_time_s=first_track,
        time_tracked_s=float(w[tracked].sum()),
        first_avoidance_time_s=first_avoid,
        nmac=bool(nmac.any()),
        well_clear=well_clear,
    )
    return figures, losses


def intruder_entry(
    name: str,
    *,
    min_range_m: float,
    t_cpa_s: float,
    min_horizontal_range_m: float,
    hmd_m: float,
    vmd_m: float,
    min_normalized_separation: float,
    t_min_normalized_separation_s: float,
    time_as_threat_s: float,
    time_tracked_s: float,
    nmac: bool,
    well_clear: dict,
    first_track_time_s: float | None = 0.0,
    first_avoidance_time_s: float | None = None,
    tracks: list[int] | None = None,
    track_errors: tuple[float | None, float | None] = (None, None),
) -> dict:
    """An intruder's entry of a summary (the module's figures), from the figures a flight measured.

    The one place the entry's keys are written: :func:`summarize` and the compiled campaign path
    (:mod:`pncag_fdm.studies.compiled`) both build it here. ``well_clear`` holds :func:`loss_entry`'
    keys for every definition of :data:`WELL_CLEAR`; ``track_errors`` the track's position and velocity
    errors at the closest approach (``None`` on perfect information); ``first_track_time_s`` is ``0`` on
    perfect information, ``None`` for an intruder never tracked.
    """
    first_avoid = first_avoidance_time_s
    return {
        "name": name,
        "track_position_error_at_cpa_m": track_errors[0],
        "track_velocity_error_at_cpa_mps": track_errors[1],
        "min_range_m": min_range_m,
        "t_cpa_s": t_cpa_s,
        "min_horizontal_range_m": min_horizontal_range_m,
        "vertical_separation_at_cpa_m": vmd_m,
        "hmd_m": hmd_m,
        "vmd_m": vmd_m,
        "min_normalized_separation": min_normalized_separation,
        "t_min_normalized_separation_s": t_min_normalized_separation_s,
        "time_as_threat_s": time_as_threat_s,
        "tracks": tracks,
        "first_track_time_s": first_track_time_s,
        "time_tracked_s": time_tracked_s,
        "time_to_cpa_at_first_track_s": None if first_track_time_s is None else t_cpa_s - first_track_time_s,
        "time_to_cpa_at_first_avoidance_s": None if first_avoid is None else t_cpa_s - first_avoid,
        "nmac": nmac,
        **well_clear,
    }


def flight_entry(
    scenario,
    *,
    model: str,
    end_reason: str,
    flight_time_s: float,
    end_m,
    max_accel_cmd_mps2: float,
    max_accel_cmd_avoidance_mps2: float,
    mode_switches: int,
    time_in_avoidance_s: float,
    time_avoiding_horizontally_s: float,
    time_avoiding_vertically_s: float,
    max_lateral_deviation_m: float,
    max_vertical_deviation_m: float,
    path_length_m: float,
    along_end_m: float | None,
    v0_mps: float,
    intruders: list[dict],
    well_clear: dict,
) -> dict:
    """A flight's summary (the module's figures) from the figures it measured and its intruders' entries
    (:func:`intruder_entry`); ``well_clear`` is the union of the intruders' losses (:func:`loss_entry`).

    The one place the summary's keys are written (see :func:`intruder_entry`). The closest approach is
    that of the intruder of least minimum range; the goal delay is ``flight_time_s - along_end_m / v0_mps``
    (``None`` without a course, ``along_end_m`` ``None``, or without a speed).
    """
    sc = scenario
    goal = sc.ownship.goal_m
    delay = flight_time_s - along_end_m / v0_mps if along_end_m is not None and v0_mps > 0.0 else None
    summary = {
        "scenario": sc.name,
        "model": model,
        "law": sc.guidance.law,
        "safety_radius_m": sc.guidance.safety_radius_m,
        "safety_half_height_m": sc.guidance.safety_half_height_m,
        "origin_lat_deg": sc.origin_lat_deg,
        "origin_lon_deg": sc.origin_lon_deg,
        "goal_m": list(goal),
        "start_m": list(sc.ownship.position_m),
        "end_reason": end_reason,
        "flight_time_s": flight_time_s,
        "reached_goal": end_reason == "goal",
        "goal_miss_m": math.dist(end_m, goal),
        "min_range_m": None,
        "min_horizontal_range_m": None,
        "min_normalized_separation": None,
        "t_cpa_s": None,
        "hmd_m": None,
        "vmd_m": None,
        "nmac": any(p["nmac"] for p in intruders),
        "max_accel_cmd_mps2": max_accel_cmd_mps2,
        "max_accel_cmd_avoidance_mps2": max_accel_cmd_avoidance_mps2,
        "mode_switches": mode_switches,
        "time_in_avoidance_s": time_in_avoidance_s,
        "time_avoiding_horizontally_s": time_avoiding_horizontally_s,
        "time_avoiding_vertically_s": time_avoiding_vertically_s,
        "max_lateral_deviation_m": max_lateral_deviation_m,
        "max_vertical_deviation_m": max_vertical_deviation_m,
        "path_length_m": path_length_m,
        "goal_delay_s": delay,
        "intruders": intruders,
    }
    if intruders:
        closest = min(intruders, key=lambda p: p["min_range_m"])
        summary["min_range_m"] = closest["min_range_m"]
        summary["t_cpa_s"] = closest["t_cpa_s"]
        summary["hmd_m"], summary["vmd_m"] = closest["hmd_m"], closest["vmd_m"]
        summary["min_horizontal_range_m"] = min(p["min_horizontal_range_m"] for p in intruders)
        summary["min_normalized_separation"] = min(p["min_normalized_separation"] for p in intruders)
    summary.update(well_clear)
    return summary


def summarize(result) -> dict:
    """The summary of one run, as written to ``summary.json``."""
    c = result.columns
    sc = result.scenario
    t = c["t_s"]
    w = _step_weights(t)
    avoid = c["mode"] == Mode.AVOIDANCE
    a_cmd = np.sqrt(c["a_cmd_x_mps2"] ** 2 + c["a_cmd_y_mps2"] ** 2 + c["a_cmd_z_mps2"] ** 2)
    flown = [_intruder_figures(result, i) for i in range(len(sc.intruders))]
    per = [f for f, _ in flown]
    x0, y0, z0 = sc.ownship.position_m
    gx, gy, gz = sc.ownship.goal_m
    lx, ly = gx - x0, gy - y0
    length = math.hypot(lx, ly)
    ex, ey = c["own_x_m"] - x0, c["own_y_m"] - y0
    if length > 0.0:
        along = (ex * lx + ey * ly) / length
        lateral = (lx * ey - ly * ex) / length
        frac = np.clip(along / length, 0.0, 1.0)
    else:
        along = None
        lateral = np.hypot(ex, ey)
        frac = np.zeros_like(t)
    vertical = c["own_z_m"] - (z0 + frac * (gz - z0))
    modes = c["mode"][1:] if len(t) > 1 else c["mode"]
    path = float(np.sum(np.sqrt(np.diff(c["own_x_m"]) ** 2 + np.diff(c["own_y_m"]) ** 2 + np.diff(c["own_z_m"]) ** 2)))
    well_clear = {}
    for wc in WELL_CLEAR:  # with any intruder: the union of the losses
        loss = np.zeros(len(t), dtype=bool)
        for _, losses in flown:
            loss |= losses[wc.name]
        well_clear.update(_loss_figures(wc.name, t, w, loss))
    summary = flight_entry(
        sc,
        model=result.model,
        end_reason=result.end_reason,
        flight_time_s=float(t[-1]),
        end_m=(c["own_x_m"][-1], c["own_y_m"][-1], c["own_z_m"][-1]),
        max_accel_cmd_mps2=float(a_cmd.max()),
        max_accel_cmd_avoidance_mps2=float(a_cmd[avoid].max()) if avoid.any() else 0.0,
        mode_switches=int(np.count_nonzero(np.diff(modes))),
        time_in_avoidance_s=float(w[avoid].sum()),
        time_avoiding_horizontally_s=float(w[avoid & (c["plane"] == Plane.HORIZONTAL)].sum()),
        time_avoiding_vertically_s=float(w[avoid & (c["plane"] == Plane.VERTICAL)].sum()),
        max_lateral_deviation_m=float(np.abs(lateral).max()),
        max_vertical_deviation_m=float(np.abs(vertical).max()),
        path_length_m=path,
        along_end_m=None if along is None else float(along[-1]),
        v0_mps=math.hypot(c["own_vx_mps"][0], c["own_vy_mps"][0]),
        intruders=per,
        well_clear=well_clear,
    )
    summary.update(result.info)
    return summary


#: the value types :func:`flatten_summary` keeps as they are (exactly these types, not subclasses)
_PLAIN = frozenset((float, int, bool, str, type(None)))


def flatten_summary(summary: dict) -> dict:
    """A nested summary as one flat row of scalars (``str``, ``int``, ``float``, ``bool`` or ``None``).

    A vector ``key = [x, y, z]`` becomes ``key_x``, ``key_y``, ``key_z``; intruder ``i``'s figures
    become ``int{i}_<figure>``; an intruder's ``tracks`` (a list of slots, of any length, three
    included) becomes a string of them joined by ``;``; ``n_intruders`` counts the intruders. The
    campaigns store one such row per flight.
    """
    row: dict = {}

    def put(key, value):
        if type(value) in _PLAIN:  # the common case first: a scalar, kept as it is
            row[key] = value
            return
        if isinstance(value, dict):
            raise TypeError(f"nested table under {key!r}")
        if isinstance(value, list | tuple):
            vector = len(value) == 3 and all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
            if vector and not key.endswith("_tracks"):
                for axis, v in zip("xyz", value, strict=True):
                    row[f"{key}_{axis}"] = float(v)
            else:
                row[key] = ";".join(str(v) for v in value)
        else:
            row[key] = value

    for key, value in summary.items():
        if key == "intruders":
            row["n_intruders"] = len(value)
            for i, figures in enumerate(value):
                for k, v in figures.items():
                    put(f"int{i}_{k}", v)
        else:
            put(key, value)
    return row


def summary_row(result) -> dict:
    """:func:`summarize` as one flat row of scalars (:func:`flatten_summary`)."""
    return flatten_summary(summarize(result))
