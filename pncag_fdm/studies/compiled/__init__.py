"""Compiled point-mass flights for campaigns: one ownship, one intruder, perfect information, flown and
scored in one loop.

A campaign on the point-mass model flies the same small problem 10^5 times. :func:`fly` flies such a
flight in a loop compiled by numba and returns the row :func:`pncag_fdm.evaluation.metrics.summary_row`
gives for :func:`pncag_fdm.sim.loop.run` on the same scenario, computed in the same loop with no
trajectory kept. Two kernels:

* :mod:`.pncag2d`: the 2D law (:class:`pncag_fdm.guidance.law.PNCAG`, 2D) and the unequipped ownship of a
  2D, level start, on the point mass's level turns;
* :mod:`.baseline`: the 3D law (:class:`pncag_fdm.guidance.law.PNCAG` with ``law = "3d"``, its command
  from :mod:`.pncag3d`), MVP (:class:`pncag_fdm.guidance.mvp.MVP`, 2D and 3D, each of its options) and the
  unequipped ownship with the 3D law's vertical navigation, on every integrator of
  :class:`pncag_fdm.dynamics.point_mass.PointMass`;

and :mod:`.common`, what they share (the output's layout, the float functions that give CPython's results
to the bit, the exact minima).

Why numba: the laws are scalar control flow (mode switching, the avoidance side, the escape inside the
circle, the plane of a resolution, the arc or the straight step of the model) that numpy over a batch of
encounters would have to mask at every one of 20,000 steps; compiled, the loop keeps the shape of the
scalar code it mirrors and runs at the speed of C on one core, and a campaign spreads its encounters over
processes.

Each kernel is a second implementation of its law, the model, the simulation loop and the metrics
(:mod:`pncag_fdm.evaluation.metrics`). It mirrors them operation for operation, and
``tests/studies/test_compiled.py`` and ``test_compiled_baseline.py`` fly a thousand random encounters per
law both ways and demand the same summaries to 1e-9. What they do not cover (:func:`unsupported` says why
for a scenario: tracked intruders, several intruders) flies on the scalar path.
"""

from __future__ import annotations

import math

import numpy as np

from ...core.randomness import RunSeeds
from . import aware, pncag2d
from . import baseline as baseline_kernel
from .common import LINE, LINE_AT, N_OUT, OUT, STRAIGHT, TABLE, TURNING, WC, sample_times
from .pncag2d import PARAMS
from .tracked import MAX_SLOTS, CompiledRadarSource, empty_arrays

__all__ = ["fly", "fly_laws", "unsupported"]


def unsupported(scenario, avoidance: str, sensor: str | None) -> str | None:
    """Why ``scenario`` cannot be flown by :func:`fly` (``None``: it can)."""
    from ...sim.sources import sensor_suite

    return _unsupported(scenario, avoidance, sensor_suite(scenario, sensor))


def _unsupported(scenario, avoidance: str, suite) -> str | None:
    """:func:`unsupported` with the run's sensor suite (``None``: perfect information) already made."""
    from ...scenarios.intruders import Intruder, TrajectoryIntruder

    g = scenario.guidance
    if avoidance not in ("none", "pncag", "mvp"):
        return f"avoidance {avoidance!r}"
    if suite is not None:
        from .tracked import supported

        why = supported(suite, scenario.tracker, scenario)
        if why is not None:
            return f"tracked intruders: {why}"
    if len(scenario.intruders) != 1:
        return "not one intruder"
    if not isinstance(scenario.intruders[0], Intruder | TrajectoryIntruder):
        return "an intruder of another kind"
    if scenario.ownship.speed_mps <= 0.0:
        return "a resting ownship"
    if avoidance == "pncag" and g.law == "2d" and scenario.ownship.gamma_rad != 0.0:
        return "a climbing ownship with the 2D law"
    return None


