"""MIT Lincoln Laboratory's uncorrelated encounter model: a Bayesian-network sampler of aircraft tracks.

The model file (``uncor_1200code_v2p1.txt``, BSD-2-Clause, shipped with its licence in
``pncag_fdm/encounters/data/``) holds two networks over seven variables, G (geographic domain), A
(airspace class), L (altitude layer), v (airspeed), v_dot, h_dot and psi_dot:

* the *initial* network, a complete graph in label order, from which an aircraft's initial state is
  drawn (one categorical draw per variable, in topological order);
* the *transition* network, from which the next second's v_dot, h_dot and psi_dot are drawn given
  the current state. This sampler re-conditions on the current state at every step, as the network
  means (the upstream MATLAB fast path freezes the parent configuration at t = 0, so that a manoeuvre
  started mid-track almost always ends after a second; ``shared/data/encounter-models/README.md``
  section 5.2); the (t+1) variables are drawn in topological order from the partly updated state
  (the pitfall fixed upstream in PR #33, section 5.1).

File format, probabilities (plain relative frequencies, the upstream default prior 0), the
dediscretization (uniform in a bin, exactly 0 in the bins that straddle 0) and the in-bin
resampling follow that README, sections 4 and 5. Two decisions of this port:

* a transition column with no counts at all (reached rarely) keeps the variable's current bin;
* an initial state whose vertical speed is not below its airspeed is drawn again (upstream rejects it).

Units at this seam are the model's (ft, kt, ft/min, deg/s, psi_dot positive clockwise);
:meth:`SampledTrack.to_si` converts a track to SI and the package's angle convention.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from ..core.errors import PncagError
from ..core.units import FT, KT
from .sampling import TransitionTables

__all__ = ["EncounterModel", "SampledTrack", "KT", "FPM", "reference_controls"]

#: one foot per minute, m/s (a knot is pncag_fdm.core.units.KT)
FPM = FT / 60.0

#: the model shipped with the package
SHIPPED = "uncor_1200code_v2p1.txt"
#: the variables of the initial network, in the file's order
VARIABLES = ("G", "A", "L", "v", "v_dot", "h_dot", "psi_dot")
_SECTIONS = (
    "labels_initial",
    "G_initial",
    "r_initial",
    "N_initial",
    "labels_transition",
    "G_transition",
    "r_transition",
    "N_transition",
    "boundaries",
    "resample_rates",
)


class ModelFileError(PncagError):
    """An encounter-model file that cannot be read as the format says."""


@dataclass(frozen=True)
class _Node:
    """One variable's conditional table: cumulative probabilities per parent configuration."""

    parents: tuple[int, ...]  #: variable indices (0-based) of the parents, increasing
    radix: tuple[int, ...]  #: the parents' bin counts
    cdf: np.ndarray  #: (q, r) cumulative probabilities, one row per parent configuration
    empty: np.ndarray  #: (q,) True where the column has no counts
    counts: np.ndarray  #: (r, q) the raw counts
    rows: tuple = ()  #: ``cdf`` as Python lists, for :func:`bisect.bisect_right` (numpy's searchsorted, faster)
    empty_rows: tuple = ()  #: ``empty`` as Python booleans

    def configuration(self, state) -> int:
        """Index of the parent configuration in ``state`` (0-based bins), lowest-numbered parent fastest."""
        j, m = 0, 1
        for p, r in zip(self.parents, self.radix, strict=True):
            j += state[p] * m
            m *= r
        return j


@dataclass(frozen=True)
class SampledTrack:
    """One aircraft drawn from the model, in the model's units.

    Attributes
    ----------
    bins:
        The initial state's bins, 0-based, for :data:`VARIABLES`.
    altitude_ft, speed_kt:
        Initial altitude (AGL, uniform in the layer L) and airspeed.
    v_dot_kt_s, h_dot_fpm, psi_dot_deg_s:
        The controls over each second ``k`` of the track (length ``duration_s``); psi_dot positive
        clockwise (a right turn), as the model's.
    """

    bins: tuple[int, ...]
    altitude_ft: float
    speed_kt: float
    v_dot_kt_s: np.ndarray
    h_dot_fpm: np.ndarray
    psi_dot_deg_s: np.ndarray

    def to_si(self) -> dict:
        """The track in SI and the package's convention: speed change m/s^2, climb m/s, turn rad/s CCW."""
        return {
            "altitude_m": self.altitude_ft * FT,
            "speed_mps": self.speed_kt * KT,
            "speed_rate_mps2": self.v_dot_kt_s * KT,
            "vertical_rate_mps": self.h_dot_fpm * FPM,
            "turn_rate_rad_s": -np.radians(self.psi_dot_deg_s),
        }


