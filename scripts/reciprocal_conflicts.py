"""Random reciprocal conflicts: both aircraft equipped, each pair of laws, on the point mass.

    python scripts/reciprocal_conflicts.py [--count N] [--seed S] [--pairs pncag-pncag,pncag-mvp,...]
                                           [--along-track fly|drop] [--worst K] [--paper] [--figures DIR]

Draws the 2D in-cone conflicts of ``scripts/random_conflicts.py`` (:func:`pncag_fdm.studies.conflicts.draw_conflict`:
conflict ``i`` of seed ``S`` is the same for every pair of laws) and flies each with the ownship on the first law and
the intruder on the second (:func:`pncag_fdm.sim.traffic.sky_of_scenario`: the intruder from its start state, bound
for where its straight path would be at the end), perfect information, the laws' updates compiled. ``pncag-none`` is
the one-ownship case (the intruder holds its path). Prints, per pair, the minimum normalized separation of the pair
(the paper's circle, ``R_p``): its minimum, 1 % and median, the share resolved (at least 0.999: within the law's
discretization, one guidance update of closing at the boundary), the NMACs and the worst conflicts.

``--paper`` flies the paper's three 2D cases the same way instead (the intruder of each on the second law) and
prints, per case and pair, the pair's minimum normalized separation, each aircraft's avoidance side (-1 right, +1
left), its time avoiding and its extra path; ``--figures DIR`` draws each case's tracks with both aircraft on PNCAG
and on MVP as ``DIR/paper-2d-caseK-LAW.png``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from dataclasses import replace

import numpy as np

from pncag_fdm.evaluation.traffic import pair_figures
from pncag_fdm.sim.traffic import simulate_traffic, sky_of_scenario
from pncag_fdm.studies.conflicts import conflict_scenario, draw_conflict
from pncag_fdm.studies.traffic import fly_traffic, traffic_laws

PAIRS = ("pncag-none", "pncag-pncag", "pncag-mvp", "mvp-pncag", "mvp-mvp")


def paper_cases(args) -> None:
    """The paper's 2D cases with the intruder on a law too (see the module)."""
    from pathlib import Path

    from pncag_fdm.evaluation.traffic import path_figures
    from pncag_fdm.scenarios.loader import load_scenario

    pairs = [p for p in args.pairs.split(",") if p]
    print("| case | own - intruder | min normalized separation | sides (own, intruder) | time avoiding (s) | "
          "extra path (own, intruder) | reached goal |")  # fmt: skip
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for k in (1, 2, 3):
        sc = load_scenario(f"paper-2d-case{k}")
        for p in pairs:
            own, _, intr = p.partition("-")
            sky = replace(sky_of_scenario(sc, own, None if intr == "none" else intr), along_track=args.along_track)
            r, bare = fly_traffic(sky)  # and unequipped, for the figure
            pf, paths = pair_figures(r), path_figures(r)
            n_f = len(sky.flyers)
            sides, avoid, extra = [], [], []
            for i in range(n_f):
                c = r.commands[:, i]
                on = c[:, 0] > 0
                sides.append(",".join(str(v) for v in sorted({int(x) for x in c[on, 3]}) if v != 0) or "-")
                avoid.append(f"{on.sum() / sky.rate_hz:.1f}")
                straight = paths["progress_m"][i]
                done = r.end_reasons[i] == "goal" and straight > 0  # not reached: not a path to its goal
                extra.append(f"{100 * (paths['flown_m'][i] / straight - 1):.2f} %" if done else "-")
            print(f"| {k} | {own} - {intr} | {pf['min_normalized_separation']:.5f} | {' / '.join(sides)} | "
                  f"{' / '.join(avoid)} | {' / '.join(extra)} | {' / '.join(r.end_reasons)} |", flush=True)  # fmt: skip
            if args.figures and own == intr:
                from pncag_fdm.outputs.plotting.traffic import make_traffic_figures

                Path(args.figures).mkdir(parents=True, exist_ok=True)
                fig = make_traffic_figures(r, bare, title=f"paper 2D case {k}, both on {own}")["tracks"]
                fig.savefig(Path(args.figures) / f"paper-2d-case{k}-{own}.png", dpi=60, format="png")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--count", type=int, default=300, help="conflicts per pair of laws (default 300)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--pairs", default=",".join(PAIRS), help=f"OWN-INTRUDER laws, comma-separated (default {PAIRS})")
    ap.add_argument("--along-track", choices=("fly", "drop"), default="fly",
                    help="drop: the point mass holds each aircraft's speed (Sky.along_track)")  # fmt: skip
    ap.add_argument("--worst", type=int, default=3)
    ap.add_argument("--paper", action="store_true", help="the paper's 2D cases instead of random conflicts")
    ap.add_argument("--figures", metavar="DIR", help="with --paper: draw each case's tracks into DIR")
    args = ap.parse_args()
    if args.paper:
        paper_cases(args)
        return
    if args.count < 1 or args.seed < 0:
        ap.error("--count at least 1, --seed non-negative")
    pairs = [p for p in args.pairs.split(",") if p]
    for p in pairs:
        a, _, b = p.partition("-")
        if a not in ("pncag", "mvp") or b not in ("pncag", "mvp", "none"):
            ap.error(f"--pairs: {p!r} is not OWN-INTRUDER of pncag, mvp (and none for the intruder)")
    scenarios = [conflict_scenario(draw_conflict("2d", args.seed, i)[0]) for i in range(args.count)]
    print(f"{args.count} random 2D conflicts of seed {args.seed}, along_track {args.along_track}")
    print("| own - intruder | min | 1 % | median | resolved (>= 0.999) | NMAC | wall |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    worst_lines = []
    for p in pairs:
        own, _, intr = p.partition("-")
        t0 = time.perf_counter()
        norms, nmacs = [], 0
        for sc in scenarios:
            sky = sky_of_scenario(sc, own, None if intr == "none" else intr)
            sky = replace(sky, along_track=args.along_track)
            r = simulate_traffic(sky, traffic_laws(sky))
            pf = pair_figures(r)
            norms.append(pf["min_normalized_separation"])
            nmacs += int(pf["nmac"][0, 1])
        wall = time.perf_counter() - t0
        x = np.asarray(norms)
        print(f"| {own} - {intr} | {x.min():.6f} | {np.quantile(x, 0.01):.6f} | {statistics.median(x):.6f} | "
              f"{np.mean(x >= 0.999):.1%} | {nmacs} | {wall:.0f} s |", flush=True)  # fmt: skip
        for i in np.argsort(x)[: args.worst]:
            worst_lines.append(f"{own} - {intr}: conflict {i} (seed {args.seed}) min normalized separation {x[i]:.6f}")
    print()
    for line in worst_lines:
        print(line)


if __name__ == "__main__":
    main()
