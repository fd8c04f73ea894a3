"""The encounter model's dynamic Bayesian network sampled by a compiled loop (numba).

One second of an aircraft's controls is three draws from the transition network and up to three
continuous values: a Python loop of a few thousand calls per track, which cost more than flying an
encounter on the compiled path. :func:`dynamic_controls` is that loop compiled, drawing from the caller's
``numpy.random.Generator`` itself (numba shares its bit generator and draws ``random()`` and
``uniform()`` as NumPy does), so a track is the same, draw for draw, as the loop it replaces, which
:func:`pncag_fdm.encounters.model.reference_controls` keeps (for the tests, and as the benchmark's
baseline). :class:`TransitionTables` holds the network's tables as flat arrays.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit


@dataclass(frozen=True)
class TransitionTables:
    """The transition network and the dynamic variables' bins, as the arrays :func:`dynamic_controls` reads.

    Attributes
    ----------
    n:
        Number of initial variables (the transition variables are ``n .. n + K - 1``).
    dyn:
        ``(K,)`` the initial variable each transition variable updates.
    parents, radix, nparents:
        ``(K, P)`` each transition node's parents (indices into the full state of ``n + K`` bins) and
        their bin counts, padded; ``(K,)`` how many each has.
    offsets, nbins:
        ``(K,)`` where each node's ``(q, r)`` cumulative table starts in ``cdf`` and its ``r``.
    cdf:
        The nodes' cumulative tables, row-major (one row per parent configuration), concatenated.
    empty_offsets, empty:
        Where each node's column flags start, and the flags (a configuration with no counts).
    edges, nedges:
        ``(K, E)`` the bin edges of each dynamic variable, padded; ``(K,)`` their count (0: no edges).
    resample:
        ``(K,)`` each dynamic variable's resample rate.
    """

    n: int
    dyn: np.ndarray
    parents: np.ndarray
    radix: np.ndarray
    nparents: np.ndarray
    offsets: np.ndarray
    nbins: np.ndarray
    cdf: np.ndarray
    empty_offsets: np.ndarray
    empty: np.ndarray
    edges: np.ndarray
    nedges: np.ndarray
    resample: np.ndarray

    @classmethod
    def of(cls, n: int, dynamic, transition, boundaries, resample_rates) -> TransitionTables:
        """The tables of a model's ``transition`` nodes, its ``dynamic`` variables, their bins and rates."""
        k = len(transition)
        width = max((len(nd.parents) for nd in transition), default=0) or 1
        parents = np.zeros((k, width), np.int64)
        radix = np.ones((k, width), np.int64)
        nparents = np.zeros(k, np.int64)
        offsets, nbins, empty_offsets = (np.zeros(k, np.int64) for _ in range(3))
        cdfs, empties = [], []
        pos = epos = 0
        for i, nd in enumerate(transition):
            nparents[i] = len(nd.parents)
            parents[i, : len(nd.parents)] = nd.parents
            radix[i, : len(nd.radix)] = nd.radix
            offsets[i], nbins[i], empty_offsets[i] = pos, nd.cdf.shape[1], epos
            cdfs.append(np.ascontiguousarray(nd.cdf, float).ravel())
            empties.append(np.asarray(nd.empty, bool))
            pos += nd.cdf.size
            epos += nd.empty.size
        ewidth = max((len(b) for b in (boundaries[i] for i in dynamic) if b is not None), default=1)
        edges = np.full((k, ewidth), np.nan)
        nedges = np.zeros(k, np.int64)
        for d, i in enumerate(dynamic):
            b = boundaries[i]
            if b is not None:
                edges[d, : len(b)] = b
                nedges[d] = len(b)
        return cls(
            n, np.asarray(dynamic, np.int64), parents, radix, nparents, offsets, nbins, np.concatenate(cdfs),
            empty_offsets, np.concatenate(empties), edges, nedges,
            np.array([resample_rates[i] for i in dynamic], float),
        )  # fmt: skip

    def controls(self, rng: np.random.Generator, state, values, duration_s: int) -> np.ndarray:
        """``(K, duration_s)`` controls from the initial ``state`` (bins) and ``values`` (:func:`dynamic_controls`)."""
        full = np.array(list(state) + [0] * len(self.dyn), np.int64)
        return dynamic_controls(
            rng, full, np.array(values, float), duration_s, self.n, self.dyn, self.parents, self.radix,
            self.nparents, self.offsets, self.nbins, self.cdf, self.empty_offsets, self.empty, self.edges,
            self.nedges, self.resample,
        )  # fmt: skip


@njit(cache=True)
def _value(rng, edges, nedges, d, k):
    """A continuous value of dynamic variable ``d`` in bin ``k``: uniform in the bin, 0 in one that straddles 0."""
    if nedges[d] == 0:
        return float(k + 1)
    lo, hi = edges[d, k], edges[d, k + 1]
    if lo < 0.0 < hi:
        return 0.0
    return rng.uniform(lo, hi)


@njit(cache=True)
def dynamic_controls(
    rng, full, values, duration, n, dyn, parents, radix, nparents, offsets, nbins, cdf, empty_offsets, empty,
    edges, nedges, resample,
):  # fmt: skip
    """The controls of ``duration`` seconds: at each second record ``values``, draw each transition variable
    from the current (partly updated) state (a configuration with no counts keeps the bin), and give a
    variable whose bin changed a new value, or one that kept it a new value at its resample rate."""
    k_count = dyn.shape[0]
    out = np.empty((k_count, duration))
    for t in range(duration):
        for d in range(k_count):
            out[d, t] = values[d]
        for k in range(k_count):
            j, m = 0, 1
            for q in range(nparents[k]):
                j += full[parents[k, q]] * m
                m *= radix[k, q]
            if empty[empty_offsets[k] + j]:
                full[n + k] = full[dyn[k]]
            else:
                r = nbins[k]
                start = offsets[k] + j * r
                full[n + k] = np.searchsorted(cdf[start : start + r], rng.random(), side="right")
        for d in range(k_count):
            i = dyn[d]
            new = full[n + d]
            if new != full[i]:
                full[i] = new
                values[d] = _value(rng, edges, nedges, d, new)
            elif rng.random() < resample[d]:
                values[d] = _value(rng, edges, nedges, d, new)
    return out