class EncounterModel:
    """A parsed uncorrelated encounter model (see the module docstring).

    Use :meth:`shipped` for the model shipped with the package, or :meth:`from_file`.
    """

    def __init__(self, text: str, source: str):
        self.source = source
        sections = _split(text, source)
        self.labels = _labels(sections["labels_initial"])
        n = len(self.labels)
        if n != len(VARIABLES):
            raise ModelFileError(f"{source}: expected {len(VARIABLES)} initial variables, got {n}")
        g0 = _matrix(sections["G_initial"], n, source, "G_initial")
        self.r = tuple(int(x) for x in _numbers(sections["r_initial"], source, "r_initial"))
        counts0 = _numbers(sections["N_initial"], source, "N_initial")
        self.initial = _nodes(g0, self.r, counts0, range(n), source, "N_initial")
        labels_t = _labels(sections["labels_transition"])
        m = len(labels_t)
        gt = _matrix(sections["G_transition"], m, source, "G_transition")
        rt = tuple(int(x) for x in _numbers(sections["r_transition"], source, "r_transition"))
        counts_t = _numbers(sections["N_transition"], source, "N_transition")
        self.transition = _nodes(gt, rt, counts_t, range(n, m), source, "N_transition")
        self._dynamic = tuple(range(n - 3, n))  # v_dot, h_dot, psi_dot: variables n-3..n-1 <-> n..n+2
        self.boundaries = tuple(_boundary(line, source) for line in sections["boundaries"])
        if len(self.boundaries) != n:
            raise ModelFileError(f"{source}: expected {n} boundary lines, got {len(self.boundaries)}")
        for i, b in enumerate(self.boundaries):
            if b is not None and len(b) != self.r[i] + 1:
                raise ModelFileError(f"{source}: variable {self.labels[i]} has {self.r[i]} bins but {len(b)} edges")
        self.resample_rates = tuple(float(x) for x in _numbers(sections["resample_rates"], source, "resample_rates"))
        self._tables = TransitionTables.of(n, self._dynamic, self.transition, self.boundaries, self.resample_rates)
        #: sample the dynamic network compiled (:mod:`.sampling`) or with the Python loop it replaces
        self.compiled = True

    @classmethod
    def shipped(cls) -> EncounterModel:
        """The model shipped with the package (:data:`SHIPPED`, uncorrelated v2.1, 1200-code)."""
        text = resources.files("pncag_fdm.encounters").joinpath("data", SHIPPED).read_text(encoding="ascii")
        return cls(text, SHIPPED)

    @classmethod
    def from_file(cls, path: str | Path) -> EncounterModel:
        try:
            text = Path(path).read_text(encoding="ascii")
        except (OSError, UnicodeDecodeError) as exc:
            raise ModelFileError(f"{path}: cannot read the encounter model: {exc}") from None
        return cls(text, str(path))

    # -------------------------------------------------------------- exact marginals
    def marginal(self, variable: str) -> np.ndarray:
        """The exact marginal probabilities of an initial variable's bins, from the counts.

        The initial graph is complete in label order, so a variable's block is the joint of it and all
        earlier variables: its sum over the parents is the variable's count.
        """
        i = VARIABLES.index(variable)
        c = self.initial[i].counts.sum(axis=1).astype(float)
        return c / c.sum()

    # -------------------------------------------------------------- sampling
    def sample_initial(self, rng: np.random.Generator, fixed: dict[str, int] | None = None) -> tuple[int, ...]:
        """Draw an initial state's bins (0-based); ``fixed`` sets variables by name to 1-based codes.

        Only a variable whose parents are all fixed too may be fixed (here: G, then G and A), as the
        network's order requires. No rejection here (:meth:`sample_track` rejects).
        """
        fixed = dict(fixed or {})
        order = [VARIABLES.index(k) for k in fixed]
        for i in order:
            if any(p not in order for p in self.initial[i].parents):
                raise ValueError(f"cannot fix {VARIABLES[i]} without its parents")
            if not 1 <= int(fixed[VARIABLES[i]]) <= self.r[i]:
                raise ValueError(f"{VARIABLES[i]} must be a code from 1 to {self.r[i]}, got {fixed[VARIABLES[i]]!r}")
        state = [0] * len(VARIABLES)
        for i, node in enumerate(self.initial):
            name = VARIABLES[i]
            if name in fixed:
                state[i] = int(fixed[name]) - 1
            else:
                state[i] = _draw(node, node.configuration(state), rng, current=None)
        return tuple(state)

    def _value(self, i: int, k: int, rng: np.random.Generator) -> float:
        """A continuous value of variable ``i`` in bin ``k``: uniform in the bin, 0 in a bin that straddles 0."""
        edges = self.boundaries[i]
        if edges is None:
            return float(k + 1)
        lo, hi = edges[k], edges[k + 1]
        if lo < 0.0 < hi:
            return 0.0
        return float(rng.uniform(lo, hi))

    def sample_track(
        self, rng: np.random.Generator, duration_s: int, fixed: dict[str, int] | None = None
    ) -> SampledTrack:
        """One aircraft: an initial state and ``duration_s`` seconds of controls (module docstring)."""
        if duration_s < 1:
            raise ValueError(f"duration_s must be at least 1, got {duration_s!r}")
        dyn = self._dynamic
        for _ in range(1000):  # upstream's rejection: the vertical speed below the airspeed
            state = list(self.sample_initial(rng, fixed))
            altitude = self._value(2, state[2], rng)
            speed = self._value(3, state[3], rng)
            values = [self._value(i, state[i], rng) for i in dyn]
            if abs(values[1]) / 60.0 < 1.68781 * speed:
                break
        else:
            raise RuntimeError("no initial state with a vertical speed below its airspeed in 1000 draws")
        # each second: record the values, then draw each (t+1) variable from the current (partly updated)
        # state; a variable whose bin changed gets a new value, one that kept it at its resample rate
        # (compiled: pncag_fdm.encounters.sampling, the same draws from the same generator)
        if self.compiled:
            out = self._tables.controls(rng, state, values, duration_s)
        else:
            out = reference_controls(self, rng, state, values, duration_s)
        return SampledTrack(tuple(state), altitude, speed, out[0].copy(), out[1].copy(), out[2].copy())