def fly(scenario, avoidance: str, *, seed: int = 0, spawn_key: tuple[int, ...] = (), sensor: str = "truth") -> dict:
    """The summary row of ``scenario`` flown on the point-mass model with ``avoidance`` (see the module).

    ``sensor`` is the information (``"truth"``, or ``None`` for the scenario's own ``[sensors]``); on tracks
    only the unequipped flight is compiled (:func:`unsupported`). ``seed`` and ``spawn_key`` are the run's, as
    :func:`pncag_fdm.sim.loop.run` takes them (the radar draws from their stream; perfect information draws
    no random number).
    """
    return fly_laws(scenario, (avoidance,), seed=seed, spawn_key=spawn_key, sensor=sensor)[0]


def fly_laws(scenario, laws, *, seed: int = 0, spawn_key: tuple[int, ...] = (), sensor: str = "truth") -> list[dict]:
    """:func:`fly` for each of ``laws`` on the same scenario (the intruder's track evaluated once)."""
    from ...evaluation.metrics import flatten_summary
    from ...scenarios.intruders import Intruder
    from ...sim.sources import sensor_suite

    suite = sensor_suite(scenario, sensor)
    for avoidance in laws:
        why = _unsupported(scenario, avoidance, suite)
        if why is not None:
            raise ValueError(f"the compiled point-mass path does not fly {why}")
    g = scenario.guidance
    own = scenario.ownship
    dt = float(scenario.dt_s)
    per_update = max(1, round(1.0 / (scenario.rate_hz * dt)))
    total = math.ceil(scenario.duration_s / dt - 1e-9)
    t = sample_times(dt, np.int64(total))  # sequential sums: the model's t += dt, to the bit
    intr = scenario.intruders[0]
    if isinstance(intr, Intruder) and intr.turn_rate_rad_s == 0.0:
        # straight: the kernel computes Intruder.track's p + t v itself, the same operations
        line = np.array([STRAIGHT, *intr.position_m, *intr.velocity_mps, 0.0])
        ip = iv = np.empty((0, 3))
    else:
        line = np.zeros(len(LINE))
        line[LINE_AT.kind] = TABLE
        if isinstance(intr, Intruder):  # turning
            line[:] = (TURNING, *intr.position_m, intr.speed_mps, intr.psi_rad, intr.gamma_rad, intr.turn_rate_rad_s)
        ip, iv = (np.ascontiguousarray(a) for a in intr.track(t))

    def source(law: str) -> tuple:
        """The kernels' arguments of the information and the law's memory: on tracks the radar source's arrays
        and generator, the law's memory and the record of the association; on perfect information no
        generator, empty arrays (never read)."""
        if suite is None:
            return empty_arrays(), None, np.empty(0), np.empty((0, 9))
        src = CompiledRadarSource(scenario, suite, scenario.tracker, RunSeeds(seed, tuple(spawn_key)))
        arrays = src.arrays()
        mem = aware.mvp_memory() if law == "mvp" else aware.memory(MAX_SLOTS)
        return arrays[:-1], arrays[-1], mem, np.full((total // per_update + 2, 9), np.nan)

    def finish(o: dict, rec: np.ndarray) -> dict:
        if suite is not None:
            rec = rec[np.isfinite(rec[:, 0])]
            o["tracked"] = _tracked_figures(scenario, t, o, rec[:, 0], rec[:, 1].astype(np.int64),
                                            rec[:, 2].astype(np.int64), rec[:, 3:9])  # fmt: skip
        return o

    def kernel(avoidance: str, probe: bool) -> dict:
        values = {
            "dt": dt, "total": float(total), "per_update": float(per_update),
            "x": own.position_m[0], "y": own.position_m[1], "z": own.position_m[2],
            "speed": own.speed_mps, "psi": own.psi_rad,
            "wind_x": scenario.wind_mps[0], "wind_y": scenario.wind_mps[1], "wind_z": scenario.wind_mps[2],
            "goal_x": own.goal_m[0], "goal_y": own.goal_m[1], "goal_z": own.goal_m[2],
            "goal_radius": scenario.goal_radius_m, "equipped": 1.0 if avoidance == "pncag" else 0.0,
            "navigation_constant": g.navigation_constant, "safety_radius": g.safety_radius_m,
            "navigation_gain": g.navigation_gain, "tie_tolerance": g.tie_tolerance_rad, "lookahead": g.lookahead_s,
            "max_accel": g.max_accel_mps2, "probe": 1.0 if probe else 0.0,
            "protected_radius": g.protected_radius_m, "horizon": g.horizon_s,
            "one_sided": float(g.one_sided_untracked),
        }  # fmt: skip
        params = np.array([values[name] for name in PARAMS], dtype=float)
        arrays, rng, mem, rec = source(avoidance)
        up = aware.uncertainty_params(g.uncertainty, g.threat_coast_s, g.preempt_ratio)
        out = pncag2d.kernel(params, t, ip, iv, line, WC, up, aware.law_params(g), mem, arrays, rng, rec)
        return finish({name: float(out[i]) for i, name in enumerate(OUT)}, rec)

    def baseline(avoidance: str) -> dict:
        params = baseline_kernel.baseline_params(scenario, avoidance, dt, total, per_update)
        arrays, rng, mem, rec = source(avoidance)
        m = scenario.mvp
        if avoidance == "mvp":
            up = aware.uncertainty_params(m.uncertainty, m.threat_coast_s)
        else:
            up = aware.uncertainty_params(g.uncertainty, g.threat_coast_s, g.preempt_ratio)
        out = baseline_kernel.kernel(params, t, ip, iv, line, WC, up, aware.law_params(g), aware.mvp_params(m), mem,
                                     arrays, rng, rec)  # fmt: skip
        o = {name: float(out[i]) for i, name in enumerate(OUT)}
        o["time_h"], o["time_v"] = float(out[N_OUT]), float(out[N_OUT + 1])
        return finish(o, rec)

    # the 2D law's kernel flies the unequipped ownship of a 2D, level start (and asks there whether the law
    # would avoid); the baseline kernel flies MVP and every other unequipped flight
    level_2d = g.law == "2d" and own.gamma_rad == 0.0
    flown: dict[str, dict] = {}
    # on tracks the 2D kernel flies the law on the source's slots, so the unequipped flight flies the baseline's
    level_2d_none = level_2d and suite is None
    if "none" in laws:
        # the unequipped flight also asks, at every update, whether the law would leave navigation there:
        # if it never would, the equipped flight is this flight, to the bit (the same commands from the
        # same states), and is not flown again
        if level_2d_none:
            flown["none"] = kernel("none", "pncag" in laws)
            if "pncag" in laws and flown["none"]["triggered"] == 0.0:
                flown["pncag"] = flown["none"]
        else:
            flown["none"] = baseline("none")
    rows = []
    for avoidance in laws:
        if avoidance in flown:
            o = flown[avoidance]
        else:  # the 2D law on a level start flies its own kernel (unsupported() refuses it climbing)
            o = baseline(avoidance) if (avoidance == "mvp" or not level_2d) else kernel(avoidance, False)
        summary = _summary(scenario, avoidance, o)
        summary.update(information="truth" if suite is None else suite.source, seed=int(seed),
                       spawn_key=[int(k) for k in spawn_key])  # fmt: skip
        rows.append(flatten_summary(summary))
    return rows


def _tracked_figures(scenario, t, o: dict, rec_t, starts, slots, est) -> dict:
    """The alerting figures of a flight on tracks (:func:`pncag_fdm.evaluation.metrics.intruder_figures`'):
    from the evaluation's association at each guidance update (its time ``rec_t``, its sample ``starts``, the
    associated slot, -1 for none, and that slot's estimate), each update's slot held over its samples, and the
    track's errors at the closest approach.

    Reckoned per update, not per sample: sample 0 and the samples after an update's own, up to the next
    update's, hold that update's view, so the time tracked is the sum over the tracked updates of the time
    their samples span (``intruder_figures`` sums the same steps one by one: equal to rounding)."""
    horizontal = scenario.guidance.law == "2d"
    n = int(o["samples"])
    ts = t[:n]
    # update u holds the samples in (starts[u], starts[u + 1]] (update 0 sample 0 too), within the flight
    first = np.minimum(starts, n - 1)
    last = np.empty_like(first)
    last[:-1], last[-1:] = first[1:], n - 1
    holds = last > first
    holds[:1] = True  # update 0 holds sample 0 (the kernels' first update is there)
    tracked = holds & (slots >= 0)
    spans = ts[last[tracked]] - ts[first[tracked]]
    k = int(np.argmax(ts == o["t_cpa"]))
    errors: tuple[float | None, float | None] = (None, None)
    u = max(int(np.searchsorted(starts, k, side="left")) - 1, 0)
    if slots[u] >= 0:
        truth_p, truth_v = scenario.intruders[0].track(ts[k : k + 1])
        e = est[u].copy()
        e[:3] += e[3:] * (ts[k] - rec_t[u])
        ep = [float(e[q] - truth_p[0, q]) for q in range(3)]
        ev = [float(e[3 + q] - truth_v[0, q]) for q in range(3)]
        if all(math.isfinite(v) for v in ep + ev):
            if horizontal:
                ep[2] = ev[2] = 0.0
            errors = (math.sqrt(sum(x * x for x in ep)), math.sqrt(sum(x * x for x in ev)))
    first_track = None
    if tracked.any():
        u0 = int(np.argmax(tracked))
        first_track = float(ts[0 if u0 == 0 else first[u0] + 1])
    return {
        "tracks": np.flatnonzero(np.bincount(slots[tracked])).tolist(),  # the slots tracked, in order
        "first_track_time_s": first_track,
        "time_tracked_s": float(spans.sum()),
        "track_errors": errors,
    }


def _opt(x: float) -> float | None:
    return None if math.isnan(x) else x


def _summary(scenario, avoidance: str, o: dict) -> dict:
    """The nested summary of :func:`pncag_fdm.evaluation.metrics.summarize`, from the kernel's figures, built
    by the same functions (:func:`~pncag_fdm.evaluation.metrics.intruder_entry`,
    :func:`~pncag_fdm.evaluation.metrics.flight_entry`)."""
    from ...evaluation.metrics import flight_entry, intruder_entry, loss_entry

    t_cpa = o["t_cpa"]
    well_clear = {}
    for name in ("do365", "f3442"):  # the first time of a loss is NaN where there was none
        well_clear.update(loss_entry(name, _opt(o[f"t_first_{name}"]), o[f"time_{name}"]))
    per = intruder_entry(
        scenario.intruders[0].name,
        min_range_m=o["min_range"],
        t_cpa_s=t_cpa,
        min_horizontal_range_m=o["min_dh"],
        hmd_m=o["hmd"],
        vmd_m=o["vmd"],
        min_normalized_separation=o["min_norm"],
        t_min_normalized_separation_s=o["t_min_norm"],
        time_as_threat_s=o["time_avoid"],
        first_avoidance_time_s=_opt(o["t_first_avoid"]),
        **{"time_tracked_s": o["time_total"], **o.get("tracked", {})},  # on tracks: the time it had one
        nmac=o["nmac"] > 0.0,
        well_clear=well_clear,
    )
    end = "goal" if o["goal"] > 0.0 else "duration"
    summary = flight_entry(
        scenario,
        model="point-mass",
        end_reason=end,
        flight_time_s=o["t_end"],
        end_m=(o["x_end"], o["y_end"], o["z_end"]),
        max_accel_cmd_mps2=o["max_a"],
        max_accel_cmd_avoidance_mps2=o["max_a_avoid"],
        mode_switches=int(o["switches"]),
        time_in_avoidance_s=o["time_avoid"],
        # the 2D law avoids in the horizontal plane only; the baseline kernel counts both
        time_avoiding_horizontally_s=o.get("time_h", o["time_avoid"]),
        time_avoiding_vertically_s=o.get("time_v", 0.0),
        max_lateral_deviation_m=o["max_lat"],
        max_vertical_deviation_m=o["max_vert"],
        path_length_m=o["path"],
        along_end_m=_opt(o["along_end"]),  # NaN without a course
        v0_mps=o["v0"],
        intruders=[per],
        well_clear=well_clear,  # one intruder: the union of the losses is its own
    )
    summary["avoidance"] = avoidance
    return summary
