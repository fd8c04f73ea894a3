"""Dense traffic, side by side: the super-conflict of N aircraft and random traffic at several densities, each
flown with every aircraft on PNCAG and on MVP (and unequipped, the reference of the domino effect).

    python scripts/traffic_table.py [--aircraft 2,4,8,16,32,64] [--densities 5,10,20] [--duration-s 3600]
                                    [--laws pncag,mvp] [--seed S] [--figures DIR] [--json FILE]

Prints a Markdown table, a row per case and law: aircraft, pairs, losses of separation (the 1 km circle), NMACs,
losses of DO-365 well clear, the minimum range, conflicts, domino pairs, the extra path, the aircraft that
reached their goal, and the wall time. ``--figures DIR`` draws each super-conflict's and each density's
``tracks.png`` as ``DIR/<case>-<law>.png`` (the figures of the README: ``--figures docs/traffic``); ``--json``
writes every summary. Flown with the laws' updates compiled (:mod:`pncag_fdm.studies.compiled.steps`).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from pncag_fdm.studies.traffic import fly_traffic, random_traffic, superconflict, traffic_summary


def _ints(text: str) -> list[int]:
    return [int(v) for v in text.split(",") if v]


def _floats(text: str) -> list[float]:
    return [float(v) for v in text.split(",") if v]


def _row(case: str, law: str, s: dict, wall: float) -> str:
    un = s["unequipped"]
    extra, late = s["extra_path_fraction"], s["extra_time_fraction"]
    return (f"| {case} | {law} | {s['aircraft']} | {s['pairs']} | {s['los_pairs']} ({un['los_pairs']}) | "
            f"{s['nmac_pairs']} ({un['nmac_pairs']}) | {s['lowc_do365_pairs']} ({un['lowc_do365_pairs']}) | "
            f"{s['min_pair_range_m']:.0f} | {s['conflict_pairs']} ({un['conflict_pairs']}) | {s['domino_pairs']} | "
            f"{'' if extra is None else f'{100 * extra:.1f} % / {100 * late:.1f} %'} | "
            f"{s['reached_goal']} of {s['flyers']} ({un['reached_goal']}) | {s['max_ground_speed_mps']:.0f} | "
            f"{wall:.0f} s |")  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--aircraft", type=_ints, default=[2, 4, 8, 16, 32, 64], help="super-conflict sizes")
    ap.add_argument("--densities", type=_floats, default=[5.0, 10.0, 20.0], help="aircraft per 10,000 km^2")
    ap.add_argument("--duration-s", type=float, default=3600.0, help="random traffic's flight time, s")
    ap.add_argument(
        "--laws",
        default="pncag,pncag:drop,mvp",
        help="the laws, each LAW or LAW:drop (the point mass holding its speed, Sky.along_track)",
    )
    ap.add_argument("--seed", type=int, default=0, help="random traffic's seed")
    ap.add_argument("--figures", metavar="DIR", help="draw each case's tracks.png into DIR")
    ap.add_argument("--json", metavar="FILE", help="write every summary to FILE")
    args = ap.parse_args()
    laws = [w for w in args.laws.split(",") if w]
    cases = [(f"superconflict-{n}", lambda law, a, n=n: superconflict(n, law, along_track=a)) for n in args.aircraft]
    cases += [(f"random-{d:g}", lambda law, a, d=d: random_traffic(d, args.duration_s, law, seed=args.seed,
                                                                   along_track=a))
              for d in args.densities]  # fmt: skip
    print("| case | law | aircraft | pairs | LoS (unequipped) | NMAC (unequipped) | LoWC DO-365 (unequipped) | "
          "min range (m) | conflicts (unequipped) | domino | extra path / time | reached goal (unequipped) | "
          "max ground speed (m/s) | wall |")  # fmt: skip
    print("|" + " --- |" * 14)
    out = {}
    for name, make in cases:
        for spec in laws:  # a law, or LAW:drop (its speed held: Sky.along_track)
            law, _, along = spec.partition(":")
            t0 = time.perf_counter()
            result, bare = fly_traffic(make(law, along or "fly"))
            s = traffic_summary(result, bare)
            wall = time.perf_counter() - t0
            law = spec if not along else f"{law}, speed held"
            print(_row(name, law, s, wall), flush=True)
            out[f"{name}-{spec}"] = {k: v for k, v in s.items() if k not in ("aircraft_figures",)} | {"wall_s": wall}
            if args.figures:
                from pncag_fdm.outputs.plotting.traffic import make_traffic_figures

                Path(args.figures).mkdir(parents=True, exist_ok=True)
                fig = make_traffic_figures(result, bare, title=f"{name}, {law}")["tracks"]
                fig.savefig(Path(args.figures) / f"{name}-{spec.replace(':', '-')}.png", dpi=60, format="png")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
