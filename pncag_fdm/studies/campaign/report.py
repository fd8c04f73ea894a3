"""A campaign's statistics as a table: the laws side by side (``DIR/campaign.md``)."""

from __future__ import annotations

from .statistics import MANOEUVRE_COLUMNS


def campaign_table(stats: dict) -> str:
    """The laws of a campaign's statistics side by side, as Markdown (``DIR/campaign.md``, printed by the CLI).

    Per law: P(NMAC) and P(LoWC DO-365) with their 95 % intervals, the risk and loss-of-well-clear ratios
    against ``none`` with their analytic intervals and the induced / resolved events, and the manoeuvres'
    weighted means and 95th percentiles.
    """

    def ci(v, c, f="{:.3g}"):
        if v is None:
            return "n/a"
        return f.format(v) + ("" if not c else " [" + f.format(c[0]) + ", " + f.format(c[1]) + "]")

    def man(e, col):
        m = e.get("manoeuvre", {}).get(col, {})
        return "-" if not m.get("n") else f"{m['mean']:.3g} / {m['p95']:.3g}"

    head = (
        "| law | P(NMAC) | P(LoWC DO-365) | risk ratio | NMAC induced / resolved | LoWC ratio | "
        "LoWC induced / resolved | peak avoidance cmd (m/s^2) | lateral dev. (m) | vertical dev. (m) | "
        "delay to goal (s) |"
    )
    lines = [head, "|" + "---|" * 11]
    for law, e in stats.get("avoidance", {}).items():
        cells = [law, ci(e["p_nmac"], e["p_nmac_ci95"]), ci(e["p_lowc_do365"], e["p_lowc_do365_ci95"])]
        if "risk_ratio" in e:
            cells += [
                ci(e["risk_ratio"], e.get("risk_ratio_ci95")),
                f"{e['induced_nmac']} / {e['resolved_nmac']}",
                ci(e["lowc_ratio"], e.get("lowc_ratio_ci95")),
                f"{e['induced_lowc']} / {e['resolved_lowc']}",
            ]
        else:
            cells += ["-"] * 4
        cells += [man(e, c) for c in MANOEUVRE_COLUMNS[:4]]
        lines.append("| " + " | ".join(cells) + " |")
    note = "Manoeuvres: weighted mean / 95th percentile per flight; intervals: 95 %."
    note += _left_out(stats)
    n_eff = [m.get("n_eff") for e in stats.get("avoidance", {}).values() for m in e.get("manoeuvre", {}).values()]
    n_eff = [x for x in n_eff if x]
    if n_eff:
        note += f" The weights' effective sample size (Kish) is {min(n_eff):.0f} flights"
        note += (
            f" of {stats.get('paired', stats['encounters'] - stats['failed'])}: the weighted figures rest on that many."
        )
    return "\n".join(lines) + "\n\n" + note + "\n"


def _left_out(stats: dict) -> str:
    """The sentence of what the figures leave out and what they are conditional on (empty if nothing)."""
    d = stats.get("draws", {})
    out = ""
    if stats.get("paired") is not None and stats["paired"] < stats["encounters"]:
        out += (
            f" The figures are over the {stats['paired']} of {stats['encounters']} encounters that every law flew:"
            f" {stats.get('failed', 0)} with a failed flight and {stats.get('rejected', 0)} rejected (no draw could"
            " start) are left out."
        )
    if d.get("redrawn"):
        out += (
            f" {d['redrawn']} encounters were drawn again because their first draw could not start"
            f" ({d['refused']} draws refused in all): the probabilities are conditional on a draw that starts."
        )
    return out
