"""Closed-loop JSBSim encounters on tracked intruders over many noise seeds.

    python scripts/sensor_campaign.py [--seeds 20] [--workers N] [--airframe f16] [--cases ...]

By default: the 2D paper cases with radar (EKF) and the 3D paper cases with ADS-B and with
radar, each over ``--seeds`` seeds. One JSBSim FDM per worker process and origin, warmed up
once and reused between encounters. For every case and sensor it prints the distribution of
``min_normalized_separation`` (min, median), the counts below 1.0 and 0.9, the NMACs, the
goal rate and the median track position error at closest approach; the last line counts
the NMACs of the whole campaign.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

CASES_2D = ("paper-2d-case1", "paper-2d-case2", "paper-2d-case3")
CASES_3D = ("paper-3d-case1-fig16", "paper-3d-case1-fig17", "paper-3d-case2-fig18", "paper-3d-case2-fig19")


class SensorChunks:
    """The encounters as the workers of ``pncag_fdm.studies.pool`` fly them: ``jobs[a:b]`` per chunk.

    A worker builds one JSBSim FDM per (airframe, origin) and warms each up on the first job that uses it
    (``pncag_fdm.studies.pool.warm_jsbsim``), before any counted flight: a flight's figures do not depend
    on which worker flew it.
    """

    def __init__(self, jobs):
        self.jobs = list(jobs)

    @staticmethod
    def _key(sc, airframe):
        return (airframe, sc.origin_lat_deg, sc.origin_lon_deg)

    def setup(self):
        from pncag_fdm.scenarios.loader import load_scenario
        from pncag_fdm.studies.pool import warm_jsbsim

        aircraft = {}
        for case, _, _, airframe in self.jobs:
            sc = load_scenario(case)
            if self._key(sc, airframe) not in aircraft:
                aircraft[self._key(sc, airframe)] = warm_jsbsim(sc, airframe)
        return aircraft

    def fly(self, aircraft, start, stop):
        """Jobs ``(case, sensor, seed, airframe)`` -> figures."""
        from pncag_fdm.evaluation.metrics import summarize
        from pncag_fdm.scenarios.loader import load_scenario
        from pncag_fdm.sim.loop import run

        out = []
        for case, sensor, seed, airframe in self.jobs[start:stop]:
            sc = load_scenario(case)
            s = summarize(run(sc, model="jsbsim", aircraft=aircraft[self._key(sc, airframe)], sensor=sensor, seed=seed))
            err = s["intruders"][0]["track_position_error_at_cpa_m"]
            out.append((case, sensor, seed, s["min_normalized_separation"], s["nmac"], s["reached_goal"], err,
                        s["end_reason"]))  # fmt: skip
        return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20, help="noise seeds per case and sensor (default 20)")
    ap.add_argument("--first-seed", type=int, default=0, help="first seed (default 0)")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="worker processes (default: all cores)")
    ap.add_argument("--airframe", default="f16", help="airframe profile (default f16)")
    ap.add_argument(
        "--cases",
        nargs="*",
        default=None,
        help="CASE:SENSOR pairs (default: 2D cases with radar, 3D cases with adsb and with radar)",
    )
    args = ap.parse_args(argv)
    if args.seeds < 1 or args.first_seed < 0 or args.workers < 1:
        ap.error("--seeds and --workers must be at least 1 and --first-seed at least 0")
    if args.cases:
        pairs = [tuple(c.split(":", 1)) for c in args.cases]
        from pncag_fdm.core.errors import PncagError
        from pncag_fdm.scenarios.loader import load_scenario
        from pncag_fdm.sim.sources import SENSOR_CHOICES

        for pair in pairs:
            if len(pair) != 2 or pair[1] not in SENSOR_CHOICES:
                ap.error(
                    f"--cases {':'.join(pair)}: expected CASE:SENSOR with SENSOR one of {', '.join(SENSOR_CHOICES)}"
                )
            try:
                load_scenario(pair[0])
            except PncagError as exc:
                ap.error(f"--cases {pair[0]}: {exc}")
    else:
        pairs = [(c, "radar") for c in CASES_2D] + [(c, s) for s in ("adsb", "radar") for c in CASES_3D]
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    jobs = [(c, s, k, args.airframe) for c, s in pairs for k in seeds]
    t0 = time.perf_counter()
    results = []
    from pncag_fdm.studies.pool import chunks, fly_here, fly_pool

    def arrived(start, stop, flown):
        for r in flown:
            results.append(r)
            print(
                f"[{len(results)}/{len(jobs)}] {r[0]} {r[1]} seed {r[2]}: min_normalized_separation {r[3]:.3f} {r[7]}",
                file=sys.stderr,
                flush=True,
            )

    flyer = SensorChunks(jobs)
    if args.workers == 1:
        fly_here(flyer, chunks(len(jobs), 1), arrived)
    else:
        fly_pool(flyer, chunks(len(jobs), 1), arrived, workers=args.workers)
    order = {job[:3]: k for k, job in enumerate(jobs)}
    results.sort(key=lambda r: order[r[:3]])  # the printed summary in the jobs' order, whoever flew them
    total_nmac = 0
    for c, s in pairs:
        rows = [r for r in results if r[0] == c and r[1] == s]
        sep = np.array([r[3] for r in rows])
        errs = [r[6] for r in rows if r[6] is not None]
        nmac = sum(r[4] for r in rows)
        total_nmac += nmac
        print(
            f"{c:22s} {s:6s} runs {len(rows):3d}  min_norm_sep min {sep.min():.3f} median {np.median(sep):.3f}  "
            f"<1.0: {np.sum(sep < 1.0):2d}  <0.9: {np.sum(sep < 0.9):2d}  NMAC {nmac}  "
            f"goal {sum(r[5] for r in rows)}/{len(rows)}  track error at CPA median "
            f"{np.median(errs) if errs else float('nan'):.1f} m"
        )
    print(f"wall {time.perf_counter() - t0:.0f} s with {args.workers} workers")
    print(f"campaign NMACs: {total_nmac}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
