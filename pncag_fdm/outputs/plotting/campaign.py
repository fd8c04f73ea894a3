"""The figures of a campaign: separations, outcomes, ratios, manoeuvres."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from .common import new_figure, save_figures

#: at most about this many kept-clear encounters drawn in a campaign's HMD-VMD scatter
MAX_SCATTER = 10_000


#: a campaign's figures, in the order they are built and written (a figure its campaign cannot draw, such as
#: ``hmd_vmd`` without an unequipped and an equipped law, is left out)
CAMPAIGN_FIGURES = ("separation", "hmd_vmd", "risk_ratio", "manoeuvre")


@dataclass(frozen=True)
class CampaignData:
    """What a campaign's figures are drawn from: its good rows by law and encounter, and its statistics."""

    laws: list[str]  # ``none`` first
    by: dict[str, dict[int, dict]]  # law -> encounter -> row
    stats: dict

    @classmethod
    def of(cls, rows: list[dict], stats: dict) -> CampaignData:
        good = [r for r in rows if not r.get("error")]
        laws = sorted({r["avoidance"] for r in good}, key=lambda a: (a != "none", a))
        by = {a: {r["encounter"]: r for r in good if r["avoidance"] == a} for a in laws}
        return cls(laws, by, stats)

    @property
    def equipped(self) -> list[str]:
        return [a for a in self.laws if a != "none"]

    def manoeuvre(self, law: str, column: str) -> dict:
        return self.stats["avoidance"].get(law, {}).get("manoeuvre", {}).get(column, {})


def _fig_separation(d: CampaignData) -> Figure:
    fig, ax = new_figure("Minimum horizontal range, weighted by the encounters' importance weights")
    ax = ax[0][0]
    values = [np.array([r["min_horizontal_range_m"] for r in d.by[a].values()]) for a in d.laws]
    top = max((float(np.nanpercentile(v, 99)) for v in values if len(v)), default=1.0)
    bins = np.linspace(0.0, max(top, 1.0), 60)
    for a, v in zip(d.laws, values, strict=True):
        w = np.array([r["weight"] for r in d.by[a].values()])
        ax.hist(np.clip(v, 0.0, bins[-1]), bins=bins, weights=w / w.sum(), histtype="step", lw=1.5, label=a)
    ax.set_xlabel("minimum horizontal range, m")
    ax.set_ylabel("weighted fraction of encounters")
    ax.legend()
    return fig


