"""Campaign statistics: weighted event probabilities and risk ratios with 95 % intervals.

A campaign flies ``n`` encounters drawn independently (from an encounter model, with importance
weights ``w_i``; 1 for a plain random draw), each once unequipped and once with an avoidance law.
For an event (NMAC, loss of well clear) with indicators ``a_i`` (equipped) and ``b_i``
(unequipped) on the same encounters:

* the weighted probability ``p = sum w a / sum w``, with a Wilson score interval on the effective
  sample size ``n_eff = (sum w)^2 / sum w^2`` (Kish), which is the plain Wilson interval when every
  weight is equal;
* the ratio ``R = sum w a / sum w b`` (the risk ratio for NMAC, the loss-of-well-clear ratio for a
  loss of well clear; REFERENCE.md section 3), with two intervals:

  - *analytic*: the delta method on ``log R`` for a ratio of two totals estimated on the same
    encounters (paired), ``Var(log R) = n/(n-1) sum (w_i a_i / A - w_i b_i / B)^2`` with
    ``A = sum w a`` and ``B = sum w b``; ``R exp(+-1.96 sqrt(Var))``. The covariance of the pairs enters
    through the difference, which is why a paired design gives tighter intervals than two independent
    samples;
  - *bootstrap*: the 2.5 % and 97.5 % percentiles of ``R`` over resamples of the encounters (pairs
    kept together), drawn from the generator passed in;

* the *induced* events (equipped only) and the *resolved* ones (unequipped only), counted and weighted;
* a per-flight figure (a manoeuvre's size: peak acceleration, deviation, delay): its weighted mean and
  weighted quantiles (:func:`weighted_summary`), the quantile ``q`` being the smallest value whose
  cumulative weight reaches ``q`` of the total (the plain empirical quantile, lower value, when every
  weight is equal).

``None`` stands for a figure that does not exist: a ratio without unequipped events.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Proportion", "Ratio", "ratio", "weighted_proportion", "weighted_quantile", "weighted_summary"]

#: the standard normal quantile of a two-sided 95 % interval
Z95 = 1.959963984540054


@dataclass(frozen=True)
class Proportion:
    """A weighted event probability with its 95 % Wilson interval."""

    p: float
    ci95: tuple[float, float]
    events: int  #: encounters with the event
    n: int  #: encounters
    n_eff: float  #: Kish's effective sample size


@dataclass(frozen=True)
class Ratio:
    """A ratio of weighted event totals on the same encounters, with its intervals and the pairs' changes."""

    ratio: float | None
    ci95_analytic: tuple[float, float] | None
    ci95_bootstrap: tuple[float, float] | None
    induced: int  #: encounters with the event equipped and not unequipped
    resolved: int  #: encounters with the event unequipped and not equipped
    induced_weight: float
    resolved_weight: float
    warnings: tuple[str, ...]


def _weights(weights, n: int) -> np.ndarray:
    w = np.ones(n) if weights is None else np.asarray(weights, dtype=float)
    if w.shape != (n,) or not np.all(np.isfinite(w)) or np.any(w < 0.0) or not w.sum() > 0.0:
        raise ValueError("weights must be finite, non-negative, not all zero, one per encounter")
    return w


def weighted_proportion(events, weights=None) -> Proportion:
    """:class:`Proportion` of the boolean ``events`` (one per encounter) with ``weights``."""
    x = np.asarray(events, dtype=bool)
    n = len(x)
    if n == 0:
        raise ValueError("no encounters")
    w = _weights(weights, n)
    total = w.sum()
    p = float(w[x].sum() / total)
    n_eff = float(total * total / np.sum(w * w))
    z2 = Z95 * Z95
    centre = (p + z2 / (2.0 * n_eff)) / (1.0 + z2 / n_eff)
    half = Z95 * math.sqrt(p * (1.0 - p) / n_eff + z2 / (4.0 * n_eff * n_eff)) / (1.0 + z2 / n_eff)
    lo = 0.0 if not x.any() else max(0.0, centre - half)  # exactly 0 and 1 at the ends (rounding aside)
    hi = 1.0 if x.all() else min(1.0, centre + half)
    return Proportion(p, (lo, hi), int(x.sum()), n, n_eff)


