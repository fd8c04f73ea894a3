"""Figures of finished runs (PNG, matplotlib's Agg renderer, no display needed).

This is the only package of pncag_fdm that imports matplotlib, and it uses the
object-oriented API only (``matplotlib.figure.Figure`` with a ``FigureCanvasAgg``):
it never touches pyplot's global figure manager or the process-wide backend.
Plotting consumes :class:`~pncag_fdm.outputs.runio.RunData` and never runs a simulation.

Every figure is :data:`FIG_SIZE_PX` = 1200 x 800 pixels (12 x 8 in at
:data:`DPI` = 100). Time series longer than :data:`MAX_POINTS` samples are drawn
from a min/max decimation: in each of a few thousand buckets the samples holding
the minimum and the maximum of every series of the figure are kept (with the first
and last samples, and every change of a discrete signal), so the extremes a reader
looks for (the minimum separation, the peak acceleration) are drawn exactly.

Figures of one run (:func:`plot_run`, file names in :data:`RUN_FIGURES`)
    ``top_view.png``
        Ground track (east, north, km) of the ownship, with its avoidance segments
        highlighted, the intruders' tracks, the safety circle of radius ``R_p`` about
        each intruder at the ownship's closest approach to it, start and goal.
    ``altitude.png``
        Altitude of the ownship and the intruders vs time, with the intruders' safety
        band ``z +- R_h`` (3D law), the goal altitude and the avoidance intervals.
    ``separation.png``
        Range, horizontal range (and vertical separation, 3D) vs time, with ``R_p``
        (and ``R_h``), log scale from 1 m; below, the normalized separation with the
        1.0 line and its minimum marked, log scale.
    ``acceleration.png``
        Commanded ``a_h``, ``a_v``; the commanded ENU vector and, when the run has
        those columns (JSBSim), the achieved acceleration, per axis.
    ``mode_timeline.png``
        Mode, avoidance plane, threat index and side vs time.

Figures comparing runs of one scenario (:func:`plot_comparison`, :data:`COMPARISON_FIGURES`)
    ``comparison_top_view.png``, ``comparison_altitude.png``,
    ``comparison_normalized_separation.png`` (the minimum over the intruders) and
    ``comparison_acceleration.png`` (commanded solid, achieved dashed, per axis).

Every plotted series carries a ``gid`` naming it (for instance ``normalized:int0``,
``own_track``, ``a_cmd:x``), so a test or a caller can read back exactly what was
drawn from the figures returned by :func:`make_run_figures` and
:func:`make_comparison_figures`.

The package by section: :mod:`.common` (size, decimation, helpers, saving), :mod:`.run`,
:mod:`.comparison`, :mod:`.campaign` and :mod:`.sweep`.
"""

from .campaign import CAMPAIGN_FIGURES, MANOEUVRE_FIGURES, MAX_SCATTER, make_campaign_figures, plot_campaign
from .common import (
    ACHIEVED_ACCEL_COLUMNS,
    COMMAND_ACCEL_COLUMNS,
    COMPARISON_FIGURES,
    DPI,
    FIG_SIZE_IN,
    FIG_SIZE_PX,
    MAX_POINTS,
    RUN_FIGURES,
    keep_indices,
)
from .comparison import make_comparison_figures, plot_comparison
from .run import make_run_figures, plot_run
from .sweep import SWEEP_FIGURES, SWEEP_LOG_SPAN, make_sweep_figures, plot_sweep

__all__ = [
    "ACHIEVED_ACCEL_COLUMNS",
    "CAMPAIGN_FIGURES",
    "COMMAND_ACCEL_COLUMNS",
    "COMPARISON_FIGURES",
    "DPI",
    "FIG_SIZE_IN",
    "FIG_SIZE_PX",
    "MANOEUVRE_FIGURES",
    "MAX_POINTS",
    "MAX_SCATTER",
    "RUN_FIGURES",
    "SWEEP_FIGURES",
    "SWEEP_LOG_SPAN",
    "keep_indices",
    "make_campaign_figures",
    "make_comparison_figures",
    "make_run_figures",
    "make_sweep_figures",
    "plot_campaign",
    "plot_comparison",
    "plot_run",
    "plot_sweep",
]
