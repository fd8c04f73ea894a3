"""Dense traffic: the standard stress cases of the ATM literature, each aircraft flying its own law.

* :func:`superconflict`: ``N`` aircraft equally spaced on a circle, all bound through its centre to the
  opposite point at the same speed and altitude, so that every pair meets at the centre at once.
* :func:`random_traffic`: a square airspace at a given density (aircraft per 10,000 km^2): aircraft start
  at random points inside it bound for random points on its edge, and more enter at its edge (random points,
  bound for a random point on another side) at the rate that holds the density, a Poisson stream over the
  run (each entry at least two safety radii from every aircraft then in the sky on its straight course).

:func:`fly_traffic` flies a sky with its laws and again with every flyer unequipped, and
:func:`traffic_summary` gives the figures of :mod:`pncag_fdm.evaluation.traffic` for both: pairs, losses of
separation, NMACs, losses of DO-365 well clear, the minimum range, conflicts, the domino effect (pairs in
conflict only with the laws on) and the extra path. :func:`write_traffic` writes ``summary.json``,
``trajectory.csv`` and ``tracks.png``.

Every aircraft sees the others' true states (perfect information) and flies the point-mass model; the laws'
updates are compiled by default (:mod:`pncag_fdm.studies.compiled.steps`: the scalar laws' commands to the
bit, about 4 us an update instead of the law's Python).
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..core.randomness import RunSeeds
from ..evaluation.traffic import CONFLICT_LOOKAHEAD_S, conflict_pairs, pair_figures, path_figures
from ..guidance.law import PNCAGParams
from ..guidance.mvp import MVPParams
from ..guidance.registry import law_for
from ..sim.traffic import Flyer, Sky, TrafficResult, simulate_traffic

__all__ = [
    "DEFAULTS", "fly_traffic", "random_traffic", "superconflict", "traffic_laws", "traffic_summary", "write_traffic",
]  # fmt: skip

#: the defaults of the traffic commands: a 50 km circle, 150 m/s at 5490 m, the paper's R_p of 1 km, a
#: 100 km square, an hour of random traffic; integration step and guidance rate
DEFAULTS = {
    "radius_m": 50_000.0,
    "speed_mps": 150.0,
    "altitude_m": 5490.0,
    "safety_radius_m": 1000.0,
    "side_m": 100_000.0,
    "duration_s": 3600.0,
    "dt_s": 0.1,
    "rate_hz": 10.0,
    "goal_radius_m": 500.0,
}
#: aircraft per 10,000 km^2 is per this many square metres
DENSITY_AREA_M2 = 1e10


def _params(safety_radius_m: float) -> tuple[PNCAGParams, MVPParams]:
    """The 2D law's parameters with the paper's region of ``safety_radius_m``, and MVP's on the same zone."""
    return PNCAGParams(law="2d", safety_radius_m=safety_radius_m), MVPParams(safety_radius_m=safety_radius_m)


def _positive(name: str, v: float) -> float:
    if not (math.isfinite(v) and v > 0.0):
        raise ValueError(f"{name} must be a positive finite number, got {v!r}")
    return float(v)


def superconflict(
    aircraft: int,
    avoidance: str = "pncag",
    *,
    radius_m: float = DEFAULTS["radius_m"],
    speed_mps: float = DEFAULTS["speed_mps"],
    altitude_m: float = DEFAULTS["altitude_m"],
    safety_radius_m: float = DEFAULTS["safety_radius_m"],
    dt_s: float = DEFAULTS["dt_s"],
    rate_hz: float = DEFAULTS["rate_hz"],
    along_track: str = "fly",
) -> Sky:
    """The super-conflict (see the module): aircraft ``k`` at the angle ``2 pi k / N`` from east on the circle,
    bound for the opposite point; flown for twice the crossing time."""
    if isinstance(aircraft, bool) or not isinstance(aircraft, int) or aircraft < 2:
        raise ValueError(f"aircraft must be an integer of at least 2, got {aircraft!r}")
    r, v = _positive("radius_m", radius_m), _positive("speed_mps", speed_mps)
    _positive("safety_radius_m", safety_radius_m)
    flyers = []
    for k in range(aircraft):
        th = 2.0 * math.pi * k / aircraft
        c, s = math.cos(th), math.sin(th)
        flyers.append(Flyer(f"ac{k:03d}", (r * c, r * s, altitude_m), v, th + math.pi if th < math.pi else th - math.pi,
                            (-r * c, -r * s, altitude_m), avoidance))  # fmt: skip
    g, m = _params(safety_radius_m)
    return Sky(tuple(flyers), g, m, dt_s=dt_s, rate_hz=rate_hz, duration_s=2.0 * (2.0 * r / v),
               goal_radius_m=DEFAULTS["goal_radius_m"], along_track=along_track)  # fmt: skip


