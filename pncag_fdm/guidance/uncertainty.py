r"""What a law does with a track's uncertainty (PNCAG and MVP alike), as pure functions.

On perfect information an intruder's entry is an :class:`~.types.AircraftState`; on tracks it is a
:class:`~.types.ThreatEstimate`, the estimate with its covariance and its track's age. With
``mode = "aware"`` (the default) a law treats a tracked entry as follows; an untracked entry (the truth)
is flown exactly as without this module, so a truth run does not move.

* **The region sized from the track's error.** The predicted miss distance across the relative motion
  has the error ``n'(dp + dv t)`` (``n`` the horizontal normal of ``v_rel``, ``t`` the time to the closest
  approach, capped at ``inflation_horizon_s``); the protected radius grows by
  :math:`z_p \sigma_p + z_v(d) \sigma_v t` (:func:`radius_inflation_m`), with the position and velocity
  z-scores of DAIDALUS's sensor uncertainty mitigation (``WCV_TAUMOD_SUM``, DO-365B settings
  ``h_pos_z_score`` 1.5 and ``h_vel_z_score`` from 0.5 at zero range to 1.0 at 5 nmi). The 3D law's half
  height grows by ``v_pos_z_score sigma_z + v_vel_z_score sigma_vz t`` (0.75 and 1.5). The inflation is
  computed when a threat is taken and *latched* for that avoidance: it may shrink as the track improves
  (the one-sided command below then simply waits, it does not steer back), but it never grows again, since
  a region that breathes with the noise of each update is a target that moves, which PN chases. It is
  capped at ``max_inflation_m``. (MVP latches its grown zone the same way.)
* **A look-ahead for tracks:** a tracked conflict counts only when its time to the closest approach is
  within ``lookahead_s`` (60 s, MVP's look-ahead; DO-365B's corrective alert comes 50 to 75 s before the
  loss of well clear, DAIDALUS's ``alerting_time`` and ``early_alerting_time``). A track's straight-line
  prediction further ahead is a guess about an intruder that turns, climbs and changes speed (the MIT LL
  intruders do): on radar, taking such conflicts turned the ownship for intruders that passed kilometres
  away, and a one-sided avoidance then holds its offset heading until the intruder is past.
  With ``far_lookahead_s`` beyond it, a conflict further ahead counts when the estimate itself, with the
  region not grown by the track's error, is in conflict: the growth, which is what made far conflicts turn
  the ownship for intruders passing kilometres away, then counts only within ``lookahead_s``.
* **Entry on a confirmed threat** (:func:`gates_pass`): a tracked intruder becomes the threat only once
  its track has used ``maturity_updates`` measurements, its conflict has held for ``persistence_s``
  (DAIDALUS's alerting counts *M of N* over its updates for the same purpose) and the region's growth is
  within ``max_inflation_m`` (a track whose predicted miss is uncertain by more than that cannot tell a
  conflict from a wide miss: a young track's velocity, far away), unless the time to the closest approach
  is under ``urgent_time_s``, when waiting costs more than a false entry (the growth is then capped).
* **Release with hysteresis:** a tracked threat is released only after it has been past (range opening,
  outside the latched radius) for ``release_s`` (DAIDALUS's ``hysteresis_time``), so that a range rate that
  flickers with the noise about the closest approach does not end the avoidance and start it again. While
  it is held the law commands nothing (straight flight): past the closest approach the cone's edge swings
  round with the opening line of sight and PN would chase it.
* **One-sided command** (2D): a command that would turn ``v_rel`` back toward the line of sight while it
  points outside the latched cone on the kept side is not flown. PN drives ``v_rel`` to the cone's edge
  from either side; outside the cone that means toward the intruder, which after an entry caused by the
  noise (or a track that improved) pulls the ownship in to the edge, where the gain is singular.
* **The side** (2D) from the signed predicted miss ``m = R_T sin(delta)`` and its error ``sigma_m``: the
  side of ``m``, but a tie when ``|m| <= z_s sigma_m`` (``side_z_score``, 1.5), broken to the right (14 CFR
  91.113(e)). The side is latched for the avoidance, unless ``reversal`` is set: then a latched side is
  reversed when the miss now lies on the other side by more than ``reversal_z_score sigma_m``
  (:func:`reversed_side`), as TCAS reverses a sense that the intruder's motion has made wrong.
* **The bound:** the command of an avoidance on a tracked threat is bounded by ``max_accel_mps2`` (the
  airframe's; the default, ``g sqrt(n^2 - 1)`` at a load factor ``n = 2``, the level turn at 60 deg of
  bank, stands for the point mass, which has no limit of its own). The terminal gain of Eq. (1) near the
  region (``tan lambda``) and the escape law's ``N v^2 / R_p`` are bounded by it too, without the region
  being entered to bound them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..core.units import G0, NMI
from .types import AircraftState, ThreatEstimate

#: what ``mode`` can name
MODES = ("aware", "off")
#: what the tracks' look-ahead (``lookahead_s``) counts to
LOOKAHEAD_TO = ("cpa", "loss")
#: 5 nmi, the distance of DAIDALUS's velocity z-score ramp (``h_vel_z_distance``), m
FIVE_NMI_M = 5.0 * NMI
#: the default bound on an avoidance of a tracked threat: g sqrt(n^2 - 1) at load factor n = 2, m/s^2
DEFAULT_MAX_ACCEL_MPS2 = round(G0 * math.sqrt(3.0), 2)


@dataclass(frozen=True, slots=True)
class UncertaintyParams:
    """How a law treats a tracked entry (the scenario's ``[uncertainty]`` table; see the module docstring).

    Attributes
    ----------
    mode:
        ``"aware"`` or ``"off"`` (the law flies a track as if it were the truth, as the paper's law does).
    position_z_score:
        ``z_p``, horizontal position (DO-365B ``h_pos_z_score``).
    velocity_z_score_min, velocity_z_score_max, velocity_z_distance_m:
        ``z_v`` grows linearly from the first at zero range to the second at this range, m.
    vertical_position_z_score, vertical_velocity_z_score:
        The 3D law's half height: DO-365B ``v_pos_z_score`` and ``v_vel_z_score``.
    inflation_horizon_s:
        The velocity error's lever arm: the time to the closest approach, capped at this, s.
    max_inflation_m:
        Cap on the radius's inflation, m (the half height's is capped at a third of it).
    persistence_s:
        A tracked conflict must hold this long before it is taken, s.
    maturity_updates:
        A tracked intruder is taken only once its track has used this many measurements.
    lookahead_s:
        A tracked conflict counts only when its time to the closest approach (or to the predicted loss, see
        ``lookahead_to``) is within this, s.
    far_lookahead_s:
        A tracked conflict beyond ``lookahead_s`` and within this counts too when the estimate alone is in
        conflict, the region not grown by the track's error; at most
        ``lookahead_s`` (the default, 0): none, s.
    lookahead_to:
        What ``lookahead_s`` counts to: ``"cpa"``, the closest approach, or ``"loss"``, the predicted loss
        of the protected region (:func:`time_to_loss_s`).
    urgent_time_s:
        Below this time to the closest approach the persistence and maturity gates are waived, s.
    release_s:
        A tracked threat is released after it has been past for this long, s.
    side_z_score:
        2D: a predicted miss within this many of its standard deviations of zero is a tie, turned right.
    reversal, reversal_z_score:
        2D: reverse a latched side when the predicted miss lies on the other side by more than
        ``reversal_z_score`` of its standard deviations (:func:`reversed_side`); ``False`` keeps it latched.
    one_sided:
        2D: the one-sided command (module docstring); ``False`` lets PN turn ``v_rel`` back to the latched
        cone's edge from outside, as the paper's law does. MVP's tracked conflicts too
        (:attr:`~.mvp.MVPParams.one_sided`: no change that pulls a miss beyond the grown zone back to it).
    max_accel_mps2:
        Bound on the command of an avoidance of a tracked threat, m/s^2.
    """

    mode: str = "aware"
    position_z_score: float = 1.5
    velocity_z_score_min: float = 0.5
    velocity_z_score_max: float = 1.0
    velocity_z_distance_m: float = FIVE_NMI_M
    vertical_position_z_score: float = 0.75
    vertical_velocity_z_score: float = 1.5
    inflation_horizon_s: float = 30.0
    max_inflation_m: float = 1000.0
    persistence_s: float = 2.0
    maturity_updates: int = 5
    lookahead_s: float = 60.0
    lookahead_to: str = "cpa"
    far_lookahead_s: float = 0.0
    urgent_time_s: float = 25.0
    release_s: float = 5.0
    side_z_score: float = 1.5
    reversal: bool = False
    reversal_z_score: float = 2.0
    one_sided: bool = True
    max_accel_mps2: float = DEFAULT_MAX_ACCEL_MPS2

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise ValueError(f"mode must be one of {MODES}, got {self.mode!r}")
        if self.lookahead_to not in LOOKAHEAD_TO:
            raise ValueError(f"lookahead_to must be one of {LOOKAHEAD_TO}, got {self.lookahead_to!r}")
        for name in ("position_z_score", "velocity_z_score_min", "velocity_z_score_max", "vertical_position_z_score",
                     "vertical_velocity_z_score", "inflation_horizon_s", "max_inflation_m", "persistence_s",
                     "urgent_time_s", "release_s", "side_z_score", "reversal_z_score", "far_lookahead_s"):  # fmt: skip
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0.0):
                raise ValueError(f"{name} must be a non-negative finite number, got {v!r}")
        if not self.lookahead_s > 0.0:
            raise ValueError(f"lookahead_s must be positive, got {self.lookahead_s!r}")
        if self.velocity_z_score_max < self.velocity_z_score_min:
            raise ValueError("velocity_z_score_max must be at least velocity_z_score_min")
        if not (math.isfinite(self.velocity_z_distance_m) and self.velocity_z_distance_m > 0.0):
            raise ValueError(f"velocity_z_distance_m must be positive, got {self.velocity_z_distance_m!r}")
        if not (isinstance(self.maturity_updates, int) and self.maturity_updates >= 0):
            raise ValueError(f"maturity_updates must be a non-negative integer, got {self.maturity_updates!r}")
        if not self.max_accel_mps2 > 0.0:
            raise ValueError(f"max_accel_mps2 must be positive, got {self.max_accel_mps2!r}")

    @property
    def aware(self) -> bool:
        return self.mode == "aware"


def tracked(p: UncertaintyParams, entry: AircraftState | None) -> bool:
    """Whether ``entry`` is a track that ``p`` treats as one (``aware`` and a :class:`ThreatEstimate`)."""
    return p.mode == "aware" and isinstance(entry, ThreatEstimate)


def velocity_z_score(p: UncertaintyParams, range_m: float) -> float:
    """``z_v``: ``velocity_z_score_min`` at zero range, rising linearly to ``_max`` at ``velocity_z_distance_m``."""
    f = min(max(range_m / p.velocity_z_distance_m, 0.0), 1.0)
    return p.velocity_z_score_min + f * (p.velocity_z_score_max - p.velocity_z_score_min)


def relative_state(own: AircraftState, entry: AircraftState) -> tuple[float, float, float, float, float, float]:
    """``entry``'s position from the ownship and the ownship's velocity less ``entry``'s (x, y, z each), m and m/s."""
    rx = entry.position_m[0] - own.position_m[0]
    ry = entry.position_m[1] - own.position_m[1]
    rz = entry.position_m[2] - own.position_m[2]
    ux = own.velocity_mps[0] - entry.velocity_mps[0]
    uy = own.velocity_mps[1] - entry.velocity_mps[1]
    uz = own.velocity_mps[2] - entry.velocity_mps[2]
    return rx, ry, rz, ux, uy, uz


def lever_arm_s(p: UncertaintyParams, own: AircraftState, entry: AircraftState) -> float:
    """The time the velocity error acts over: the horizontal time to the closest approach, in ``[0, cap]``, s."""
    rx, ry, _, ux, uy, _ = relative_state(own, entry)
    u2 = ux * ux + uy * uy
    t = (rx * ux + ry * uy) / u2 if u2 > 0.0 else 0.0
    return min(max(t, 0.0), p.inflation_horizon_s)


def miss_sigmas(p: UncertaintyParams, own: AircraftState, entry: ThreatEstimate) -> tuple[float, float]:
    """Standard deviations of the predicted horizontal miss from the position and from the velocity error, m.

    Along the horizontal normal ``n`` of ``v_rel`` (the direction the miss is measured in): ``sqrt(n' P_pp n)``
    and ``t sqrt(n' P_vv n)`` with ``t`` the lever arm (:func:`lever_arm_s`).
    """
    _, _, _, ux, uy, _ = relative_state(own, entry)
    un = math.hypot(ux, uy)
    if un == 0.0:  # no relative motion: every direction is the miss's; take the larger axis
        c = entry.covariance
        return math.sqrt(max(c[0][0], c[1][1])), 0.0
    pp, vv = entry.horizontal_miss_variance(-uy / un, ux / un, lever_arm_s(p, own, entry))
    return math.sqrt(pp), math.sqrt(vv)


def radius_growth_m(p: UncertaintyParams, own: AircraftState, entry: AircraftState | None) -> float:
    """``z_p sigma_p + z_v sigma_v t`` for ``entry``, uncapped; 0 untracked, m."""
    if not tracked(p, entry):
        return 0.0
    s_p, s_v = miss_sigmas(p, own, entry)
    rx, ry, *_ = relative_state(own, entry)
    return p.position_z_score * s_p + velocity_z_score(p, math.hypot(rx, ry)) * s_v


def radius_inflation_m(p: UncertaintyParams, own: AircraftState, entry: AircraftState | None) -> float:
    """What the protected radius grows by for ``entry``: :func:`radius_growth_m`, capped; 0 untracked, m."""
    return min(radius_growth_m(p, own, entry), p.max_inflation_m)


def half_height_inflation_m(p: UncertaintyParams, own: AircraftState, entry: AircraftState | None) -> float:
    """What the 3D law's half height grows by: ``z_vp sigma_z + z_vv sigma_vz t``, capped; 0 untracked, m."""
    if not tracked(p, entry):
        return 0.0
    c = entry.covariance
    t = lever_arm_s(p, own, entry)
    grow = (p.vertical_position_z_score * math.sqrt(max(c[2][2], 0.0))
            + p.vertical_velocity_z_score * math.sqrt(max(c[5][5], 0.0)) * t)  # fmt: skip
    return min(grow, p.max_inflation_m / 3.0)


def time_to_loss_s(
    rx: float,
    ry: float,
    rz: float,
    ux: float,
    uy: float,
    uz: float,
    radius_m: float,
    half_height_m: float,
    horizon_s: float,
    vertical: bool,
) -> float:
    r"""The time to the predicted loss of the protected region in straight relative motion, s (inf: none).

    ``r`` is the intruder's position from the ownship, ``u`` the ownship's velocity less the intruder's,
    so that the relative position is :math:`s(t) = r - u t`. Horizontally the region is lost when DO-365's
    modified-tau test holds with the protected radius ``R`` as its DMOD and the law's horizon ``T`` (the
    time by which the law must have reached the cone's edge) as its threshold:
    :math:`|s|^2 - T\,(s \cdot u) \le R^2`, the circle itself when ``T = 0``. That is the convex quadratic
    :math:`u^2 t^2 + (T u^2 - 2 r\cdot u)\,t + (r^2 - T\,r\cdot u - R^2) \le 0`, whose first root is the
    time; it exists whenever the predicted miss is inside ``R`` (at the closest approach the quadratic is
    ``miss^2 - R^2``). With ``vertical`` the altitude difference must also be within ``half_height_m``
    (``|r_z - u_z t| <= h``) at the same time: the start of the two intervals' overlap. Plain floats, so
    that the compiled campaign kernel compiles this one definition.
    """
    u2 = ux * ux + uy * uy
    ru = rx * ux + ry * uy
    c = rx * rx + ry * ry - horizon_s * ru - radius_m * radius_m
    if u2 == 0.0:  # no horizontal relative motion: lost now and for ever, or never
        if c > 0.0:
            return math.inf
        h0, h1 = 0.0, math.inf
    else:
        b = horizon_s * u2 - 2.0 * ru
        disc = b * b - 4.0 * u2 * c
        if disc < 0.0:
            return math.inf
        q = math.sqrt(disc)
        h0, h1 = (-b - q) / (2.0 * u2), (-b + q) / (2.0 * u2)
        if h1 < 0.0:  # behind: passed
            return math.inf
        h0 = max(h0, 0.0)
    v0, v1 = 0.0, math.inf
    if vertical:
        if uz == 0.0:
            if abs(rz) > half_height_m:
                return math.inf
        else:
            ta, tb = (rz - half_height_m) / uz, (rz + half_height_m) / uz
            v0, v1 = max(min(ta, tb), 0.0), max(ta, tb)
    start = max(h0, v0)
    return start if start <= min(h1, v1) else math.inf


def gates_pass(
    p: UncertaintyParams, entry: ThreatEstimate, conflict_for_s: float, t_cpa_s: float, growth_m: float = 0.0
) -> bool:
    """Whether a tracked conflict may be taken: mature, persistent and known well enough, or urgent.

    ``growth_m`` is the radius's uncapped growth (:func:`radius_growth_m`): above ``max_inflation_m`` the
    track cannot tell a conflict from a miss by a wide margin, and the law waits for a better one.
    """
    if t_cpa_s <= p.urgent_time_s:
        return True
    return (
        entry.updates >= p.maturity_updates
        and conflict_for_s >= p.persistence_s - 1e-9
        and growth_m <= p.max_inflation_m
    )


def side_from_miss(
    p: UncertaintyParams, own: AircraftState, entry: ThreatEstimate, relative_bearing_rad: float, range_m: float
) -> int:
    """The avoidance side from the signed predicted miss and its error: +1 left, -1 right (a tie turns right).

    ``m = R_T sin(delta)``, ``delta`` the angle of ``v_rel`` from the line of sight (positive left); the
    side is that of ``m`` unless ``|m| <= z_s sigma_m`` (``side_z_score``), with ``sigma_m`` the miss's error
    from position and velocity together (:func:`miss_sigmas`).
    """
    s_p, s_v = miss_sigmas(p, own, entry)
    m = range_m * math.sin(relative_bearing_rad)
    if abs(m) <= p.side_z_score * math.hypot(s_p, s_v) or m == 0.0:
        return -1
    return 1 if m > 0.0 else -1


def reversed_side(
    p: UncertaintyParams,
    own: AircraftState,
    entry: ThreatEstimate,
    side: int,
    relative_bearing_rad: float,
    range_m: float,
) -> int:
    """The latched ``side``, or its reverse when ``p.reversal`` and the signed predicted miss ``m`` lies on the
    other side by more than ``reversal_z_score sigma_m`` (the notation of :func:`side_from_miss`)."""
    if not p.reversal:
        return side
    m = range_m * math.sin(relative_bearing_rad)
    if side * m < 0.0 and abs(m) > p.reversal_z_score * math.hypot(*miss_sigmas(p, own, entry)):
        return -side
    return side
