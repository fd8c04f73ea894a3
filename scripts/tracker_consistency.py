"""Monte Carlo consistency of the radar tracker: NEES / NIS against their chi-square bands.

Prints one line per statistic, filter and dimension, the tracking error on a 3 deg/s turn for
several process noise levels (``--runs / 5`` runs each), then the NEES with the default radar
biases on, with each bias handling. Usage::

    python scripts/tracker_consistency.py --runs 100 --seed 0

The chi-square band of the time-averaged NEES, ``chi2.ppf([.025, .975], M K n) / (M K)``, treats
the ``M K`` samples as independent; estimation errors are correlated from scan to scan, so the
script also prints a correlation-aware 95 % interval ``n +- 1.96 se`` with ``se`` the standard
error of the mean from the spread of the ``M`` independent per-run averages, and the ratio of that
standard error to the one the strict band implies. The NIS band needs no such allowance: the
innovations of a consistent filter are white. The strict bands are what the requirement states, so
the ``in`` / ``OUT`` verdicts refer to them.

Scoring starts at the M-of-N confirmation scan (the third), with no further burn-in, for every filter
and dimension: over 1000 runs (seed 0, EKF) the ensemble NEES / n of the first scans after two-point
initiation is 1.00-1.06 in 2D and 3D (no under-confident transient to discard), and the time
averages are 2D NEES 4.02 and NIS / dof 0.993, 3D NEES 6.08 and NIS / dof 1.000. The first 100 of
those runs (``--runs 100 --seed 0``) are a low 2D sample (NEES 3.89, NIS 2.83); over the ten blocks
of 100 runs the strict NEES band is missed by 3 of 10 blocks in 2D and 5 of 10 in 3D, the NIS band
by 2 of 10 in 2D and none in 3D.
"""

from __future__ import annotations

import argparse
import math
import sys

from pncag_fdm.tracking.config import TrackerConfig
from pncag_fdm.tracking.consistency import ConsistencyResult, run_consistency, run_turn


def _nees_line(label: str, r: ConsistencyResult) -> str:
    n = 2 * r.dimension
    pr = r.nees_per_run
    se = float(pr.std(ddof=1)) / math.sqrt(pr.size) if pr.size > 1 else float("nan")
    lo, hi = r.nees_band
    inside = "in" if lo <= r.nees_mean <= hi else "OUT"
    ratio = se / ((hi - lo) / (2 * 1.96))
    return (
        f"NEES {label}: {r.nees_mean:.2f} band [{lo:.2f}, {hi:.2f}] {inside}; "
        f"correlation-aware [{n - 1.96 * se:.2f}, {n + 1.96 * se:.2f}] (per-run se {ratio:.1f} x the band's; "
        f"{r.runs} runs x {r.steps} steps"
        + (f", {r.lost_runs} lost" if r.lost_runs else "")
        + ")"
    )


def main(argv: list[str] | None = None) -> int:
    """Run the Monte Carlo and print the statistics; return 0."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=100, help="Monte Carlo runs per configuration (default 100)")
    ap.add_argument("--seed", type=int, default=0, help="root seed of the SeedSequence (default 0)")
    ap.add_argument("--steps", type=int, default=60, help="scans per run at 1 Hz (default 60)")
    ap.add_argument("--no-bias", action="store_true", help="skip the runs with the radar biases on")
    args = ap.parse_args(argv)
    if args.runs < 2 or args.steps < 4:
        ap.error("--runs must be at least 2 and --steps at least 4")
    for filt in ("ekf", "ukf"):
        for dim in (2, 3):
            r = run_consistency(filter=filt, dimension=dim, runs=args.runs, seed=args.seed, steps=args.steps)
            label = f"{filt} {dim}d"
            print(_nees_line(label, r))
            lo, hi = r.nis_band
            inside = "in" if lo <= r.nis_mean <= hi else "OUT"
            print(f"NIS {label}: {r.nis_mean:.2f} band [{lo:.2f}, {hi:.2f}] {inside} (mean dof {r.nis_dof:.2f})")
            print(f"NEES per-step {label}: {r.per_step_fraction:.1%} of {r.steps} steps inside the per-step band")
    q_default = TrackerConfig().process_noise_psd_m2ps3
    turn_runs = max(2, args.runs // 5)
    for filt in ("ekf", "ukf"):
        for q in sorted({1.0, 3.0, q_default, 30.0}):
            t = run_turn(filter=filt, dimension=2, q=q, runs=turn_runs, seed=args.seed)
            print(
                f"TURN {filt} 2d 3 deg/s q={q:g}: rms position {t.rms_position_m:.1f} m, velocity "
                f"{t.rms_velocity_mps:.2f} m/s (raw radar position {t.rms_measurement_m:.1f} m), "
                f"NEES {t.nees_mean:.2f}, lost {t.lost_runs}/{t.runs} runs"
            )
    if not args.no_bias:
        names = {"states": "bias states", "inflate": "inflated R", "none": "no bias handling"}
        for filt in ("ekf", "ukf"):
            for dim in (2, 3):
                for handling in ("states", "inflate", "none"):
                    r = run_consistency(
                        filter=filt, dimension=dim, runs=args.runs, seed=args.seed, steps=args.steps,
                        biases=True, bias_handling=handling,
                    )  # fmt: skip
                    print(_nees_line(f"{filt} {dim}d biases on, {names[handling]}", r))
    return 0


if __name__ == "__main__":
    sys.exit(main())
