"""Traffic speed: N point-mass aircraft in one sky, every one flying its law on the others' true states.

    python scripts/bench_traffic.py [--aircraft 100] [--duration-s 60] [--laws pncag,mvp,none] [--rounds 3]

The sky is the super-conflict of N aircraft (:func:`pncag_fdm.studies.traffic.superconflict`: every pair
in view of every other, the densest case), flown ``--duration-s`` of its start (dt 0.1 s, guidance at
10 Hz). Prints, a line per law, ``traffic real-time factor [N aircraft, LAW]: X`` (simulated seconds per
second of wall time, the median over the rounds, the laws' updates compiled), with the same flight on the
laws' Python updates in the same process and the ratio of the two; and the time per aircraft and update.
"""

from __future__ import annotations

import argparse
import statistics
import time
from dataclasses import replace

from pncag_fdm.sim.traffic import simulate_traffic
from pncag_fdm.studies.traffic import superconflict, traffic_laws


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--aircraft", type=int, default=100)
    ap.add_argument("--duration-s", type=float, default=60.0, help="simulated time per flight, s")
    ap.add_argument("--laws", default="pncag,mvp,none")
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    if args.aircraft < 2 or args.duration_s <= 0.0 or args.rounds < 1:
        ap.error("--aircraft at least 2, --duration-s positive, --rounds at least 1")
    for law in [w for w in args.laws.split(",") if w]:
        sky = superconflict(args.aircraft, law)
        sky = replace(sky, duration_s=args.duration_s)
        simulate_traffic(replace(sky, duration_s=1.0), traffic_laws(sky, True))  # compile, or load the cache
        fast, slow = [], []
        for _ in range(args.rounds):
            for compiled, out in ((True, fast), (False, slow)):
                t0 = time.perf_counter()
                simulate_traffic(sky, traffic_laws(sky, compiled))
                out.append(args.duration_s / (time.perf_counter() - t0))
        f, s = statistics.median(fast), statistics.median(slow)
        per = 1e6 / (f * sky.rate_hz * args.aircraft)
        print(f"traffic real-time factor [{args.aircraft} aircraft, {law}]: {f:.2f} "
              f"(rounds {', '.join(f'{v:.2f}' for v in fast)}); Python laws {s:.2f}; ratio {f / s:.2f}; "
              f"{per:.0f} us per aircraft and update")  # fmt: skip


if __name__ == "__main__":
    main()