def ratio(
    equipped, unequipped, weights=None, *, rng: np.random.Generator | None = None, bootstrap: int = 2000
) -> Ratio:
    """:class:`Ratio` of the equipped events over the unequipped ones on the same encounters.

    ``bootstrap`` resamples (0: none) drawn from ``rng`` (required when ``bootstrap > 0``).
    """
    a = np.asarray(equipped, dtype=bool)
    b = np.asarray(unequipped, dtype=bool)
    if a.shape != b.shape or a.ndim != 1 or len(a) == 0:
        raise ValueError("equipped and unequipped need one entry per encounter, the same encounters")
    n = len(a)
    w = _weights(weights, n)
    induced, resolved = a & ~b, b & ~a
    big_a, big_b = float(w[a].sum()), float(w[b].sum())
    warnings = []
    base = {
        "induced": int(induced.sum()),
        "resolved": int(resolved.sum()),
        "induced_weight": float(w[induced].sum()),
        "resolved_weight": float(w[resolved].sum()),
    }
    if big_b == 0.0:
        warnings.append("no unequipped event: the ratio is undefined")
        return Ratio(None, None, None, warnings=tuple(warnings), **base)
    r = big_a / big_b
    analytic = None
    if big_a > 0.0 and n > 1:
        d = w * a / big_a - w * b / big_b
        var = n / (n - 1) * float(np.sum(d * d))
        s = math.sqrt(var)
        analytic = (r * math.exp(-Z95 * s), r * math.exp(Z95 * s))
    elif big_a == 0.0:
        # no equipped event: the delta method has no spread to work with; a conservative bound instead, the
        # Wilson upper bound of P(equipped) over the Wilson lower bound of P(unequipped)
        upper = weighted_proportion(a, w).ci95[1] / weighted_proportion(b, w).ci95[0]
        analytic = (0.0, upper)
        warnings.append(
            "no equipped event: the analytic interval is [0, upper bound of P(equipped) / lower bound of "
            "P(unequipped)], conservative"
        )
    boot = None
    if bootstrap > 0:
        if rng is None:
            raise ValueError("a bootstrap needs a numpy Generator (rng)")
        # resamples in blocks, so that memory stays near 10^7 indices whatever the number of encounters
        block = max(1, 10_000_000 // n)
        num, den = np.empty(bootstrap), np.empty(bootstrap)
        wa, wb = w * a, w * b
        for start in range(0, bootstrap, block):
            idx = rng.integers(0, n, size=(min(block, bootstrap - start), n))
            num[start : start + len(idx)] = wa[idx].sum(axis=1)
            den[start : start + len(idx)] = wb[idx].sum(axis=1)
        ok = den > 0.0
        if ok.sum() < 0.99 * bootstrap:
            warnings.append(f"{bootstrap - int(ok.sum())} of {bootstrap} bootstrap resamples have no unequipped event")
        if ok.any():
            vals = num[ok] / den[ok]
            boot = (float(np.quantile(vals, 0.025)), float(np.quantile(vals, 0.975)))
    for name, ci in (("analytic", analytic), ("bootstrap", boot)):
        if ci is not None and r > 0.0 and ci[1] - ci[0] > 0.5 * r:
            warnings.append(f"the {name} 95 % interval is wider than half the ratio")
            break
    return Ratio(r, analytic, boot, warnings=tuple(warnings), **base)


def weighted_quantile(values, q: float, weights=None) -> float:
    """The weighted quantile ``q`` in [0, 1] of ``values`` (module docstring); NaN values are left out."""
    x = np.asarray(values, dtype=float)
    w = _weights(weights, len(x)) if len(x) else np.ones(0)
    keep = ~np.isnan(x)
    x, w = x[keep], w[keep]
    if len(x) == 0 or not w.sum() > 0.0:
        return math.nan
    order = np.argsort(x, kind="stable")
    cum = np.cumsum(w[order])
    k = int(np.searchsorted(cum, q * cum[-1], side="left"))
    return float(x[order][min(k, len(x) - 1)])


def weighted_summary(values, weights=None) -> dict:
    """``{"mean", "p50", "p95", "max", "n", "n_eff"}`` of a per-flight figure, weighted; NaN values are left out.

    ``n_eff`` is Kish's effective sample size of the weights: with an encounter model's importance weights
    a few heavy encounters can carry the mean and the quantiles, and ``n_eff`` says how few.
    """
    x = np.asarray(values, dtype=float)
    w = _weights(weights, len(x)) if len(x) else np.ones(0)
    keep = ~np.isnan(x)
    if not keep.any() or not w[keep].sum() > 0.0:
        return {"mean": None, "p50": None, "p95": None, "max": None, "n": 0, "n_eff": 0.0}
    xs, ws = x[keep], w[keep]
    return {
        "mean": float(np.sum(xs * ws) / ws.sum()),
        "p50": weighted_quantile(xs, 0.5, ws),
        "p95": weighted_quantile(xs, 0.95, ws),
        "max": float(xs.max()),
        "n": int(keep.sum()),
        "n_eff": float(ws.sum() ** 2 / np.sum(ws * ws)),
    }
