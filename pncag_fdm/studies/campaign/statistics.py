"""A campaign's statistics per avoidance law: probabilities, paired ratios, manoeuvres, what is left out."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .folder import read_rows

#: the well-clear and NMAC events the statistics are computed for
EVENTS = ("nmac", "lowc_do365", "lowc_f3442")


#: the per-flight figures of a manoeuvre's size summarized per law (weighted mean, median, 95th percentile)
MANOEUVRE_COLUMNS = (
    "max_accel_cmd_avoidance_mps2",
    "max_lateral_deviation_m",
    "max_vertical_deviation_m",
    "goal_delay_s",
    "time_in_avoidance_s",
)


def summarize_campaign(out: str | Path, *, bootstrap: int = 2000, encounters=None) -> dict:
    """The statistics of a campaign folder (module docstring), per avoidance law against ``none``.

    ``encounters`` (a set of encounter ids) restricts them to those encounters, e.g. the ones two
    campaigns share (``scripts/compare_campaigns.py``).
    """
    rows = read_rows(out)
    if encounters is not None:
        rows = [r for r in rows if r["encounter"] in encounters]
    return summarize_rows(rows, bootstrap=bootstrap)


def _number(value) -> float:
    return math.nan if value is None else float(value)


def summarize_rows(rows: list[dict], *, bootstrap: int = 2000) -> dict:
    """:func:`summarize_campaign` of a list of rows."""
    from ...evaluation.statistics import ratio, weighted_proportion, weighted_summary

    by_law: dict[str, dict[int, dict]] = {}
    for r in rows:
        by_law.setdefault(r["avoidance"], {})[r["encounter"]] = r
    encounters = sorted({r["encounter"] for r in rows})
    rejected = {r["encounter"] for r in rows if r.get("rejected")}
    failed = {r["encounter"] for r in rows if r.get("error") and r["encounter"] not in rejected}
    good = [i for i in encounters if i not in failed and i not in rejected]
    first = {r["encounter"]: r for r in rows}  # one row per encounter (its laws' rows share its draws)
    redrawn = sum(1 for i in good if (first[i].get("draw") or 0) > 0)
    refused = sum(first[i].get("draw") or 0 for i in encounters) + len(rejected)
    stats: dict = {
        "encounters": len(encounters),
        "failed": len(failed),
        "rejected": len(rejected),
        "paired": len(good),
        "draws": {"redrawn": redrawn, "refused": refused, "rejected": len(rejected)},
        "failed_flights": {
            law: sum(1 for r in t.values() if r.get("error") and not r.get("rejected")) for law, t in by_law.items()
        },  # fmt: skip
        "avoidance": {},
    }
    if not good:
        return stats
    w = np.array([by_law[next(iter(by_law))][i]["weight"] for i in good], dtype=float)
    rng = np.random.default_rng(np.random.SeedSequence(0))
    base = by_law.get("none")
    for law, table in by_law.items():
        entry: dict = {"flights": len(good)}
        for ev in EVENTS:
            x = np.array([bool(table[i][ev]) for i in good])
            p = weighted_proportion(x, w)
            entry[f"p_{ev}"], entry[f"p_{ev}_ci95"] = p.p, list(p.ci95)
        if base is not None and law != "none":
            for ev, label in (("nmac", "risk_ratio"), ("lowc_do365", "lowc_ratio"), ("lowc_f3442", "lowc_f3442_ratio")):
                a = np.array([bool(table[i][ev]) for i in good])
                b = np.array([bool(base[i][ev]) for i in good])
                r = ratio(a, b, w, rng=rng, bootstrap=bootstrap)
                entry[label] = r.ratio
                entry[f"{label}_ci95"] = None if r.ci95_analytic is None else list(r.ci95_analytic)
                entry[f"{label}_ci95_bootstrap"] = None if r.ci95_bootstrap is None else list(r.ci95_bootstrap)
                short = {"nmac": "nmac", "lowc_do365": "lowc"}.get(ev, ev)
                entry[f"induced_{short}"], entry[f"resolved_{short}"] = r.induced, r.resolved
                entry.setdefault("warnings", []).extend(f"{label}: {m}" for m in r.warnings)
        entry["manoeuvre"] = {
            col: weighted_summary([_number(table[i].get(col)) for i in good], w) for col in MANOEUVRE_COLUMNS
        }
        stats["avoidance"][law] = entry
    return stats
