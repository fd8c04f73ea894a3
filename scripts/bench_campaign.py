"""Campaign speed: the compiled point-mass path against the scalar one, per law and sensor, and JSBSim per worker.

The setting: dt 0.01 s, guidance at 20 Hz, 200 s encounters (parametric: straight intruders, t_cpa 140 s
and 60 s after it). Each case flies its law and the unequipped ownship on the same encounters, each flight
counted as one encounter flown: ``2d`` the 2D law, ``3d`` the 3D law (its cylinder of 1341 m and 151 m),
``mvp`` MVP in 2D (heading and speed), each on ``truth`` and on the default ``radar``; ``none radar`` the
unequipped flight alone on radar (the kernel with the compiled radar source); ``2d adsb`` and ``3d adsb``
the laws on the default ADS-B receiver's tracks; ``2d radar+adsb`` the 2D law on both sensors. Both paths fly the
same encounters in this process, interleaved in rounds so that the machine's drift affects both alike; the
ratio is of the rates. Drawing the encounters is not timed (it is the same for both paths); each kernel is
compiled (or loaded from numba's cache) before timing. A case the compiled path does not fly (see
:func:`pncag_fdm.studies.compiled.unsupported`) prints its scalar rate and why.

    python scripts/bench_campaign.py [--encounters N] [--scalar M] [--jsbsim K] [--jsbsim-flights F] [--draws D]
                                     [--source E] [--rounds R] [--seed S] [--cases 2d-truth,mvp-truth,...]

Prints, a line each, ``point-mass campaign encounters/s [2d truth]: X`` (and ``[3d truth]``, ``[mvp truth]``,
``[2d radar]``, ``[3d radar]``, ``[mvp radar]``, ``[none radar]``, ``[2d adsb]``, ``[3d adsb]``,
``[2d radar+adsb]``) with the scalar
path's rate, the ratio and its spread over the rounds; ``jsbsim campaign encounters/s per worker: Z`` (and on the
scalar loop); ``jsbsim campaign flight/bare ratio: R`` (:func:`jsbsim_flight`: one campaign flight on JSBSim, the
law's update compiled, against bare JSBSim stepping the same simulated time; and the same flights on the scalar
loop) and the flight's parts; and
``mit-ll draws/s: W``: a whole draw of an MIT LL campaign's encounter (the two tracks from the model, their pairing,
the scenario), with the dynamic network compiled (:mod:`pncag_fdm.encounters.sampling`), beside the same draws with
the Python loop it replaces (``EncounterModel.compiled = False``), the same encounters in rounds; and ``radar source
per 200 s encounter``: the radar, tracker and source of one flight compiled (asked from a compiled loop) against the
scalar ``TrackedSource``, the same calls.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from pncag_fdm.core.errors import ScenarioError
from pncag_fdm.encounters.parametric import check_parametric, parametric_encounter
from pncag_fdm.evaluation.metrics import summary_row
from pncag_fdm.scenarios.loader import from_mapping
from pncag_fdm.sim.loop import run
from pncag_fdm.studies import compiled

RANGES = {
    "hmd_m": [-1500.0, 1500.0],
    "vmd_m": [-100.0, 100.0],
    "t_cpa_s": 140.0,
    "own_speed_mps": [40.0, 90.0],
    "intruder_speed_mps": [20.0, 80.0],
    "relative_heading_deg": [0.0, 360.0],
    "intruder_vertical_rate_mps": 0.0,
    "own_altitude_m": 1500.0,
}
TEMPLATE = {
    "origin_lat_deg": 40.0,
    "origin_lon_deg": -75.0,
    "guidance": {"law": "2d", "safety_radius_m": 1341.0, "rate_hz": 20.0},
    "simulation": {"dt_s": 0.01},
}
JSBSIM_CAMPAIGN = """
[campaign]
name = "bench-jsbsim"
encounters = {n}
seed = 11
avoidance = ["none", "pncag"]
model = "jsbsim"
sensor = "truth"
compiled = false

[encounters]
source = "parametric"
hmd_m = [-1500.0, 1500.0]
vmd_m = [-100.0, 100.0]
t_cpa_s = 140.0
own_speed_mps = 150.0
intruder_speed_mps = [60.0, 150.0]
relative_heading_deg = [0.0, 360.0]
intruder_vertical_rate_mps = 0.0
own_altitude_m = 4000.0

