"""Figures of a traffic run (:func:`pncag_fdm.studies.traffic.fly_traffic`): the tracks seen from above.

``tracks.png``: each flyer's ground track (east, north, km), its avoidance stretches drawn heavier, and the
same aircraft unequipped dashed and grey beside it; the paths' tracks dotted. A super-conflict's tracks are
its flower. Series carry ``gid`` names (``track:NAME``, ``unequipped:NAME``, ``path:NAME``).
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from .common import KM, new_figure

__all__ = ["make_traffic_figures"]

#: the longest track drawn, samples (every k-th sample kept beyond it, with the last)
MAX_TRACK_POINTS = 2000


def _thin(n: int) -> np.ndarray:
    k = max(1, -(-n // MAX_TRACK_POINTS))
    idx = np.arange(0, n, k)
    return idx if idx[-1] == n - 1 else np.append(idx, n - 1)


def make_traffic_figures(result, unequipped=None, *, title: str = "") -> dict[str, Figure]:
    """The figures (see the module) of ``result``, with the same sky flown ``unequipped`` beside it (optional)."""
    fig, axes = new_figure(title or "traffic: ground tracks")
    ax = axes[0][0]
    names = result.sky.names
    n_f = len(result.sky.flyers)
    cmap = [f"C{i % 10}" for i in range(len(names))]
    updates = result.update_samples
    for i in range(len(names)):
        x = result.states[:, i]
        keep = np.flatnonzero(np.isfinite(x[:, 0]))
        if len(keep) == 0:
            continue
        idx = keep[_thin(len(keep))]
        if i >= n_f:
            ax.plot(x[idx, 0] * KM, x[idx, 1] * KM, ":", color="0.4", lw=1.0, gid=f"path:{names[i]}")
            continue
        if unequipped is not None:
            y = unequipped.states[:, i]
            k2 = np.flatnonzero(np.isfinite(y[:, 0]))
            if len(k2):
                j = k2[_thin(len(k2))]
                ax.plot(y[j, 0] * KM, y[j, 1] * KM, "--", color="0.7", lw=0.8, gid=f"unequipped:{names[i]}")
        ax.plot(x[idx, 0] * KM, x[idx, 1] * KM, "-", color=cmap[i], lw=0.9, gid=f"track:{names[i]}")
        mode = result.commands[:, i, 0]
        avoiding = np.flatnonzero(mode > 0)
        if len(avoiding):
            s = updates[avoiding]
            s = s[np.isfinite(x[s, 0])]
            ax.plot(x[s, 0] * KM, x[s, 1] * KM, ".", color=cmap[i], ms=2.0, gid=f"avoiding:{names[i]}")
        ax.plot(x[keep[0], 0] * KM, x[keep[0], 1] * KM, "o", color=cmap[i], ms=3.0)
    ax.set_xlabel("east (km)")
    ax.set_ylabel("north (km)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    return {"tracks": fig}