def _fig_hmd_vmd(d: CampaignData) -> Figure | None:
    if "none" not in d.by or not d.equipped:
        return None
    fig, axes = new_figure("Unequipped HMD and VMD, and the outcome with each law", 1, len(d.equipped))
    for ax, law in zip(axes[0], d.equipped, strict=True):
        common = [i for i in d.by["none"] if i in d.by[law]]
        hmd = np.array([_row_figure(d.by["none"][i], "hmd_m") for i in common])
        vmd = np.array([_row_figure(d.by["none"][i], "vmd_m") for i in common])
        eq = [d.by[law][i] for i in common]
        nmac = np.array([bool(r["nmac"]) for r in eq], dtype=bool)
        lowc = np.array([bool(r["lowc_do365"]) for r in eq], dtype=bool) & ~nmac
        clear = ~(nmac | lowc)
        # a large campaign draws every k-th kept-clear encounter (the counts are of all of them), so the
        # figure stays small; the events are all drawn
        k = max(1, int(clear.sum()) // MAX_SCATTER)
        shown = clear & (np.cumsum(clear) % k == 0)
        for mask, count, label, style in (
            (shown, clear.sum(), "kept well clear" + (f", every {k}th shown" if k > 1 else ""), "."),
            (lowc, lowc.sum(), "lost DO-365 well clear", "x"),
            (nmac, nmac.sum(), "NMAC", "o"),
        ):
            if mask.any():
                ax.plot(hmd[mask], vmd[mask], style, ms=3, label=f"{label} ({int(count)})")
        ax.set_title(law)
        ax.set_xlabel("unequipped HMD, m")
        ax.set_ylabel("unequipped VMD, m")
        ax.legend(fontsize="small")
    return fig


def _fig_risk_ratio(d: CampaignData) -> Figure | None:
    if "none" not in d.by or not d.equipped:
        return None
    fig, ax = new_figure("Risk ratios against the unequipped flights, 95 % intervals")
    ax = ax[0][0]
    labels, ys, lo, hi = [], [], [], []
    for a in d.equipped:
        e = d.stats["avoidance"].get(a, {})
        for key, name in (("risk_ratio", "NMAC"), ("lowc_ratio", "LoWC DO-365")):
            if e.get(key) is None:
                continue
            ci = e.get(f"{key}_ci95") or [e[key], e[key]]
            labels.append(f"{a}: {name}")
            ys.append(e[key])
            lo.append(e[key] - ci[0])
            hi.append(ci[1] - e[key])
    if ys:
        ax.errorbar(range(len(ys)), ys, yerr=[lo, hi], fmt="o", capsize=6)
    ax.axhline(1.0, color="0.5", lw=0.8, ls="--")
    ax.set_xlim(-0.5, max(len(ys), 1) - 0.5)
    ax.set_xticks(range(len(labels)), labels)
    ax.set_ylabel("ratio (equipped / unequipped)")
    ax.set_ylim(bottom=0.0)
    return fig


def _fig_manoeuvre(d: CampaignData) -> Figure | None:
    panels = [(c, label) for c, label in MANOEUVRE_FIGURES if any(d.manoeuvre(a, c).get("n") for a in d.laws)]
    if not panels:
        return None
    fig, axes = new_figure("Manoeuvres: weighted mean (bar) and 95th percentile (mark) per flight", 1, len(panels))
    for ax, (col, label) in zip(axes[0], panels, strict=True):
        for j, a in enumerate(d.laws):
            m = d.manoeuvre(a, col)
            if not m.get("n"):
                continue
            ax.bar(j, m["mean"], color=f"C{j}", label=a)
            ax.plot([j], [m["p95"]], "k_", ms=18, mew=2)
        ax.set_xticks(range(len(d.laws)), d.laws)
        ax.set_title(label, fontsize="medium")
    return fig


_CAMPAIGN_BUILDERS = {
    "separation": _fig_separation,
    "hmd_vmd": _fig_hmd_vmd,
    "risk_ratio": _fig_risk_ratio,
    "manoeuvre": _fig_manoeuvre,
}


def make_campaign_figures(rows: list[dict], stats: dict) -> dict[str, Figure]:
    """A campaign's figures (:data:`CAMPAIGN_FIGURES`) from its rows and its statistics
    (:func:`pncag_fdm.studies.campaign.summarize_campaign`).

    * ``separation``: weighted histograms of the minimum horizontal range, each law against ``none``;
    * ``hmd_vmd``: the unequipped encounters' HMD and VMD at closest approach, marked by the equipped
      outcome (NMAC, loss of DO-365 well clear, or neither), one panel per equipped law;
    * ``risk_ratio``: each equipped law's risk ratio and loss-of-well-clear ratio with their analytic 95 %
      intervals;
    * ``manoeuvre``: per law the weighted mean and 95th percentile of the peak avoidance command, the
      lateral and vertical deviations and the delay to the goal (the statistics' ``manoeuvre`` entries,
      :data:`MANOEUVRE_FIGURES`).
    """
    data = CampaignData.of(rows, stats)
    figures = {name: _CAMPAIGN_BUILDERS[name](data) for name in CAMPAIGN_FIGURES}
    return {name: fig for name, fig in figures.items() if fig is not None}


#: the campaign statistics' manoeuvre figures drawn by :func:`make_campaign_figures`, and their labels
MANOEUVRE_FIGURES = (
    ("max_accel_cmd_avoidance_mps2", "peak avoidance\ncommand, m/s^2"),
    ("max_lateral_deviation_m", "lateral\ndeviation, m"),
    ("max_vertical_deviation_m", "vertical\ndeviation, m"),
    ("goal_delay_s", "delay to\nthe goal, s"),
)


def _row_figure(row: dict, key: str) -> float:
    """A row's figure, from the closest intruder's column in rows written before the top-level one existed."""
    value = row.get(key)
    return float(row[f"int0_{key}"] if value is None else value)


def plot_campaign(rows: list[dict], stats: dict, out_dir) -> list[Path]:
    """Write :func:`make_campaign_figures` as PNG files in ``out_dir`` (all or none)."""
    return save_figures(make_campaign_figures(rows, stats), out_dir)
