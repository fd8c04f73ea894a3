"""Campaign speed: the compiled point-mass path against the scalar one, and JSBSim per worker.

The issue's setting: the 2D law, dt 0.01 s, guidance at 20 Hz, 200 s encounters (parametric: straight
intruders, t_cpa 140 s and 60 s after it), unequipped and equipped each counted as one encounter flown.
Both paths fly the same encounters in this process, interleaved in rounds so that the machine's drift
affects both alike; the ratio is of the rates. Drawing the encounters is not timed (it is the same for
both paths); the compiled kernel is compiled (or loaded from numba's cache) before timing.

    python scripts/bench_campaign.py [--encounters N] [--scalar M] [--jsbsim K] [--draws D] [--rounds R] [--seed S]

Prints ``point-mass campaign encounters/s: X``, ``scalar point-mass encounters/s: Y``,
``batch/scalar ratio: R``, ``jsbsim campaign encounters/s per worker: Z`` and ``mit-ll draws/s: W``: a
whole draw of an MIT LL campaign's encounter (the two tracks from the model, their pairing, the
scenario), with the dynamic network compiled (:mod:`pncag_fdm.encounters.sampling`), beside the same draws
with the Python loop it replaces (``EncounterModel.compiled = False``), the same encounters in rounds.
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


def encounters(count: int, seed: int):
    ranges = check_parametric(RANGES, where="bench")
    out, i = [], 0
    while len(out) < count:
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(i,)))
        i += 1
        try:
            out.append(from_mapping(parametric_encounter(rng, ranges, TEMPLATE, name=f"e{i}")[0], where="bench"))
        except ScenarioError:
            continue
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--encounters", type=int, default=200, help="encounters per round on the compiled path")
    ap.add_argument("--scalar", type=int, default=3, help="encounters per round on the scalar path")
    ap.add_argument("--jsbsim", type=int, default=4, help="JSBSim campaign encounters (one worker)")
    ap.add_argument("--draws", type=int, default=300, help="MIT LL draws per round (0: none)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    scs = encounters(args.encounters, args.seed)
    compiled.fly(scs[0], "pncag")  # compile, or load the cache
    fast, slow = [], []
    for r in range(args.rounds):
        t0 = time.perf_counter()
        for sc in scs:
            for a in ("none", "pncag"):
                compiled.fly(sc, a)
        fast.append(2 * len(scs) / (time.perf_counter() - t0))
        t0 = time.perf_counter()
        for sc in scs[r * args.scalar : (r + 1) * args.scalar]:
            for a in ("none", "pncag"):
                summary_row(run(sc, model="point-mass", avoidance=a))
        slow.append(2 * args.scalar / (time.perf_counter() - t0))
    x, y = statistics.median(fast), statistics.median(slow)
    ratios = [f / s for f, s in zip(fast, slow, strict=True)]
    print(f"point-mass campaign encounters/s: {x:.0f} (rounds {', '.join(f'{v:.0f}' for v in fast)})")
    print(f"scalar point-mass encounters/s: {y:.2f} (rounds {', '.join(f'{v:.2f}' for v in slow)})")
    print(f"batch/scalar ratio: {statistics.median(ratios):.0f} (spread [{min(ratios):.0f}, {max(ratios):.0f}])")
    if args.jsbsim > 0:
        from pncag_fdm.studies.campaign import load_campaign, run_campaign

        with tempfile.TemporaryDirectory() as d:
            cfg_path = Path(d) / "jsbsim.toml"
            cfg_path.write_text(JSBSIM_CAMPAIGN.format(n=args.jsbsim))
            cfg = load_campaign(cfg_path)
            t0 = time.perf_counter()
            stats = run_campaign(cfg, Path(d) / "out", workers=1, progress=False, chunk=args.jsbsim)
            wall = time.perf_counter() - t0
        assert stats["failed"] == 0, stats
        print(f"jsbsim campaign encounters/s per worker: {2 * args.jsbsim / wall:.2f} ({args.jsbsim} encounters x 2)")
    if args.draws > 0:
        draws_per_s(args.draws, args.rounds)


if __name__ == "__main__":
    main()