def _edge_point(rng, side: float, not_side: int | None = None) -> tuple[int, np.ndarray]:
    """A uniform point on the square's edge ``[0, side]^2`` (its side index 0..3: south, east, north, west),
    on another side than ``not_side``."""
    while True:
        k = int(rng.integers(4))
        if k != not_side:
            break
    u = float(rng.uniform(0.0, side))
    return k, np.array([(u, 0.0), (side, u), (u, side), (0.0, u)][k])


def random_traffic(
    density: float,
    duration_s: float = DEFAULTS["duration_s"],
    avoidance: str = "pncag",
    *,
    seed: int = 0,
    side_m: float = DEFAULTS["side_m"],
    speed_mps: float = DEFAULTS["speed_mps"],
    altitude_m: float = DEFAULTS["altitude_m"],
    safety_radius_m: float = DEFAULTS["safety_radius_m"],
    dt_s: float = DEFAULTS["dt_s"],
    rate_hz: float = DEFAULTS["rate_hz"],
    along_track: str = "fly",
) -> Sky:
    """Random traffic (see the module) at ``density`` aircraft per 10,000 km^2 in a square of ``side_m`` (its
    south-west corner at the origin), drawn from the stream ``traffic`` of ``seed``."""
    d = _positive("density", density)
    side, v, dur = _positive("side_m", side_m), _positive("speed_mps", speed_mps), _positive("duration_s", duration_s)
    _positive("safety_radius_m", safety_radius_m)
    rng = np.random.default_rng(RunSeeds(seed).sequence("traffic"))
    mean_count = d * side * side / DENSITY_AREA_M2
    n0 = max(1, round(mean_count))
    chords = []
    for _ in range(2000):  # the mean crossing of an entering aircraft, for the entry rate that holds the density
        k, a = _edge_point(rng, side)
        chords.append(float(np.linalg.norm(_edge_point(rng, side, k)[1] - a)))
    rate = mean_count * v / float(np.mean(chords))  # entries per second: N = rate * E[crossing time]
    legs: list[tuple[float, np.ndarray, np.ndarray]] = []  # (entry time, start, goal)

    def clear(t: float, start: np.ndarray) -> bool:
        """Whether ``start`` is two safety radii from every aircraft in the sky at ``t`` on its straight course."""
        for t0, a, b in legs:
            length = float(np.linalg.norm(b - a))
            flown = (t - t0) * v
            if (
                0.0 <= flown <= length
                and np.linalg.norm(a + (b - a) * (flown / length) - start) < 2.0 * safety_radius_m
            ):
                return False
        return True

    for _ in range(n0):
        for _ in range(1000):
            start = rng.uniform(0.0, side, size=2)
            goal = _edge_point(rng, side)[1]
            if np.linalg.norm(goal - start) > 4.0 * safety_radius_m and clear(0.0, start):
                break
        legs.append((0.0, start, goal))
    t = float(rng.exponential(1.0 / rate))
    while t < dur:
        for _ in range(1000):
            k, start = _edge_point(rng, side)
            goal = _edge_point(rng, side, k)[1]
            if np.linalg.norm(goal - start) > 4.0 * safety_radius_m and clear(t, start):
                break
        legs.append((t, start, goal))
        t += float(rng.exponential(1.0 / rate))
    flyers = tuple(
        Flyer(f"ac{i:04d}", (a[0], a[1], altitude_m), v, math.atan2(b[1] - a[1], b[0] - a[0]), (b[0], b[1], altitude_m),
              avoidance, start_s=t0)
        for i, (t0, a, b) in enumerate(legs)
    )  # fmt: skip
    g, m = _params(safety_radius_m)
    return Sky(
        flyers,
        g,
        m,
        dt_s=dt_s,
        rate_hz=rate_hz,
        duration_s=dur,
        goal_radius_m=DEFAULTS["goal_radius_m"],
        along_track=along_track,
    )


