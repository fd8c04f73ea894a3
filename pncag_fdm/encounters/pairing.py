"""Encounters from the encounter model: an ownship cruising to its goal and a sampled intruder track placed
at a chosen miss distance, with its importance-sampling weight.

The method follows MIT Lincoln Laboratory's pairing of uncorrelated tracks
(``shared/data/encounter-models/README.md`` section 6), with the ownship flying straight and level
at its cruise speed instead of a second sampled track:

1. **VMD** (signed, intruder above: +) is drawn from a piecewise-uniform proposal over the edges
   ``VMD_EDGES_FT`` with bin weights ``VMD_PROPOSAL``; the intruder's altitude layer ``L`` is then
   fixed to the layer of the intruder's altitude at closest approach (with ``G`` and ``A`` fixed, its
   parents; an altitude outside the model's layers takes the nearest one). The nominal VMD density
   is taken uniform on ``[-VMD_max, VMD_max]``: the altitude densities of uncorrelated traffic are
   smooth over a few thousand feet, so near the ownship's altitude the intruder's is locally uniform
   (a modelling choice; the pairing tool uses rejection against the natural VMD of two sampled
   altitudes instead). Weight ``w_v = (1 / (2 VMD_max)) / q(v)``.
2. **The intruder's track** is drawn from the model (:class:`~pncag_fdm.encounters.model.EncounterModel`).
3. **Its heading at closest approach** is drawn with density proportional to the horizontal relative
   speed ``|V_int(psi) - V_own|`` (the encounter flux), by rejection against the head-on maximum.
4. **HMD** (signed) is drawn from the piecewise-uniform proposal ``HMD_EDGES_FT`` / ``HMD_PROPOSAL``
   against a nominal uniform on ``[-HMD_max, HMD_max]`` (the miss vector of uncorrelated traffic is
   uniform across the relative velocity): ``w_h = (1 / (2 HMD_max)) / q(h)``.
5. **Placement.** The intruder's track is rotated about its position at ``t_cpa`` so that its heading
   there is the one drawn, and translated so that at ``t_cpa`` it lies ``HMD`` across the horizontal
   relative velocity (positive to its right) and ``VMD`` above the ownship.
6. **Weight** ``w = vrel_norm w_h w_v`` with ``vrel_norm = integral over psi of |V_int(psi) - V_own|`` =
   ``4 S E(m)``, ``S = s_own + s_int``, ``m = 4 s_own s_int / S^2`` and ``E`` the complete elliptic
   integral of the second kind *in the parameter m* (the upstream code passes the modulus
   ``sqrt(m)``, which underweights unequal speeds; README section 6). Heading sampling in proportion to
   the relative speed makes each pair's heading distribution right; ``vrel_norm`` gives back the higher
   encounter rate of pairs that are faster relative to each other.

Only ratios of weights matter. HMD and VMD are exact at ``t_cpa`` for the unequipped flight: the
actual closest approach of a manoeuvring intruder may fall slightly elsewhere.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy.special import ellipe

from ..core.units import FT
from ..scenarios.tables import hermite_track, integrate_rates
from .model import EncounterModel

__all__ = ["HMD_EDGES_FT", "HMD_PROPOSAL", "VMD_EDGES_FT", "VMD_PROPOSAL", "ModelEncounter", "pair_encounter"]

#: the pairing tool's proposal of HMD: bin edges, ft, and relative bin probabilities (README section 6)
HMD_EDGES_FT = (-18240.0, -1500.0, -500.0, 0.0, 500.0, 1500.0, 18240.0)
HMD_PROPOSAL = (1 / 1.5, 1 / 1.25, 1.0, 1.0, 1 / 1.25, 1 / 1.5)
#: the proposal of VMD: the pairing tool's bins, ft, and its relative factors as probabilities
VMD_EDGES_FT = (-1500.0, -500.0, -100.0, 0.0, 100.0, 500.0, 1500.0)
VMD_PROPOSAL = (1 / 2, 1 / 1.5, 1.0, 1.0, 1 / 1.5, 1 / 2)


@dataclass(frozen=True, eq=False)
class ModelEncounter:
    """One encounter drawn from the model, before it is flown.

    Attributes
    ----------
    times_s, positions_m, velocities_mps:
        The intruder's table (ENU, the ownship starting at the origin heading north), for a
        :class:`~pncag_fdm.scenarios.intruders.TrajectoryIntruder`.
    weight:
        The importance-sampling weight ``vrel_norm w_h w_v``.
    hmd_m, vmd_m, t_cpa_s:
        The drawn geometry at closest approach (signed).
    intruder_heading_deg:
        The intruder's heading at ``t_cpa``, clockwise from north (the ownship's is 0).
    intruder_initial_speed_mps, intruder_initial_altitude_m, intruder_vertical_rate_mps, intruder_turn_rate_deg_s:
        The intruder's drawn initial speed, altitude (the ownship's frame) and its initial rates.
    bins:
        The intruder's initial model bins.
    """

    times_s: np.ndarray
    positions_m: np.ndarray
    velocities_mps: np.ndarray
    weight: float
    hmd_m: float
    vmd_m: float
    t_cpa_s: float
    intruder_heading_deg: float
    intruder_initial_speed_mps: float
    intruder_initial_altitude_m: float
    intruder_vertical_rate_mps: float
    intruder_turn_rate_deg_s: float
    bins: tuple[int, ...]


def piecewise_uniform(rng: np.random.Generator, edges, probabilities) -> tuple[float, float]:
    """A draw from the piecewise-uniform proposal and its density there.

    The bin is ``rng.choice(len(p), p=p)``'s, drawn as NumPy draws it (the normalised cumulative sum searched
    for one ``random()``), without its checks of ``p``; then a uniform value in the bin.
    """
    p = np.asarray(probabilities, dtype=float)
    p = p / p.sum()
    cdf = np.cumsum(p)
    cdf /= cdf[-1]
    k = int(np.searchsorted(cdf, rng.random(), side="right"))
    lo, hi = edges[k], edges[k + 1]
    return float(rng.uniform(lo, hi)), float(p[k] / (hi - lo))


def relative_heading(rng: np.random.Generator, own_speed: float, intruder_speed: float) -> float:
    """An intruder heading (rad, clockwise from the ownship's) with density proportional to the relative speed.

    By rejection against the head-on maximum ``own_speed + intruder_speed``.
    """
    top = own_speed + intruder_speed
    if top <= 0.0:
        return float(rng.uniform(0.0, 2.0 * math.pi))
    while True:
        chi = float(rng.uniform(0.0, 2.0 * math.pi))
        rel = math.hypot(intruder_speed * math.sin(chi), intruder_speed * math.cos(chi) - own_speed)
        if rng.uniform(0.0, top) <= rel:
            return chi


@njit(cache=True)
def _placed(times, pos, vel, p_cpa, c, s, target):
    """The track's table turned clockwise by the angle of cosine ``c`` and sine ``s`` about ``p_cpa``, which
    goes to ``target``: its nodes as the table's cubic gives them (at a node's own time the node itself; at
    the last time the last interval's cubic at its end)."""
    n = times.shape[0]
    end_p, end_v = hermite_track(times, pos, vel, times[n - 1 :])
    out_p = np.empty((n, 3))
    out_v = np.empty((n, 3))
    for k in range(n):
        if k < n - 1:
            px, py, pz, vx, vy, vz = pos[k, 0], pos[k, 1], pos[k, 2], vel[k, 0], vel[k, 1], vel[k, 2]
        else:
            px, py, pz = end_p[0, 0], end_p[0, 1], end_p[0, 2]
            vx, vy, vz = end_v[0, 0], end_v[0, 1], end_v[0, 2]
        dx, dy, dz = px - p_cpa[0], py - p_cpa[1], pz - p_cpa[2]
        out_p[k, 0] = (dx * c + dy * s) + target[0]
        out_p[k, 1] = (-dx * s + dy * c) + target[1]
        out_p[k, 2] = dz + target[2]
        out_v[k, 0] = vx * c + vy * s
        out_v[k, 1] = -vx * s + vy * c
        out_v[k, 2] = vz
    return out_p, out_v


def vrel_norm(own_speed: float, intruder_speed: float) -> float:
    """``integral over 0..2 pi of |V_int(psi) - V_own| d psi`` for horizontal speeds, closed form ``4 S E(m)``."""
    s = own_speed + intruder_speed
    if s == 0.0:
        return 0.0
    return float(4.0 * s * ellipe(4.0 * own_speed * intruder_speed / (s * s)))


def pair_encounter(
    model: EncounterModel,
    rng: np.random.Generator,
    *,
    own_speed_mps: float,
    own_altitude_m: float,
    t_cpa_s: float = 150.0,
    duration_s: float = 180.0,
    hmd_max_m: float = 10.0 * 1852.0,
    vmd_max_m: float = 1500.0 * FT,
    ground_m: float = 0.0,
    fixed: dict[str, int] | None = None,
) -> ModelEncounter:
    """Draw one encounter (module docstring). ``ground_m`` is the terrain height under the encounter."""
    if not 0.0 < t_cpa_s < duration_s:
        raise ValueError(f"t_cpa_s must lie in (0, duration_s), got {t_cpa_s!r} and {duration_s!r}")
    fixed = dict(fixed or {"G": 1, "A": 4})  # the pairing tool's defaults; L is set below
    vmd_ft, q_v = piecewise_uniform(rng, VMD_EDGES_FT, VMD_PROPOSAL)
    vmd = vmd_ft * FT
    w_v = (1.0 / (2.0 * vmd_max_m / FT)) / q_v
    agl_ft = (own_altitude_m + vmd - ground_m) / FT
    edges_l = model.boundaries[2]
    layer = int(np.clip(np.searchsorted(edges_l, agl_ft, side="right") - 1, 0, len(edges_l) - 2))
    fixed["L"] = layer + 1
    n = int(math.ceil(duration_s))
    track = model.sample_track(rng, n, fixed)
    si = track.to_si()
    # the track's table from its rates (TrajectoryIntruder.from_rates's, heading north from the origin)
    rates = (np.ascontiguousarray(si[k], dtype=float) for k in ("speed_rate_mps2", "vertical_rate_mps",
                                                                   "turn_rate_rad_s"))  # fmt: skip
    times, raw_p, raw_v = integrate_rates(
        0.0, 0.0, 0.0, float(si["speed_mps"]), math.pi / 2.0, np.arange(n + 1, dtype=float), *rates, 10
    )
    at_p, at_v = hermite_track(times, raw_p, raw_v, np.array([float(t_cpa_s)]))
    p_cpa, v_cpa = at_p[0], at_v[0]
    s_int = float(np.hypot(v_cpa[0], v_cpa[1]))
    s_own = float(own_speed_mps)
    chi = relative_heading(rng, s_own, s_int)
    hmd_ft, q_h = piecewise_uniform(rng, HMD_EDGES_FT, HMD_PROPOSAL)
    hmd = hmd_ft * FT
    w_h = (1.0 / (2.0 * hmd_max_m / FT)) / q_h
    # rotate the track about its CPA point so its heading there is chi (raw heading at CPA: its own)
    raw_heading = math.atan2(v_cpa[0], v_cpa[1])  # clockwise from north
    turn = chi - raw_heading  # clockwise rotation
    c, s = math.cos(turn), math.sin(turn)

    def rot(x, y):  # clockwise by `turn` (east, north)
        return x * c + y * s, -x * s + y * c

    own_cpa = np.array([0.0, s_own * t_cpa_s, own_altitude_m])
    v_int_cpa = np.array([*rot(v_cpa[0], v_cpa[1]), v_cpa[2]])
    rel_v = np.array([0.0, s_own]) - v_int_cpa[:2]
    norm = float(np.hypot(*rel_v))
    right = np.array([rel_v[1], -rel_v[0]]) / norm if norm > 0.0 else np.array([1.0, 0.0])
    target = own_cpa + np.array([hmd * right[0], hmd * right[1], vmd])
    positions, velocities = _placed(times, raw_p, raw_v, p_cpa, c, s, target)
    weight = vrel_norm(s_own, s_int) * w_h * w_v
    return ModelEncounter(
        times_s=np.asarray(times, dtype=float),
        positions_m=positions,
        velocities_mps=velocities,
        weight=float(weight),
        hmd_m=float(hmd),
        vmd_m=float(vmd),
        t_cpa_s=float(t_cpa_s),
        intruder_heading_deg=math.degrees(chi) % 360.0,
        intruder_initial_speed_mps=float(si["speed_mps"]),
        intruder_initial_altitude_m=float(positions[0, 2]),
        intruder_vertical_rate_mps=float(si["vertical_rate_mps"][0]),
        intruder_turn_rate_deg_s=float(-math.degrees(si["turn_rate_rad_s"][0])),
        bins=track.bins,
    )
