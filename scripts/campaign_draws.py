"""How a campaign's draws start, counted without flying: the draws that must be drawn again or rejected.

A draw whose intruder starts inside the ownship's safety region cannot be flown; the campaign draws it
again or rejects it (``campaign.unstartable``, README "Draws that cannot start"). This counts them for
the first N encounters of a campaign file (default all), so that a campaign's ranges can be checked
before it flies, and prints one line per figure.

    python scripts/campaign_draws.py CONFIG.toml [--encounters N] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import sys
import time

from pncag_fdm.core.errors import PncagError
from pncag_fdm.studies.campaign import draw_census, load_campaign


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("config", help="a campaign file")
    ap.add_argument("--encounters", type=int, help="count the first N encounters only (default: all)")
    ap.add_argument("--json", metavar="FILE", help="also write the counts as JSON")
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    args = ap.parse_args(argv)
    try:
        if args.encounters is not None and args.encounters < 1:
            raise PncagError(f"--encounters {args.encounters}: expected at least 1")
        cfg = load_campaign(args.config)
        t0 = time.perf_counter()
        c = draw_census(cfg, args.encounters, progress=not args.quiet)
        wall = time.perf_counter() - t0
    except PncagError as exc:
        print(f"campaign_draws: error: {exc}", file=sys.stderr)
        return 2
    n = c["encounters"]
    print(f"encounters: {n} (policy {cfg.unstartable}, max_draws {cfg.max_draws})")
    print(f"starting at the first draw: {c['by_draw'].get(0, 0)} ({c['by_draw'].get(0, 0) / n:.4%})")
    print(f"redrawn: {c['redrawn']} ({c['redrawn'] / n:.4%}); by draw: {c['by_draw']}")
    print(f"rejected: {c['rejected']}")
    print(f"draws that raised: {c['failed']}" + (f" (first: {c['error']})" if c["error"] else ""))
    print(f"wall time: {wall:.1f} s ({n / wall:.0f} encounters/s)")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump({**c, "config": args.config, "policy": cfg.unstartable}, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
