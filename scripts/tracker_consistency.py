"""Monte Carlo consistency of the radar tracker: NEES / NIS against their chi-square bands.

Prints one line per statistic, filter and dimension, the tracking error on a 3 deg/s turn for
several process noise levels (``--runs / 5`` runs each), then the NEES with the default radar
biases on, with each bias handling. Usage::

    python scripts/tracker_consistency.py --runs 100 --seed 0
    python scripts/tracker_consistency.py --runs 100 --seed 0 --calibrate 10

Bands (95 %, see :mod:`pncag_fdm.tracking.consistency`): the NIS band
``chi2.ppf([.025, .975], sum of dofs) / count`` (innovations of a consistent filter are white); the
per-step ensemble NEES band ``chi2.ppf([.025, .975], M n) / M``; the time-averaged NEES band is the
chi-square with the mean and variance the filter's own model predicts for ``M`` runs of ``K``
correlated scans (effective dof printed), the ``in`` / ``OUT`` verdict refers to it. The
independent-sample band ``chi2.ppf(.., M K n) / (M K)`` is printed beside it, with its verdict,
and so is the ratio of the empirical spread of the per-run averages to the model-predicted one (a
check on the model variance: near 1). The NIS line gives the same ratio for the per-run NIS sums
against white innovations.

``--calibrate B`` repeats the whole-table Monte Carlo for ``B`` independent root seeds (``seed``
to ``seed + B - 1``) and prints, for each statistic, how many of the ``B`` blocks fall outside
each band: a 95 % band should be missed by about one block in twenty.

The chi-square gate is opened to ``1 - 1e-9`` in these runs (with one target and no clutter, the
default 0.999 gate only truncates the NIS distribution, by 0.5-0.7 %: module docstring).
"""

from __future__ import annotations

import argparse
import sys

from pncag_fdm.tracking.config import TrackerConfig
from pncag_fdm.tracking.consistency import ConsistencyResult, run_consistency, run_turn


def _nees_line(label: str, r: ConsistencyResult) -> str:
    lo, hi = r.nees_band
    ilo, ihi = r.nees_band_independent
    inside = "in" if lo <= r.nees_mean <= hi else "OUT"
    i_in = "in" if ilo <= r.nees_mean <= ihi else "OUT"
    spread = float(r.nees_per_run.var(ddof=1)) / r.nees_var_model_per_run if r.runs > 1 else float("nan")
    return (
        f"NEES {label}: {r.nees_mean:.2f} band [{lo:.2f}, {hi:.2f}] {inside} (correlated scans, "
        f"{r.nees_dof_effective:.0f} effective dof; independent-sample band [{ilo:.2f}, {ihi:.2f}] {i_in}; "
        f"per-run variance / model {spread:.2f}; {r.runs} runs x {r.steps} steps"
        + (f", {r.lost_runs} lost" if r.lost_runs else "")
        + ")"
    )


def _inside(value: float, band: tuple[float, float]) -> bool:
    return band[0] <= value <= band[1]


def _calibrate(runs: int, seed: int, blocks: int, steps: int) -> None:
    """Miss counts of each band over ``blocks`` independent root seeds."""
    for filt in ("ekf", "ukf"):
        for dim in (2, 3):
            miss = {"nees": 0, "nees_ind": 0, "nis": 0}
            for b in range(blocks):
                r = run_consistency(filter=filt, dimension=dim, runs=runs, seed=seed + b, steps=steps)
                miss["nees"] += not _inside(r.nees_mean, r.nees_band)
                miss["nees_ind"] += not _inside(r.nees_mean, r.nees_band_independent)
                miss["nis"] += not _inside(r.nis_mean, r.nis_band)
            label = f"{filt} {dim}d"
            print(
                f"CALIBRATION {label} over seeds {seed}-{seed + blocks - 1} ({runs} runs each): outside the NEES band "
                f"{miss['nees']}/{blocks}, the independent-sample NEES band {miss['nees_ind']}/{blocks}, "
                f"the NIS band {miss['nis']}/{blocks}"
            )


def main(argv: list[str] | None = None) -> int:
    """Run the Monte Carlo and print the statistics; return 0."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=100, help="Monte Carlo runs per configuration (default 100)")
    ap.add_argument("--seed", type=int, default=0, help="root seed of the SeedSequence (default 0)")
    ap.add_argument("--steps", type=int, default=60, help="scans per run at 1 Hz (default 60)")
    ap.add_argument("--no-bias", action="store_true", help="skip the runs with the radar biases on")
    ap.add_argument(
        "--calibrate",
        type=int,
        default=0,
        metavar="B",
        help="also count the band misses over B independent root seeds (default 0: off)",
    )
    args = ap.parse_args(argv)
    if args.runs < 2 or args.steps < 4:
        ap.error("--runs must be at least 2 and --steps at least 4")
    if args.calibrate < 0:
        ap.error("--calibrate must be 0 or more")
    for filt in ("ekf", "ukf"):
        for dim in (2, 3):
            r = run_consistency(filter=filt, dimension=dim, runs=args.runs, seed=args.seed, steps=args.steps)
            label = f"{filt} {dim}d"
            print(_nees_line(label, r))
            lo, hi = r.nis_band
            inside = "in" if lo <= r.nis_mean <= hi else "OUT"
            print(
                f"NIS {label}: {r.nis_mean:.2f} band [{lo:.2f}, {hi:.2f}] {inside} (mean dof {r.nis_dof:.2f}; "
                f"per-run variance / white {r.nis_white_ratio:.2f})"
            )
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
    if args.calibrate:
        _calibrate(args.runs, args.seed, args.calibrate, args.steps)
    return 0


if __name__ == "__main__":
    sys.exit(main())
