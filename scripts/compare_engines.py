"""A campaign's encounters flown on the compiled path and on the scalar one: the same rows, law by law.

Each encounter of the campaign file (``--first`` to ``--first + --count - 1``, any ``--seed``) is flown with
every law of its ``avoidance`` twice, in this process, as a campaign flies it (``fly_encounter``): once with
``campaign.compiled`` on, once off. Every column of every row is compared (floats within 1e-9 relative to
max(1, |scalar|), the compiled path's standard; everything else equal, ``engine`` aside). Prints, per law,
the flights compared, the ones that differ with their first keys, the worst relative difference, and each
path's wall time. Exit status 1 if any row differs.

    python scripts/compare_engines.py docs/campaign/mitll-2d-wellclear-radar.toml --count 1000 --seed 7
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import time

from pncag_fdm.studies.campaign import encounter_model, load_campaign
from pncag_fdm.studies.campaign.flying import fly_encounter


def _differences(a: dict, b: dict) -> tuple[list, float]:
    """The keys where rows ``a`` (scalar) and ``b`` (compiled) differ, and the worst relative float difference."""
    bad, worst = [], 0.0
    for key in sorted(set(a) | set(b)):
        if key == "engine":
            continue
        x, y = a.get(key, "missing"), b.get(key, "missing")
        if isinstance(x, float) and isinstance(y, float):
            if math.isnan(x) and math.isnan(y):
                continue
            rel = (
                abs(x - y) / max(1.0, abs(x))
                if math.isfinite(x) and math.isfinite(y)
                else (0.0 if x == y else math.inf)
            )
            worst = max(worst, rel)
            if rel > 1e-9:
                bad.append(key)
        elif x != y:
            bad.append(key)
    return bad, worst


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("config", help="a point-mass campaign file")
    ap.add_argument("--count", type=int, default=100, help="encounters (default 100)")
    ap.add_argument("--first", type=int, default=0, help="the first encounter (default 0)")
    ap.add_argument("--seed", type=int, help="the campaign's seed instead of its file's")
    args = ap.parse_args(argv)
    cfg = load_campaign(args.config)
    if cfg.model != "point-mass":
        print(f"{args.config}: campaign.model: expected 'point-mass' (the compiled path flies the point mass)",
              file=sys.stderr)  # fmt: skip
        return 2
    if args.count < 1 or args.first < 0:
        print("--count: expected at least 1, --first: at least 0", file=sys.stderr)
        return 2
    if args.seed is not None:
        cfg = dataclasses.replace(cfg, seed=args.seed)
    fast, slow = dataclasses.replace(cfg, compiled=True), dataclasses.replace(cfg, compiled=False)
    model = encounter_model(cfg)
    per_law = {a: {"flights": 0, "differ": [], "worst": 0.0, "compiled": 0} for a in cfg.avoidance}
    wall = {"compiled": 0.0, "scalar": 0.0}
    for i in range(args.first, args.first + args.count):
        t0 = time.perf_counter()
        rows_fast = fly_encounter(fast, i, model)
        t1 = time.perf_counter()
        rows_slow = fly_encounter(slow, i, model)
        wall["compiled"] += t1 - t0
        wall["scalar"] += time.perf_counter() - t1
        for a, b in zip(rows_slow, rows_fast, strict=True):
            law = per_law[a["avoidance"]]
            law["flights"] += 1
            law["compiled"] += b["engine"] == "compiled"
            bad, worst = _differences(a, b)
            law["worst"] = max(law["worst"], worst)
            if bad:
                law["differ"].append((i, bad[:4]))
    print(f"{cfg.name}: encounters {args.first}-{args.first + args.count - 1}, seed {cfg.seed}, sensor {cfg.sensor}")
    for law, s in per_law.items():
        first = "; ".join(f"{i}: {', '.join(keys)}" for i, keys in s["differ"][:5])
        print(f"  {law}: {s['flights']} flights ({s['compiled']} compiled), {len(s['differ'])} differ"
              f"{' (' + first + ')' if first else ''}, worst relative difference {s['worst']:.2e}")  # fmt: skip
    print(f"  wall: compiled {wall['compiled']:.1f} s, scalar {wall['scalar']:.1f} s")
    return 1 if any(s["differ"] for s in per_law.values()) else 0


if __name__ == "__main__":
    sys.exit(main())