def traffic_laws(sky: Sky, compiled: bool = True) -> list:
    """The flyers' laws: each its ``avoidance`` with the sky's parameters, PNCAG's and MVP's updates compiled
    (:class:`~pncag_fdm.studies.compiled.steps.CompiledPNCAG`, ``CompiledMVP``) unless ``compiled`` is false; MVP's
    only in a sky of at most 17 aircraft (the compiled MVP's room for active conflicts, 16)."""
    laws = [law_for(a.avoidance, sky.guidance, sky.mvp, a.goal_m) for a in sky.flyers]
    if not compiled:
        return laws
    from ..guidance.law import PNCAG
    from ..guidance.mvp import MVP
    from .compiled.steps import CompiledMVP, CompiledPNCAG
    from .compiled.tracked import MAX_SLOTS

    others = len(sky.flyers) + len(sky.paths) - 1
    if others > MAX_SLOTS:
        raise ValueError(f"the compiled laws see at most {MAX_SLOTS} other aircraft, this sky has {others + 1} "
                         "(fly the laws' Python updates: compiled = False, --scalar)")  # fmt: skip

    from .compiled.aware import MAX_CONFLICTS

    # the compiled MVP holds at most MAX_CONFLICTS active conflicts: in a sky of more aircraft, MVP flies its Python
    # update (the same commands)
    mvp_fits = others <= MAX_CONFLICTS
    return [CompiledPNCAG(w) if isinstance(w, PNCAG) else CompiledMVP(w) if isinstance(w, MVP) and mvp_fits else w
            for w in laws]  # fmt: skip


def fly_traffic(sky: Sky, *, compiled: bool = True) -> tuple[TrafficResult, TrafficResult]:
    """``sky`` flown with its laws, and with every flyer unequipped (the reference of the domino effect and of the
    extra path)."""
    bare = replace(sky, flyers=tuple(replace(a, avoidance="none") for a in sky.flyers))
    return simulate_traffic(sky, traffic_laws(sky, compiled)), simulate_traffic(bare, traffic_laws(bare, compiled))


def _pair_names(mask: np.ndarray, names: list[str]) -> list[list[str]]:
    return [[names[i], names[j]] for i, j in zip(*np.nonzero(mask), strict=True)]


