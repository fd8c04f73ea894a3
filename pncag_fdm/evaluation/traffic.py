"""Figures of a traffic run (:class:`pncag_fdm.sim.traffic.TrafficResult`), per pair of aircraft.

A pair counts once (``i < j``, flyers and paths alike) if both were in the sky at some sample together. Per
pair, over the samples both are in the sky:

* **loss of separation** (``los``): the normalized separation
  (:func:`~pncag_fdm.evaluation.metrics.normalized_separation`, the law's safety region: the circle of
  ``safety_radius_m`` for the 2D law, the cylinder with ``safety_half_height_m`` for the 3D one) below 1;
* **NMAC**: horizontal under 500 ft and vertical under 100 ft at once;
* **loss of DO-365 well clear** (:func:`~pncag_fdm.evaluation.metrics.loss_of_well_clear`);
* **conflict**: at some guidance update, the straight-line prediction of the two loses separation within
  ``lookahead_s`` (state-based conflict detection as BlueSky's: the interval in which the horizontal
  separation is below ``safety_radius_m``, overlapping the one in which the vertical separation is below
  ``safety_half_height_m`` for the 3D law, meets ``[0, lookahead_s]``; a pair already inside is in conflict).

Path length and time, over the flyers that reached their goal: ``extra_path_fraction`` is the sum of the
distances they flew over the sum of their straight distances from start to goal, less one;
``extra_time_fraction`` the sum of their flight times over the sum of the straight distances at their start
speeds, less one. A flyer that did not reach its goal counts in neither (the summary counts them).
"""

from __future__ import annotations

import math

import numpy as np

from ..core.standards import DO365, NMAC_HORIZONTAL_M, NMAC_VERTICAL_M
from .metrics import loss_of_well_clear, normalized_separation

__all__ = ["CONFLICT_LOOKAHEAD_S", "conflict_pairs", "pair_figures", "path_figures"]

#: the look-ahead of the conflict figure, s (BlueSky's default ``dtlookahead``: 300 s)
CONFLICT_LOOKAHEAD_S = 300.0


def _region(sky) -> tuple[str, float, float]:
    g = sky.guidance
    return g.law, g.safety_radius_m, g.safety_half_height_m


def pair_figures(result) -> dict:
    """Per pair: whether it shared the sky, lost separation, had an NMAC, lost DO-365 well clear, and its
    minimum range and normalized separation; as ``(A, A)`` arrays (upper triangle) and the minimum over pairs."""
    law, r_p, r_h = _region(result.sky)
    x = result.states
    n_s, n_a, _ = x.shape
    together = np.zeros((n_a, n_a), dtype=bool)
    los = np.zeros((n_a, n_a), dtype=bool)
    nmac = np.zeros((n_a, n_a), dtype=bool)
    lowc = np.zeros((n_a, n_a), dtype=bool)
    min_range = np.full((n_a, n_a), np.inf)
    min_norm = np.full((n_a, n_a), np.inf)
    present = result.present()
    seen = present.any(axis=0)
    first = np.where(seen, np.argmax(present, axis=0), n_s)
    last = np.where(seen, n_s - 1 - np.argmax(present[::-1], axis=0), -1)
    for i in range(n_a - 1):
        if not seen[i]:
            continue
        # the others whose time in the sky meets aircraft i's, over i's samples
        js = i + 1 + np.flatnonzero((first[i + 1 :] <= last[i]) & (last[i + 1 :] >= first[i]))
        if len(js) == 0:
            continue
        s0, s1 = first[i], last[i] + 1
        rel = x[s0:s1, js, :] - x[s0:s1, i : i + 1, :]  # (samples, others, 6): the others relative to aircraft i
        both = present[s0:s1, js] & present[s0:s1, i : i + 1]
        dh = np.hypot(rel[:, :, 0], rel[:, :, 1])
        dz = rel[:, :, 2]
        rng = np.sqrt(dh * dh + dz * dz)
        norm = normalized_separation(dh, dz, law, r_p, r_h)
        with np.errstate(invalid="ignore"):
            wc = loss_of_well_clear(rel[:, :, 0], rel[:, :, 1], rel[:, :, 3], rel[:, :, 4], dz, DO365)
            near = (dh < NMAC_HORIZONTAL_M) & (np.abs(dz) < NMAC_VERTICAL_M)
        together[i, js] = both.any(axis=0)
        los[i, js] = (both & (norm < 1.0)).any(axis=0)
        nmac[i, js] = (both & near).any(axis=0)
        lowc[i, js] = (both & wc).any(axis=0)
        min_range[i, js] = np.where(both, rng, np.inf).min(axis=0)
        min_norm[i, js] = np.where(both, norm, np.inf).min(axis=0)
    shared = together.sum()
    return {
        "together": together, "los": los, "nmac": nmac, "lowc": lowc, "min_range": min_range, "min_norm": min_norm,
        "pairs": int(shared),
        "min_pair_range_m": float(min_range[together].min()) if shared else None,
        "min_normalized_separation": float(min_norm[together].min()) if shared else None,
    }  # fmt: skip


