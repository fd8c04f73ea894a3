"""Fly random in-cone conflicts and print the distribution of the minimum normalized separation.

    python scripts/random_conflicts.py [--law 3d] [--count 2000] [--seed 0] [--model point-mass] [--workers N]
    python scripts/random_conflicts.py --law 3d --seed 0 --only 17 --write-scenario conflict17.toml

The conflicts are drawn by :func:`pncag_fdm.studies.conflicts.random_conflict` (its docstring gives the
distribution); conflict ``i`` of seed ``S`` depends on ``(S, i)`` alone, so ``--only i`` flies it
again, and ``--write-scenario`` writes it as a scenario file for ``pncag run``. Every flight has
perfect information. For each law it prints the number flown, the minimum and the 1 %, 5 % and 50 %
quantiles of ``min_normalized_separation`` (``min over t of max(d_h / R_p, |d_z| / R_h)``, below 1
inside the safety region), the counts below 1.0, 0.99 and 0.9, the NMACs, the share resolved
vertically (more time avoiding vertically than horizontally), the largest change of the command
between two samples, and the worst conflicts with their index. The last line per law is
``LAW: min X, below 0.99: K of N``. On JSBSim one FDM per worker process is built and reused.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

from pncag_fdm.studies.conflicts import ConflictChunks


def _report(law: str, rows: list[dict], worst: int) -> None:
    ok = [r for r in rows if "error" not in r]
    failed = [r for r in rows if "error" in r]
    sep = np.array([r["min_normalized_separation"] for r in ok])
    jumps = np.array([r["max_command_jump_mps2"] for r in ok])
    vertical = np.array([r["resolved_vertically"] for r in ok], dtype=bool)
    q1, q5, q50 = np.quantile(sep, [0.01, 0.05, 0.5])
    print(f"{law}: {len(ok)} conflicts flown, {len(failed)} failed to fly")
    print(f"  min_normalized_separation: min {sep.min():.6f}  1% {q1:.6f}  5% {q5:.6f}  median {q50:.6f}")
    print(
        f"  below 1.0: {np.sum(sep < 1.0)}  below 0.99: {np.sum(sep < 0.99)}  below 0.9: {np.sum(sep < 0.9)}  "
        f"NMAC: {sum(r['nmac'] for r in ok)}"
    )
    if vertical.any():
        sv = sep[vertical]
        print(f"  resolved vertically: {vertical.mean():.1%} (min {sv.min():.6f}, median {np.median(sv):.6f})")
    if (~vertical).any():
        sh = sep[~vertical]
        print(f"  resolved horizontally: {(~vertical).mean():.1%} (min {sh.min():.6f}, median {np.median(sh):.6f})")
    print(f"  largest command jump between samples: max {jumps.max():.3f} m/s^2, 99% {np.quantile(jumps, 0.99):.3f}")
    ends = {}
    for r in ok:
        ends[r["end_reason"]] = ends.get(r["end_reason"], 0) + 1
    print("  end reasons: " + ", ".join(f"{k} {v}" for k, v in sorted(ends.items())))
    for r in sorted(ok, key=lambda r: r["min_normalized_separation"])[:worst]:
        plane = "vertical" if r["resolved_vertically"] else "horizontal"
        print(
            f"  worst: index {r['index']:5d}  sep {r['min_normalized_separation']:.6f}  {plane}  "
            f"own {r['drawn_own_speed_mps']:.0f} m/s  intruder {r['drawn_intruder_speed_mps']:.0f} m/s  "
            f"hmd {r['drawn_hmd_m']:.0f} m  dz {r['drawn_dz_m']:.0f} m  jump {r['max_command_jump_mps2']:.3f}"
        )
    for r in failed[:worst]:
        print(f"  failed: index {r['index']}: {r['error']}")
    print(f"{law}: min {sep.min():.6f}, below 0.99: {int(np.sum(sep < 0.99))} of {len(ok)}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--law", choices=("2d", "3d"), action="append", help="law(s) to sweep (default: 3d and 2d)")
    ap.add_argument("--count", type=int, default=2000, help="conflicts per law (default 2000)")
    ap.add_argument("--seed", type=int, default=0, help="seed of the sweep, >= 0 (default 0)")
    ap.add_argument("--first", type=int, default=0, help="index of the first conflict (default 0)")
    ap.add_argument("--model", choices=("point-mass", "jsbsim"), default="point-mass", help="flight model")
    ap.add_argument("--airframe", default="f16", help="JSBSim airframe profile (default f16)")
    ap.add_argument(
        "--avoidance", choices=("pncag", "mvp"), default="pncag", help="the avoidance law flown (default pncag)"
    )
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="worker processes (default: all cores)")
    ap.add_argument("--worst", type=int, default=5, help="worst conflicts listed per law (default 5)")
    ap.add_argument("--only", type=int, default=None, help="fly conflict INDEX alone and print its figures")
    ap.add_argument("--write-scenario", default=None, help="with --only: write the conflict as a scenario file")
    args = ap.parse_args(argv)
    if args.count < 1 or args.workers < 1 or args.worst < 0:
        ap.error("--count and --workers must be at least 1, --worst at least 0")
    if args.seed < 0 or args.first < 0 or (args.only is not None and args.only < 0):
        ap.error("--seed, --first and --only must be at least 0")
    if args.write_scenario is not None and args.only is None:
        ap.error("--write-scenario needs --only INDEX")
    if args.model == "jsbsim":
        from pncag_fdm.core.errors import ProfileError
        from pncag_fdm.fdm.profile import load_profile

        try:
            load_profile(args.airframe)
        except ProfileError as exc:
            ap.error(f"--airframe: {exc}")
    laws = args.law or ["3d", "2d"]
    if args.only is not None:
        from pncag_fdm.studies.conflicts import draw_conflict, to_toml

        for law in laws:
            if args.write_scenario is not None:
                mapping, _ = draw_conflict(law, args.seed, args.only)
                path = args.write_scenario if len(laws) == 1 else f"{law}-{args.write_scenario}"
                with open(path, "w") as fh:
                    fh.write(to_toml(mapping))
                print(f"wrote {path}")
            flyer = ConflictChunks([(law, args.seed, args.only)], model=args.model, airframe=args.airframe,
                                   avoidance=args.avoidance)  # fmt: skip
            _, row = flyer.fly(flyer.setup(), 0, 1)[0]
            for k, v in row.items():
                print(f"{law} {k}: {v}")
        return 0
    jobs = [(law, args.seed, i) for law in laws for i in range(args.first, args.first + args.count)]
    from pncag_fdm.core.progress import Progress
    from pncag_fdm.studies.pool import chunks, fly_here, fly_pool

    progress = Progress(len(jobs))
    t0 = time.perf_counter()
    rows: dict[str, list] = {law: [] for law in laws}

    def arrived(start: int, stop: int, flown) -> None:
        for law, row in flown:
            rows[law].append(row)
        progress.advance(stop - start, f"{flown[-1][0]} {flown[-1][1]['index']}")

    flyer = ConflictChunks(jobs, model=args.model, airframe=args.airframe, avoidance=args.avoidance)
    todo = chunks(len(jobs), 8 if args.model == "point-mass" else 1)
    if args.workers == 1:
        fly_here(flyer, todo, arrived)
    else:
        fly_pool(flyer, todo, arrived, workers=args.workers)
    for law in laws:
        rows[law].sort(key=lambda r: r["index"])
    print(
        f"seed {args.seed}, conflicts {args.first}-{args.first + args.count - 1}, model {args.model}"
        + (f" ({args.airframe})" if args.model == "jsbsim" else "")
        + f", avoidance {args.avoidance}"
        + f", {time.perf_counter() - t0:.0f} s on {args.workers} workers"
    )
    for law in laws:
        _report(law, rows[law], args.worst)
    return 0


if __name__ == "__main__":
    sys.exit(main())