def traffic_summary(result: TrafficResult, unequipped: TrafficResult, *,
                    lookahead_s: float = CONFLICT_LOOKAHEAD_S) -> dict:  # fmt: skip
    """The run's figures (:mod:`pncag_fdm.evaluation.traffic`), with its laws and unequipped: counts of pairs
    at the top, the pairs by name and each flyer's figures below."""
    sky = result.sky
    names = sky.names
    out: dict = {}
    for key, res in (("equipped", result), ("unequipped", unequipped)):
        pf = pair_figures(res)
        conflicts = conflict_pairs(res, lookahead_s)
        v = res.states[:, : len(sky.flyers), 3:]
        speed = np.sqrt((v * v).sum(axis=2))
        out[key] = {"pf": pf, "conflicts": conflicts, "paths": path_figures(res),
                    "max_speed": float(np.nanmax(speed)) if np.isfinite(speed).any() else None}  # fmt: skip
    eq, un = out["equipped"], out["unequipped"]
    domino = eq["conflicts"] & ~un["conflicts"]
    laws = sorted({a.avoidance for a in sky.flyers})
    flyers = []
    for i, a in enumerate(sky.flyers):
        c = result.commands[:, i]
        live = np.isfinite(c[:, 0])
        avoid = live & (c[:, 0] > 0)
        flyers.append({
            "name": a.name, "avoidance": a.avoidance, "end_reason": result.end_reasons[i],
            "entered_s": a.start_s, "flown_m": eq["paths"]["flown_m"][i], "progress_m": eq["paths"]["progress_m"][i],
            "time_in_sky_s": eq["paths"]["time_s"][i],
            "time_in_avoidance_s": float(avoid.sum() / sky.rate_hz),
            "max_accel_cmd_mps2": float(np.hypot(c[live, 4], c[live, 5]).max()) if live.any() else None,
        })  # fmt: skip

    def counts(o: dict) -> dict:
        pf = o["pf"]
        return {
            "los_pairs": int(pf["los"].sum()), "nmac_pairs": int(pf["nmac"].sum()),
            "lowc_do365_pairs": int(pf["lowc"].sum()), "min_pair_range_m": pf["min_pair_range_m"],
            "min_normalized_separation": pf["min_normalized_separation"], "conflict_pairs": int(o["conflicts"].sum()),
            "extra_path_fraction": o["paths"]["extra_path_fraction"],
            "extra_time_fraction": o["paths"]["extra_time_fraction"],
            "reached_goal": int(sum(o["paths"]["reached"])),
            "max_ground_speed_mps": o["max_speed"],
        }  # fmt: skip

    summary = {
        "aircraft": len(names),
        "flyers": len(sky.flyers),
        "avoidance": laws[0] if len(laws) == 1 else laws,
        "pairs": eq["pf"]["pairs"],
        **counts(eq),
        "domino_pairs": int(domino.sum()),
        # the flyers that reach their goal unequipped and not with the laws (in the run's time)
        "goal_lost": sum(b and not a for a, b in zip(eq["paths"]["reached"], un["paths"]["reached"], strict=True)),
        "unequipped": {"pairs": un["pf"]["pairs"], **counts(un)},
        "conflict_lookahead_s": lookahead_s,
        "safety_radius_m": sky.guidance.safety_radius_m,
        "duration_s": sky.duration_s,
        "dt_s": sky.dt_s,
        "rate_hz": sky.rate_hz,
        "along_track": sky.along_track,
        "information": "truth",
        "model": "point-mass",
        "los": _pair_names(eq["pf"]["los"], names),
        "nmac": _pair_names(eq["pf"]["nmac"], names),
        "domino": _pair_names(domino, names),
        "aircraft_figures": flyers,
    }
    return summary


def _trajectory_csv(path: Path, result: TrafficResult, every_s: float = 1.0) -> None:
    """The flyers' samples every ``every_s`` (and each one's last), long format: time, name, state, mode."""
    stride = max(1, round(every_s / result.sky.dt_s))
    per = result.sky.steps_per_update
    names = result.sky.names
    lines = ["t_s,aircraft,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,mode"]
    for i in range(len(names)):
        x = result.states[:, i]
        keep = np.flatnonzero(np.isfinite(x[:, 0]))
        if len(keep) == 0:
            continue
        idx = keep[(keep % stride) == 0]
        if len(idx) == 0 or idx[-1] != keep[-1]:
            idx = np.append(idx, keep[-1])
        for s in idx:
            u = min(s // per, len(result.update_samples) - 1)
            mode = result.commands[u, i, 0] if i < len(result.sky.flyers) else math.nan
            m = "" if not math.isfinite(mode) else str(int(mode))
            lines.append(f"{result.t_s[s]:.6g},{names[i]}," + ",".join(f"{q:.6f}" for q in x[s]) + f",{m}")
    path.write_text("\n".join(lines) + "\n")


def write_traffic(out, result: TrafficResult, unequipped: TrafficResult, summary: dict, *, title: str = "",
                  figures: bool = True) -> list[Path]:  # fmt: skip
    """Write ``out/summary.json``, ``out/trajectory.csv`` (the flyers every second) and, with matplotlib and
    ``figures``, ``out/tracks.png``, all or none; returns the files written."""
    from ..outputs.runio import write_folder, write_json

    drawn: list[str] = []

    def write(folder: Path) -> None:
        write_json(folder / "summary.json", summary)
        _trajectory_csv(folder / "trajectory.csv", result)
        if figures:
            try:
                from ..outputs.plotting.traffic import make_traffic_figures
            except ImportError:  # matplotlib is an extra
                return
            for name, fig in make_traffic_figures(result, unequipped, title=title).items():
                fig.savefig(folder / f"{name}.png", dpi=100, format="png")
                drawn.append(name)

    write_folder(out, write, what="--out")
    out = Path(out)
    return [out / "summary.json", out / "trajectory.csv", *(out / f"{n}.png" for n in drawn)]