def _entry_interval(p, v, radius):
    """Times ``(t_in, t_out)`` in which ``|p + v t| < radius`` (arrays over the pairs; empty: ``t_in > t_out``)."""
    a = (v * v).sum(axis=-1)
    b = 2.0 * (p * v).sum(axis=-1)
    c = (p * p).sum(axis=-1) - radius * radius
    disc = b * b - 4.0 * a * c
    with np.errstate(divide="ignore", invalid="ignore"):
        root = np.sqrt(np.maximum(disc, 0.0))
        t_in = np.where(a > 0.0, (-b - root) / (2.0 * a), np.where(c < 0.0, -np.inf, np.inf))
        t_out = np.where(a > 0.0, (-b + root) / (2.0 * a), np.where(c < 0.0, np.inf, -np.inf))
    none = (a > 0.0) & (disc <= 0.0)
    return np.where(none, np.inf, t_in), np.where(none, -np.inf, t_out)


def conflict_pairs(result, lookahead_s: float = CONFLICT_LOOKAHEAD_S) -> np.ndarray:
    """``(A, A)`` (upper triangle): the pairs in conflict at some guidance update (see the module)."""
    if not (math.isfinite(lookahead_s) and lookahead_s > 0.0):
        raise ValueError(f"lookahead_s must be a positive finite number, got {lookahead_s!r}")
    law, r_p, r_h = _region(result.sky)
    n_a = result.states.shape[1]
    out = np.zeros((n_a, n_a), dtype=bool)
    for s in result.update_samples:
        on = np.flatnonzero(np.isfinite(result.states[s, :, 0]))  # the aircraft in the sky then
        if len(on) < 2:
            continue
        x = result.states[s, on]
        iu = np.triu_indices(len(on), 1)
        rel = x[None, :, :] - x[:, None, :]  # j relative to i
        p, v = rel[iu][:, :3], rel[iu][:, 3:]
        t_in, t_out = _entry_interval(p[:, :2], v[:, :2], r_p)
        if law == "3d":  # the vertical interval: |dz + dvz t| < R_h
            dz, dvz = p[:, 2], v[:, 2]
            with np.errstate(divide="ignore", invalid="ignore"):
                ta, tb = (-r_h - dz) / dvz, (r_h - dz) / dvz
            inside = np.abs(dz) < r_h
            z_in = np.where(dvz != 0.0, np.minimum(ta, tb), np.where(inside, -np.inf, np.inf))
            z_out = np.where(dvz != 0.0, np.maximum(ta, tb), np.where(inside, np.inf, -np.inf))
            t_in, t_out = np.maximum(t_in, z_in), np.minimum(t_out, z_out)
        hit = (t_in < t_out) & (t_out > 0.0) & (t_in <= lookahead_s)
        out[on[iu[0][hit]], on[iu[1][hit]]] = True
    return out


def path_figures(result) -> dict:
    """Per flyer: the distance flown, its straight progress (see the module), m, its time in the sky, s, and
    whether it reached its goal; and, over the flyers that reached it, ``extra_path_fraction`` (the distance
    flown over the straight distance from start to goal, less one) and ``extra_time_fraction`` (the time in the
    sky over the straight distance at the flyer's start speed, less one); ``None`` if none reached it."""
    flown, progress, times = [], [], []
    for i, a in enumerate(result.sky.flyers):
        live = np.flatnonzero(np.isfinite(result.states[:, i, 0]))
        if len(live) == 0:
            flown.append(0.0)
            progress.append(0.0)
            times.append(0.0)
            continue
        xi = result.states[live, i, :3]
        flown.append(float(np.sqrt((np.diff(xi, axis=0) ** 2).sum(axis=1)).sum()))
        goal = np.asarray(a.goal_m)
        progress.append(float(np.linalg.norm(goal - xi[0]) - np.linalg.norm(goal - xi[-1])))
        times.append(float(result.t_s[live[-1]] - result.t_s[live[0]]))
    reached = [r == "goal" for r in result.end_reasons]
    done = [i for i, ok in enumerate(reached) if ok]
    straight = sum(progress[i] for i in done)
    nominal = sum(progress[i] / result.sky.flyers[i].speed_mps for i in done)
    return {
        "flown_m": flown,
        "progress_m": progress,
        "time_s": times,
        "reached": reached,
        "extra_path_fraction": sum(flown[i] for i in done) / straight - 1.0 if straight > 0.0 else None,
        "extra_time_fraction": sum(times[i] for i in done) / nominal - 1.0 if nominal > 0.0 else None,
    }
