"""Campaigns side by side on the encounters they share: the same statistics for each folder.

Two campaigns with the same seed and encounter source fly the same encounters (encounter ``i`` depends on
``(seed, i)`` alone), e.g. a 500-encounter JSBSim campaign and the first 500 encounters of a point-mass
one. This prints, for each folder, the weighted P(NMAC), P(LoWC DO-365), risk ratio and LoWC ratio with
their 95 % intervals and the induced and resolved counts, computed on the common encounters only.

    python scripts/compare_campaigns.py DIR [DIR ...] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import sys

from pncag_fdm.studies.campaign import read_rows, summarize_rows


def _fmt(v, ci):
    if v is None:
        return "n/a"
    return f"{v:.3g} [{ci[0]:.3g}, {ci[1]:.3g}]" if ci else f"{v:.3g}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("folders", nargs="+", help="campaign folders")
    ap.add_argument("--json", metavar="FILE", help="also write the statistics as JSON")
    args = ap.parse_args(argv)
    rows = {f: read_rows(f) for f in args.folders}
    common = set.intersection(*({r["encounter"] for r in rs if not r.get("error")} for rs in rows.values()))
    if not common:
        print("the folders share no encounter", file=sys.stderr)
        return 2
    out = {}
    print(f"{len(common)} common encounters")
    for f, rs in rows.items():
        st = summarize_rows([r for r in rs if r["encounter"] in common])
        out[f] = st
        for law, e in st["avoidance"].items():
            line = f"{f}  {law:6s} P(NMAC) {_fmt(e['p_nmac'], e['p_nmac_ci95'])}"
            line += f"  P(LoWC) {_fmt(e['p_lowc_do365'], e['p_lowc_do365_ci95'])}"
            if "risk_ratio" in e:
                line += f"  risk ratio {_fmt(e['risk_ratio'], e['risk_ratio_ci95'])}"
                line += f" (induced {e['induced_nmac']}, resolved {e['resolved_nmac']})"
                line += f"  LoWC ratio {_fmt(e['lowc_ratio'], e['lowc_ratio_ci95'])}"
                line += f" (induced {e['induced_lowc']}, resolved {e['resolved_lowc']})"
            print(line)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(out, fh, indent=2)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