def _draw(node: _Node, j: int, rng: np.random.Generator, current: int | None) -> int:
    """A bin of ``node`` for parent configuration ``j``; a column with no counts keeps ``current``."""
    if node.empty_rows[j]:
        if current is None:
            raise RuntimeError("an initial column with no counts was reached (the counts are inconsistent)")
        return current
    return bisect.bisect_right(node.rows[j], rng.random())  # np.searchsorted(side="right"), the same bin


def _split(text: str, source: str) -> dict[str, list[str]]:
    sections: dict[str, list[str]] = {}
    name = None
    for line in text.splitlines():
        if line.startswith("#"):
            name = line[1:].strip()
            sections[name] = []
        elif name is not None and line.strip():
            sections[name].append(line.strip())
    missing = [s for s in _SECTIONS if s not in sections]
    if missing:
        raise ModelFileError(f"{source}: missing section(s) {', '.join(missing)}")
    return sections


def _labels(lines: list[str]) -> list[str]:
    return [x.strip().strip('"') for x in " ".join(lines).split(",")]


def _numbers(lines: list[str], source: str, what: str) -> np.ndarray:
    try:
        return np.array([float(x) for x in " ".join(lines).split()])
    except ValueError:
        raise ModelFileError(f"{source}: section {what}: expected numbers") from None


def _matrix(lines: list[str], n: int, source: str, what: str) -> np.ndarray:
    m = _numbers(lines, source, what)
    if m.size != n * n:
        raise ModelFileError(f"{source}: section {what}: expected a {n}x{n} matrix, got {m.size} values")
    return m.reshape(n, n).astype(int)


def _boundary(line: str, source: str) -> tuple[float, ...] | None:
    if line.strip() == "*":
        return None
    try:
        return tuple(float(x) for x in line.split())
    except ValueError:
        raise ModelFileError(f"{source}: section boundaries: expected numbers or *, got {line!r}") from None


def _nodes(graph: np.ndarray, r: tuple[int, ...], counts: np.ndarray, variables, source: str, what: str):
    """The conditional tables of ``variables``, their blocks read in order from ``counts``."""
    nodes, pos = [], 0
    for i in variables:
        parents = tuple(int(p) for p in np.flatnonzero(graph[:, i]))
        radix = tuple(r[p] for p in parents)
        q = math.prod(radix) if radix else 1
        size = r[i] * q
        block = counts[pos : pos + size]
        if block.size != size:
            raise ModelFileError(f"{source}: section {what}: too few counts for variable {i + 1}")
        pos += size
        table = block.reshape((r[i], q), order="F")  # child fastest, then the parent configuration
        totals = table.sum(axis=0)
        empty = totals <= 0.0
        with np.errstate(invalid="ignore", divide="ignore"):
            prob = np.where(empty, 0.0, table / np.where(empty, 1.0, totals))
        cdf = np.cumsum(prob, axis=0).T.copy()
        cdf[~empty, -1] = 1.0  # rounding: the last bin closes the column
        nodes.append(_Node(parents, radix, cdf, empty, table, tuple(cdf.tolist()), tuple(empty.tolist())))
    if pos != counts.size:
        raise ModelFileError(f"{source}: section {what}: {counts.size - pos} counts left over")
    return tuple(nodes)


def reference_controls(model, rng: np.random.Generator, state, values, duration_s: int) -> np.ndarray:
    """:func:`.sampling.dynamic_controls` as a plain Python loop over ``model``'s own nodes (the reference)."""
    dyn = model._dynamic
    out = np.empty((len(dyn), duration_s))
    n = len(VARIABLES)
    full = list(state) + [0] * len(dyn)
    values = list(values)
    for t in range(duration_s):
        out[:, t] = values
        for k, node in enumerate(model.transition):
            full[n + k] = _draw(node, node.configuration(full), rng, current=full[dyn[k]])
        for k, i in enumerate(dyn):
            new = full[n + k]
            if new != full[i]:
                full[i] = new
                values[k] = model._value(i, new, rng)
            elif rng.random() < model.resample_rates[i]:
                values[k] = model._value(i, new, rng)
    return out