[guidance]
law = "2d"
safety_radius_m = 1341.0
rate_hz = 20.0
"""


MITLL_CAMPAIGN = """
[campaign]
name = "bench-draws"
encounters = {n}
seed = 11
avoidance = ["none"]

[encounters]
source = "mit-ll-uncor"
own_speed_mps = 150.0
own_altitude_m = 4000.0
t_cpa_s = 150.0
duration_s = 180.0
"""


def draws_per_s(n: int, rounds: int) -> None:
    """Print the MIT LL draw rate, compiled and with the Python loop, and their ratio."""
    from pncag_fdm.studies.campaign import load_campaign
    from pncag_fdm.studies.campaign.drawing import Unstartable, draw_encounter, encounter_model

    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "draws.toml"
        path.write_text(MITLL_CAMPAIGN.format(n=n))
        cfg = load_campaign(path)
    model = encounter_model(cfg)

    def rate(compiled_sampler: bool) -> float:
        model.compiled = compiled_sampler
        t0 = time.perf_counter()
        for i in range(n):
            try:
                draw_encounter(cfg, i, model)
            except Unstartable:
                pass
        return n / (time.perf_counter() - t0)

    rate(True)  # compile, or load the cache
    fast, slow = [], []
    for _ in range(rounds):
        fast.append(rate(True))
        slow.append(rate(False))
    model.compiled = True
    ratios = [f / s for f, s in zip(fast, slow, strict=True)]
    print(f"mit-ll draws/s: {statistics.median(fast):.0f} (rounds {', '.join(f'{v:.0f}' for v in fast)}; "
          f"Python loop {statistics.median(slow):.0f}, ratio {statistics.median(ratios):.2f}, "
          f"spread [{min(ratios):.2f}, {max(ratios):.2f}])")  # fmt: skip


def radar_source(n: int, rounds: int, seed: int) -> None:
    """Print the cost of the radar information source over one 200 s encounter, compiled and scalar.

    The unequipped ownship's flights of ``n`` encounters (the ``2d radar`` case's), the source asked at
    every guidance update along each: in one compiled loop (:func:`~pncag_fdm.studies.compiled.tracked.
    track_along`, as a compiled flight would ask it) and as :class:`TrackedSource` (the scalar path's), the
    same estimates."""
    from pncag_fdm.core.randomness import RunSeeds
    from pncag_fdm.core.state import AircraftState
    from pncag_fdm.sensors import sensor_suite_from_mapping
    from pncag_fdm.sim.sources import information_source
    from pncag_fdm.studies.compiled.tracked import CompiledRadarSource

    suite = sensor_suite_from_mapping({"source": "radar"}, where="bench")
    flights = []
    for sc in encounters(n, seed):
        res = run(sc, model="point-mass", avoidance="none")
        c = res.columns
        k = np.arange(0, len(c["t_s"]), sc.steps_per_update)
        own_p = np.column_stack([np.asarray(c[f"own_{a}_m"])[k] for a in "xyz"])
        own_v = np.column_stack([np.asarray(c[f"own_v{a}_mps"])[k] for a in "xyz"])
        flights.append((sc, np.asarray(c["t_s"])[k], own_p, own_v))
    CompiledRadarSource(flights[0][0], suite, flights[0][0].tracker, RunSeeds(0)).along(*flights[0][1:])  # compile

    def compiled_ms() -> float:
        t0 = time.perf_counter()
        for i, (sc, t, own_p, own_v) in enumerate(flights):
            CompiledRadarSource(sc, suite, sc.tracker, RunSeeds(i)).along(t, own_p, own_v)
        return 1e3 * (time.perf_counter() - t0) / len(flights)

    def scalar_ms() -> float:
        t0 = time.perf_counter()
        for i, (sc, t, own_p, own_v) in enumerate(flights):
            src = information_source(sc, "radar", RunSeeds(i))
            for k in range(len(t)):
                src(float(t[k]), AircraftState(tuple(own_p[k]), tuple(own_v[k])))
        return 1e3 * (time.perf_counter() - t0) / len(flights)

    fast, slow = [], []
    for _ in range(rounds):
        fast.append(compiled_ms())
        slow.append(scalar_ms())
    ratios = [s_ / f for f, s_ in zip(fast, slow, strict=True)]
    updates = len(flights[0][1])
    print(f"radar source per 200 s encounter ({updates} guidance updates): compiled {statistics.median(fast):.2f} ms "
          f"(rounds {', '.join(f'{v:.2f}' for v in fast)}); scalar {statistics.median(slow):.0f} ms; "
          f"ratio {statistics.median(ratios):.0f} (spread [{min(ratios):.0f}, {max(ratios):.0f}])")  # fmt: skip


def jsbsim_campaign(n: int) -> None:
    """Print a JSBSim campaign's encounters per second on one worker, its flights with the law's update compiled
    (``campaign.compiled``, the default) and on the scalar loop (``compiled = false``), one after the other."""
    from pncag_fdm.studies.campaign import load_campaign, run_campaign

    def campaign_s(count: int, fast: bool) -> float:
        with tempfile.TemporaryDirectory() as d:
            cfg_path = Path(d) / "jsbsim.toml"
            text = JSBSIM_CAMPAIGN.format(n=count)
            cfg_path.write_text(text.replace("compiled = false", "compiled = true") if fast else text)
            cfg = load_campaign(cfg_path)
            t0 = time.perf_counter()
            stats = run_campaign(cfg, Path(d) / "out", workers=1, progress=False, chunk=count)
            elapsed = time.perf_counter() - t0
        assert stats["failed"] == 0, stats
        return elapsed

    rates = {}
    for fast in (True, False):
        campaign_s(1, fast)  # numba compiles the update here on a machine without its cache, untimed
        rates[fast] = 2 * n / campaign_s(n, fast)
    print(f"jsbsim campaign encounters/s per worker: {rates[True]:.2f} ({n} encounters x 2); on the scalar loop "
          f"{rates[False]:.2f}")  # fmt: skip


def jsbsim_flight(n: int, rounds: int) -> None:
    """Print one JSBSim campaign flight as a worker flies it (the 2D law on perfect information, the worker's one
    aircraft warmed up as :func:`~pncag_fdm.studies.campaign.flying.worker_aircraft` warms it; the
    ``jsbsim`` campaign's encounters; the law's update compiled, no telemetry:
    :mod:`pncag_fdm.studies.compiled.jsbsim_loop`) against bare JSBSim stepping the same simulated time in this
    process (``bench_jsbsim.run_bare``: the same airframe trimmed at the flight's speed and altitude, ``run()``
    alone), and the flight's parts: the draw, the reset with its trim, the loop (the rest of ``run``), the metrics
    and the row (``summary_row``). The ratio is of the rates, per flight: bare time over the flight's. The same
    flights on the scalar loop (the law in Python, the telemetry recorded), in turns, give the line's second
    ratio."""
    import bench_jsbsim

    from pncag_fdm.fdm.profile import load_profile
    from pncag_fdm.studies.campaign import load_campaign
    from pncag_fdm.studies.campaign.drawing import Unstartable, draw_encounter, draw_spawn_key, encounter_model
    from pncag_fdm.studies.campaign.flying import worker_aircraft
    from pncag_fdm.studies.compiled.jsbsim_loop import simulate_jsbsim
    from pncag_fdm.studies.compiled.steps import compiled_law

    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "jsbsim.toml"
        path.write_text(JSBSIM_CAMPAIGN.format(n=n))
        cfg = load_campaign(path)
    model = encounter_model(cfg)
    aircraft = worker_aircraft(cfg, model)
    reset, in_reset = aircraft.reset, [0.0]

    def timed_reset(*args, **kwargs):
        t0 = time.perf_counter()
        try:
            return reset(*args, **kwargs)
        finally:
            in_reset[0] += time.perf_counter() - t0

    aircraft.reset = timed_reset  # the ownship model calls its aircraft's reset: timed here
    parts: dict[str, list[float]] = {"draw": [], "reset and trim": [], "loop": [], "metrics and row": []}
    ratios, scalar_ratios, bare_s, flight_s = [], [], [], []
    for _ in range(rounds):
        for i in range(n):
            t0 = time.perf_counter()
            for k in range(cfg.max_draws):
                try:
                    sc, _ = draw_encounter(cfg, i, model, k)
                    break
                except Unstartable:
                    continue
            else:
                continue
            t1 = time.perf_counter()
            in_reset[0] = 0.0
            result = run(sc, model="jsbsim", law=compiled_law(sc, "pncag"), sensor="truth", seed=cfg.seed,
                         spawn_key=draw_spawn_key(i, k), aircraft=aircraft, telemetry=False,
                         flight=simulate_jsbsim)  # fmt: skip
            t2 = time.perf_counter()
            summary_row(result)
            t3 = time.perf_counter()
            simulated = float(result.columns["t_s"][-1])
            bare = bench_jsbsim.run_bare(load_profile(sc.ownship.airframe).jsbsim_model, simulated,
                                         sc.ownship.speed_mps, sc.ownship.position_m[2])  # fmt: skip
            t4 = time.perf_counter()
            summary_row(run(sc, model="jsbsim", avoidance="pncag", sensor="truth", seed=cfg.seed,
                            spawn_key=draw_spawn_key(i, k), aircraft=aircraft))  # fmt: skip
            scalar_s = time.perf_counter() - t4 + (t1 - t0)
            for name, v in zip(parts, (t1 - t0, in_reset[0], t2 - t1 - in_reset[0], t3 - t2), strict=True):
                parts[name].append(v)
            flight_s.append(t3 - t0)
            bare_s.append(bare)
            ratios.append(bare / (t3 - t0))
            scalar_ratios.append(bare / scalar_s)
    if not ratios:
        print("jsbsim campaign flight/bare ratio: no encounter could start")
        return
    print(f"jsbsim campaign flight/bare ratio: {statistics.median(ratios):.2f} "
          f"(spread [{min(ratios):.2f}, {max(ratios):.2f}], {len(ratios)} flights); the same flights on the scalar "
          f"loop {statistics.median(scalar_ratios):.2f} "
          f"[{min(scalar_ratios):.2f}, {max(scalar_ratios):.2f}]")  # fmt: skip
    each = "; ".join(f"{name} {1e3 * statistics.median(v):.0f} ms" for name, v in parts.items())
    whole, bare_ms = 1e3 * statistics.median(flight_s), 1e3 * statistics.median(bare_s)
    print(f"jsbsim campaign flight parts (medians): {each}; the whole flight {whole:.0f} ms, "
          f"bare JSBSim {bare_ms:.0f} ms")  # fmt: skip


#: the cases, by name: (the guidance table's changes, the law flown beside the unequipped ownship, the sensor)
CASES = {
    "2d-truth": ({}, "pncag", "truth"),
    "3d-truth": ({"law": "3d", "safety_half_height_m": 151.0, "altitude_min_m": 0.0, "altitude_max_m": 15000.0},
                 "pncag", "truth"),
    "mvp-truth": ({}, "mvp", "truth"),
    "2d-radar": ({}, "pncag", "radar"),
    "3d-radar": ({"law": "3d", "safety_half_height_m": 151.0, "altitude_min_m": 0.0, "altitude_max_m": 15000.0},
                 "pncag", "radar"),
    "mvp-radar": ({}, "mvp", "radar"),
    "none-radar": ({}, None, "radar"),  # the unequipped ownship alone, with its radar source
    "2d-adsb": ({}, "pncag", "adsb"),
    "3d-adsb": ({"law": "3d", "safety_half_height_m": 151.0, "altitude_min_m": 0.0, "altitude_max_m": 15000.0},
                "pncag", "adsb"),
    "2d-radar+adsb": ({}, "pncag", "radar+adsb"),  # both sensors, the tracker's choice between their tracks
}  # fmt: skip


def encounters(count: int, seed: int, guidance: dict | None = None):
    ranges = check_parametric(RANGES, where="bench")
    template = {**TEMPLATE, "guidance": {**TEMPLATE["guidance"], **(guidance or {})}}
    out, i = [], 0
    while len(out) < count:
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(i,)))
        i += 1
        try:
            out.append(from_mapping(parametric_encounter(rng, ranges, template, name=f"e{i}")[0], where="bench"))
        except ScenarioError:
            continue
    return out


def bench_case(name: str, n_fast: int, n_slow: int, rounds: int, seed: int) -> None:
    """Print one case's line: the compiled rate (if it flies compiled), the scalar one and their ratio."""
    guidance, law, sensor = CASES[name]
    laws = ("none",) if law is None else ("none", law)
    scs = encounters(max(n_fast, n_slow * rounds), seed, guidance)
    why = next((w for a in laws if (w := compiled.unsupported(scs[0], a, sensor)) is not None), None)
    if why is None:
        compiled.fly_laws(scs[0], laws, sensor=sensor)  # compile, or load the cache
    fast, slow = [], []
    for r in range(rounds):
        if why is None:
            t0 = time.perf_counter()
            for sc in scs[:n_fast]:
                for a in laws:  # each law on its own, as a campaign with only that law would
                    compiled.fly(sc, a, sensor=sensor)
            fast.append(len(laws) * n_fast / (time.perf_counter() - t0))
        if n_slow > 0:
            t0 = time.perf_counter()
            for sc in scs[r * n_slow : (r + 1) * n_slow]:
                for a in laws:
                    summary_row(run(sc, model="point-mass", avoidance=a, sensor=sensor, seed=seed))
            slow.append(len(laws) * n_slow / (time.perf_counter() - t0))
    label = f"point-mass campaign encounters/s [{name.replace('-', ' ')}]"
    if n_slow == 0:  # --scalar 0: the compiled rate alone
        if why is not None:
            print(f"{label}: not compiled ({why})")
        else:
            print(f"{label}: {statistics.median(fast):.0f} (rounds {', '.join(f'{v:.0f}' for v in fast)})")
        return
    y = statistics.median(slow)
    scalar = f"scalar {y:.2f} (rounds {', '.join(f'{v:.2f}' for v in slow)})"
    if why is not None:
        print(f"{label}: not compiled ({why}); {scalar}")
        return
    ratios = [f / s for f, s in zip(fast, slow, strict=True)]
    print(f"{label}: {statistics.median(fast):.0f} (rounds {', '.join(f'{v:.0f}' for v in fast)}); {scalar}; "
          f"ratio {statistics.median(ratios):.0f} (spread [{min(ratios):.0f}, {max(ratios):.0f}])")  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--encounters", type=int, default=200, help="encounters per round on the compiled path")
    ap.add_argument("--scalar", type=int, default=3, help="encounters per round on the scalar path (0: none)")
    ap.add_argument("--jsbsim", type=int, default=4, help="JSBSim campaign encounters (one worker)")
    ap.add_argument("--jsbsim-flights", type=int, default=3,
                    help="JSBSim campaign flights of the flight/bare line, per round (0: none)")  # fmt: skip
    ap.add_argument("--draws", type=int, default=300, help="MIT LL draws per round (0: none)")
    ap.add_argument("--source", type=int, default=10, help="encounters of the radar source's line (0: none)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--cases", default=",".join(CASES), help=f"comma-separated, of {', '.join(CASES)} ('': none)")
    args = ap.parse_args()
    cases = [c for c in args.cases.split(",") if c]
    unknown = [c for c in cases if c not in CASES]
    if unknown:
        ap.error(f"--cases: unknown case {unknown[0]!r}; expected some of {', '.join(CASES)}")
    if cases and args.encounters < 1:
        ap.error(f"--encounters: at least 1 for the cases' lines, got {args.encounters} (--cases '' flies none)")
    for flag in ("scalar", "jsbsim", "jsbsim_flights", "draws", "source"):
        if getattr(args, flag) < 0:
            ap.error(f"--{flag.replace('_', '-')}: 0 or more, got {getattr(args, flag)}")
    if args.rounds < 1:
        ap.error(f"--rounds: at least 1, got {args.rounds}")
    for name in cases:
        bench_case(name, args.encounters, args.scalar, args.rounds, args.seed)
    if args.jsbsim > 0:
        jsbsim_campaign(args.jsbsim)
    if args.jsbsim_flights > 0:
        jsbsim_flight(args.jsbsim_flights, args.rounds)
    if args.draws > 0:
        draws_per_s(args.draws, args.rounds)
    if args.source > 0:
        radar_source(args.source, args.rounds, args.seed)


if __name__ == "__main__":
    main()
