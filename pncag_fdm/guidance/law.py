"""The PNCAG law as a strategy object: mode switching, threat ranking, memory.

:class:`PNCAG` combines the avoidance laws (2D: :mod:`.pncag2d`, 3D: :mod:`.pncag3d`)
with navigation mode (:mod:`.navigation`) as in Table 1. It is pure: the memory of
one encounter (mode, threat, side, plane) is an explicit :class:`GuidanceMemory`
passed in and returned, so the same law object serves any number of encounters.

Switching rule (documented here because the paper has none beyond Table 1):

* **Entering avoidance.** An intruder is a *candidate* when it is in conflict: in
  2D the relative velocity points into its obstacle cone and the range is closing
  (Table 1); in 3D the straight relative motion enters its safety cylinder ahead
  (:func:`.pncag3d.in_conflict_3d`). Optionally only conflicts whose time to
  closest approach is within ``lookahead_s`` count (default: no limit, as in the
  paper).
* **Staying in avoidance.** Once a threat is chosen the law keeps steering to its
  avoidance vector, on the side chosen at the start, until the threat is *past*:
  the horizontal range is opening and the ownship is horizontally outside the
  safety radius. Staying until then, rather than leaving as soon as ``v_rel``
  touches the cone's edge (where PN puts it), is what keeps the modes from
  chattering; in 3D it keeps a vertical avoidance over or under the cylinder until
  the ownship is horizontally clear.
* **Several intruders.** Candidates are ranked by their time to closest approach
  in straight relative motion; the most urgent is the threat. A candidate
  pre-empts the current threat only when its time to closest approach is below
  ``preempt_ratio`` (default 0.8) times the current threat's, a hysteresis that
  stops two similar threats from trading places at every update.
* **Navigation.** With no threat the ownship homes on its goal (:mod:`.navigation`).
* **Tracks.** An entry that is a :class:`~.types.ThreatEstimate` (a track with its covariance) is
  treated as :mod:`.uncertainty` says when ``params.uncertainty.mode`` is ``"aware"`` (the default):
  its region grows with the track's error and is latched for the avoidance, it counts only within the
  tracks' look-ahead, it is taken only when confirmed, released with hysteresis, and (2D) flown one-sided
  with a bounded command. The truth is flown as the paper's law flies it, one-sided in the ``do365``
  region (:attr:`PNCAGParams.one_sided`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import ClassVar

from ..core.standards import DO365, F3442
from . import pncag2d, pncag3d
from . import uncertainty as unc
from .navigation import navigation_accel
from .types import (
    DEFAULT_TIE_TOLERANCE_RAD,
    AircraftState,
    GuidanceCommand,
    Mode,
    Plane,
    Vec3,
    bounded_command,
    coasted,
)

LAWS = ("2d", "3d")
#: the regions the law can protect: the paper's safety circle, DO-365's well-clear volume, or F3442's
REGIONS = ("paper", "do365", "f3442")


@dataclass(frozen=True, slots=True)
class PNCAGParams:
    """Parameters of the PNCAG law.

    Attributes
    ----------
    law:
        ``"2d"`` (Section 2) or ``"3d"`` (Section 6).
    navigation_constant:
        ``N`` of Eqs. (1), (39), (40); the stability analysis asks ``N > 2`` (Eq. 13).
    safety_radius_m:
        ``R_p``, radius of the safety circle / cylinder, m.
    safety_half_height_m:
        ``R_h``, half height of the safety cylinder, m (3D).
    altitude_min_m, altitude_max_m:
        Operating altitude band of the vertical weights (63)-(64), m (3D).
    navigation_gain:
        PN gain on the goal's line of sight in navigation mode.
    tie_tolerance_rad:
        Relative bearings within this of zero are a head-on tie, broken to the right.
    lookahead_s:
        Conflicts whose time to closest approach exceeds this are ignored, s.
    preempt_ratio:
        Hysteresis of the threat ranking (see module docstring), in (0, 1].
    latch_plane:
        3D: keep the plane chosen by Eq. (73) for the rest of one avoidance.
    vertical_hold_time_s:
        3D: time constant of the vertical hold, the terminal phase of a vertical avoidance
        (:func:`.pncag3d.vertical_command`), s.
    blind_time_s:
        3D: the vertical PN is switched off this long before the front edge of the cylinder, s.
    threat_coast_s:
        A threat whose entry goes missing (no track: a lost track, a dropped update) is kept for this
        long, its last estimate carried forward at constant velocity, before it is released, s.
    max_accel_mps2:
        Bound on the magnitude of every command, m/s^2 (direction kept); ``inf`` (the default,
        as in the paper) leaves the law unbounded. The law is singular on the safety
        boundary (``tan(lambda)`` of Eq. 2 as ``R_T -> R_p``): an airframe that lags the
        command reaches the boundary still closing and is asked for an unbounded turn there.
    region:
        The region the law protects: ``"paper"`` (the safety circle or cylinder of ``R_p`` and ``R_h``,
        reached at its edge, as in the paper) or ``"do365"``, DO-365's well clear: in 2D
        (:func:`.pncag2d.well_clear_gain`) the cone is that of the circle of radius
        :attr:`protected_radius_m`, and the command drives the relative velocity to its edge by the
        modified-tau horizon :attr:`horizon_s` instead of at the circle; in 3D the cylinder is that of
        :attr:`protected_radius_m` and :attr:`protected_half_height_m`, swept :attr:`horizon_s` of
        relative motion toward the ownship (:mod:`.pncag3d.command`, "The well-clear region"); or
        ``"f3442"``, ASTM F3442's well clear (a cylinder of DMOD 2000 ft and ZTHR 250 ft, with no time
        test): the paper's region with the circle of ``(1 + margin) DMOD`` and the half height
        ``(1 + margin) ZTHR``, reached at its edge (no horizon: a volume in space only, which the paper's
        law protects as it is).
    region_margin:
        ``do365``: the protected radius is ``(1 + margin) HMD*`` and the half height ``(1 + margin) ZTHR``;
        ``f3442``: ``(1 + margin) DMOD`` and ``(1 + margin) ZTHR`` of F3442; a fraction.
    region_time_margin_s:
        ``do365``: the horizon is DO-365's modified tau threshold plus this, s.
    one_sided:
        2D: the one-sided command (:mod:`.uncertainty`) on an untracked threat (the truth, or a track with
        ``uncertainty.mode = "off"``): while ``v_rel`` points outside the cone on the kept side, a command
        that would turn it back toward the line of sight is not flown. ``None`` (the default): on in the
        ``do365`` region, off in the paper's and ``f3442``'s (the paper's law on F3442's cylinder), whose
        Eq. (1) drives ``v_rel`` to the cone's edge from either side. An intruder that turns away after the
        threat was taken moves ``v_rel`` out of the cone; PN then pulls the ownship back in to the edge,
        toward the intruder, which for an intruder that keeps manoeuvring induces the loss it was avoiding
        (the MIT LL campaigns). A tracked threat follows ``uncertainty.one_sided``.
    uncertainty:
        How a tracked entry is treated (:class:`~.uncertainty.UncertaintyParams`).
    """

    law: str = "2d"
    navigation_constant: float = 3.0
    safety_radius_m: float = 1000.0
    safety_half_height_m: float = 304.8
    altitude_min_m: float = -math.inf
    altitude_max_m: float = math.inf
    navigation_gain: float = 3.0
    tie_tolerance_rad: float = DEFAULT_TIE_TOLERANCE_RAD
    lookahead_s: float = math.inf
    preempt_ratio: float = 0.8
    latch_plane: bool = True
    vertical_hold_time_s: float = 2.0
    blind_time_s: float = 0.25
    threat_coast_s: float = 5.0
    max_accel_mps2: float = math.inf
    region: str = "paper"
    region_margin: float = 0.1
    region_time_margin_s: float = 5.0
    one_sided: bool | None = None
    uncertainty: unc.UncertaintyParams = unc.UncertaintyParams()

    @property
    def protected_radius_m(self) -> float:
        """The radius of the circle whose cone the law avoids, m: ``R_p``, ``(1 + margin) HMD*`` (DO-365) or
        ``(1 + margin) DMOD`` (F3442)."""
        if self.region == "do365":
            return (1.0 + self.region_margin) * DO365.hmd_star_m
        if self.region == "f3442":
            return (1.0 + self.region_margin) * F3442.dmod_m
        return self.safety_radius_m

    @property
    def protected_half_height_m(self) -> float:
        """The half height of the 3D law's cylinder, m: ``R_h``, or ``(1 + margin) ZTHR`` (DO-365's or F3442's)."""
        if self.region == "do365":
            return (1.0 + self.region_margin) * DO365.zthr_m
        if self.region == "f3442":
            return (1.0 + self.region_margin) * F3442.zthr_m
        return self.safety_half_height_m

    @property
    def one_sided_untracked(self) -> bool:
        """Whether the one-sided command applies to an untracked threat (:attr:`one_sided` resolved)."""
        return self.region == "do365" if self.one_sided is None else self.one_sided

    @property
    def horizon_s(self) -> float:
        """The time before the tangent point by which the cone's edge must be reached, s (0: at it)."""
        if self.region == "do365":
            return DO365.taumod_s + self.region_time_margin_s
        return 0.0

    def __post_init__(self) -> None:
        if self.law not in LAWS:
            raise ValueError(f"law must be one of {LAWS}, got {self.law!r}")
        if self.region not in REGIONS:
            raise ValueError(f"region must be one of {REGIONS}, got {self.region!r}")
        if not (math.isfinite(self.region_margin) and self.region_margin >= 0.0):
            raise ValueError(f"region_margin must be a non-negative finite number, got {self.region_margin!r}")
        if not (math.isfinite(self.region_time_margin_s) and self.region_time_margin_s >= 0.0):
            raise ValueError(
                f"region_time_margin_s must be a non-negative finite number, got {self.region_time_margin_s!r}"
            )
        for name in (
            "navigation_constant",
            "safety_radius_m",
            "safety_half_height_m",
            "navigation_gain",
            "vertical_hold_time_s",
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} must be a positive finite number, got {value!r}")
        if not self.altitude_min_m < self.altitude_max_m:
            raise ValueError("altitude_min_m must be below altitude_max_m")
        if not (math.isfinite(self.threat_coast_s) and self.threat_coast_s >= 0.0):
            raise ValueError(f"threat_coast_s must be a non-negative finite number, got {self.threat_coast_s!r}")
        if not (math.isfinite(self.blind_time_s) and self.blind_time_s >= 0.0):
            raise ValueError(f"blind_time_s must be a non-negative finite number, got {self.blind_time_s!r}")
        if not self.max_accel_mps2 > 0.0:
            raise ValueError(f"max_accel_mps2 must be positive, got {self.max_accel_mps2!r}")
        if not (self.tie_tolerance_rad >= 0.0 and self.lookahead_s > 0.0 and 0.0 < self.preempt_ratio <= 1.0):
            raise ValueError("tie_tolerance_rad >= 0, lookahead_s > 0 and 0 < preempt_ratio <= 1 are required")


@dataclass(frozen=True, slots=True)
class GuidanceMemory:
    """What the law remembers between updates of one encounter."""

    mode: Mode = Mode.NAVIGATION
    threat: int | None = None
    side: int = 0
    plane: Plane = Plane.NONE
    vertical: int = 0  #: 3D: +1 over, -1 under the cylinder once chosen (Table 4), 0 not yet
    last_seen: AircraftState | None = None  #: the threat's last estimate (for coasting it)
    last_seen_t_s: float = -math.inf  #: when it was seen, s
    #: a tracked threat's region, latched when it was taken: radius and half height, m (NaN: the params')
    radius_m: float = math.nan
    half_height_m: float = math.nan
    past_since_s: float = math.nan  #: a tracked threat has been past since then, s (NaN: it is not)
    #: tracked conflicts not yet taken, as ``(slot, time their conflict began)``
    pending: tuple[tuple[int, float], ...] = ()


def _seen(mem: GuidanceMemory, last_seen: AircraftState | None, t_s: float) -> GuidanceMemory:
    """``mem`` with the threat's last estimate and its time (``dataclasses.replace``, cheaper)."""
    return GuidanceMemory(mem.mode, mem.threat, mem.side, mem.plane, mem.vertical, last_seen, t_s,
                          mem.radius_m, mem.half_height_m, mem.past_since_s, mem.pending)  # fmt: skip


@dataclass(frozen=True)
class PNCAG:
    """The PNCAG law with its mode logic. Call :meth:`step` at each guidance update."""

    params: PNCAGParams
    goal_m: Vec3
    _p3d: object = field(default=None, init=False, repr=False, compare=False)
    #: the law's name in ``guidance.avoidance`` (:class:`~pncag_fdm.guidance.protocol.GuidanceLaw`)
    name: ClassVar[str] = "pncag"

    def initial_memory(self) -> GuidanceMemory:
        """The memory at the start of an encounter: navigation, no threat."""
        return GuidanceMemory()

    def __post_init__(self) -> None:
        if self.params.law == "3d":
            p = self.params
            object.__setattr__(
                self,
                "_p3d",
                pncag3d.PNCAG3DParams(
                    navigation_constant=p.navigation_constant,
                    safety_radius_m=p.protected_radius_m,
                    safety_half_height_m=p.protected_half_height_m,
                    altitude_min_m=p.altitude_min_m,
                    altitude_max_m=p.altitude_max_m,
                    tie_tolerance_rad=p.tie_tolerance_rad,
                    latch_plane=p.latch_plane,
                    vertical_hold_time_s=p.vertical_hold_time_s,
                    blind_time_s=p.blind_time_s,
                    horizon_s=p.horizon_s,
                ),
            )

    # -- threat assessment ---------------------------------------------------------------
    def _in_conflict(
        self, own: AircraftState, intruder: AircraftState, geom: pncag2d.Geometry2D, radius_m: float, p3d
    ) -> bool:
        if self.params.law == "2d":
            hit = pncag2d.in_obstacle_cone(geom, radius_m)
        else:
            hit = pncag3d.in_conflict_3d(own, intruder, p3d)
        return hit and time_to_cpa_s(own, intruder, self.params.law == "3d") <= self.params.lookahead_s

    def _is_past(self, geom: pncag2d.Geometry2D, radius_m: float) -> bool:
        return geom.range_rate_mps >= 0.0 and geom.range_m >= radius_m

    def _region(self, own: AircraftState, entry: AircraftState) -> tuple[float, float, object, float]:
        """The region of ``entry``: radius, half height (NaN: the params'), the 3D parameters to fly it, and
        the radius's uncapped growth (for the track-quality gate; 0 untracked)."""
        u = self.params.uncertainty
        if not unc.tracked(u, entry):
            return math.nan, math.nan, self._p3d, 0.0
        growth = unc.radius_growth_m(u, own, entry)
        radius = self.params.protected_radius_m + min(growth, u.max_inflation_m)
        if self.params.law == "2d":
            return radius, math.nan, None, growth
        half = self.params.protected_half_height_m + unc.half_height_inflation_m(u, own, entry)
        return radius, half, self._latched_3d(radius, half), growth

    def _tracked_time(
        self, own: AircraftState, entry: AircraftState, t_cpa_s: float, radius_m: float, half_height_m: float
    ) -> float:
        """The time a tracked conflict's look-ahead counts: to the closest approach, or (with
        ``uncertainty.lookahead_to = "loss"``) to the predicted loss of the region (:func:`.time_to_loss_s`)."""
        if self.params.uncertainty.lookahead_to == "cpa":
            return t_cpa_s
        dim3 = self.params.law == "3d"
        half = self.params.protected_half_height_m if math.isnan(half_height_m) else half_height_m
        return unc.time_to_loss_s(*unc.relative_state(own, entry), radius_m, half, self.params.horizon_s, dim3)

    def _latched_3d(self, radius_m: float, half_height_m: float):
        if self._p3d is None or math.isnan(radius_m):
            return self._p3d
        return replace(self._p3d, safety_radius_m=radius_m, safety_half_height_m=half_height_m)

    def step(
        self,
        own: AircraftState,
        intruders: Sequence[AircraftState | None],
        memory: GuidanceMemory,
        t_s: float | None = None,
    ) -> tuple[GuidanceCommand, GuidanceMemory]:
        """One guidance update at time ``t_s``: the command and the memory for the next update.

        ``intruders`` may hold ``None`` where an intruder is not known (no track); the law
        then ignores that entry. A *threat* whose entry goes missing is coasted: its last
        estimate, carried forward at constant velocity, stands in for it for up to
        ``params.threat_coast_s`` after it was last seen; then it is released. Coasting needs
        the time: without ``t_s`` a missing threat is released at once.
        """
        if memory.threat is not None and t_s is not None:
            i = memory.threat
            entry = intruders[i] if i < len(intruders) else None
            if entry is not None:
                memory = _seen(memory, entry, t_s)
            elif memory.last_seen is not None and t_s - memory.last_seen_t_s <= self.params.threat_coast_s:
                intruders = list(intruders) + [None] * max(0, i + 1 - len(intruders))
                intruders[i] = coasted(memory.last_seen, memory.last_seen_t_s, t_s)
        cmd, mem = self._step(own, intruders, memory, t_s)
        if t_s is not None and mem.threat is not None:
            if mem.threat == memory.threat and memory.last_seen is not None:
                mem = _seen(mem, memory.last_seen, memory.last_seen_t_s)
            else:  # a new threat: seen now
                mem = _seen(mem, intruders[mem.threat], t_s)
        limit = self.params.max_accel_mps2
        if mem.threat is not None and unc.tracked(self.params.uncertainty, intruders[mem.threat]):
            limit = min(limit, self.params.uncertainty.max_accel_mps2)
        return bounded_command(cmd, limit), mem

    def _step(
        self,
        own: AircraftState,
        intruders: Sequence[AircraftState | None],
        memory: GuidanceMemory,
        t_s: float | None = None,
    ) -> tuple[GuidanceCommand, GuidanceMemory]:
        p = self.params
        u = p.uncertainty
        geoms = []
        for intr in intruders:
            try:
                geoms.append(None if intr is None else pncag2d.geometry_2d(own, intr))
            except ValueError:
                geoms.append(None)
        threat, side, plane, vertical = memory.threat, memory.side, memory.plane, memory.vertical
        radius, half, past_since = memory.radius_m, memory.half_height_m, memory.past_since_s
        if threat is not None:
            g = geoms[threat] if threat < len(intruders) else None
            if g is None:
                threat = None
            elif self._is_past(g, p.protected_radius_m if math.isnan(radius) else radius):
                if unc.tracked(u, intruders[threat]) and t_s is not None:  # release with hysteresis
                    past_since = t_s if math.isnan(past_since) else past_since
                    if t_s - past_since >= u.release_s - 1e-9:
                        threat = None
                else:
                    threat = None
            else:
                past_since = math.nan
            if threat is None:
                side, plane, vertical, radius, half, past_since = 0, Plane.NONE, 0, math.nan, math.nan, math.nan
            elif not math.isnan(radius):  # the latched region may shrink as the track improves, never grow
                now = self._region(own, intruders[threat])
                radius = min(radius, now[0])
                half = half if math.isnan(half) else min(half, now[1])
        began = dict(memory.pending)
        pending = []
        best, best_t, best_region = None, math.inf, None
        for i, (intr, g) in enumerate(zip(intruders, geoms, strict=True)):
            if i == threat or g is None:
                continue
            region = self._region(own, intr)
            r_i = p.protected_radius_m if math.isnan(region[0]) else region[0]
            if not self._in_conflict(own, intr, g, r_i, region[2]):
                continue
            t = time_to_cpa_s(own, intr, p.law == "3d")
            tracked = unc.tracked(u, intr)
            if tracked:
                t_u = self._tracked_time(own, intr, t, r_i, region[1])
                if t_u > u.lookahead_s and not (
                    t_u <= u.far_lookahead_s and self._in_conflict(own, intr, g, p.protected_radius_m, self._p3d)
                ):
                    continue  # a track's prediction that far ahead does not count (unless, far, the estimate's)
            if tracked and t_s is not None:  # a tracked conflict: taken once confirmed
                since = began.get(i, t_s)
                if not unc.gates_pass(u, intr, t_s - since, t, region[3]):
                    pending.append((i, since))
                    continue
            if t < best_t:
                best, best_t, best_region = i, t, region
        if best is not None and (
            threat is None or best_t < p.preempt_ratio * time_to_cpa_s(own, intruders[threat], p.law == "3d")
        ):
            threat, side, plane, vertical, past_since = best, 0, Plane.NONE, 0, math.nan
            radius, half = best_region[0], best_region[1]
        pending = tuple(pending)
        if threat is None:
            a_h, a_v = navigation_accel(own, self.goal_m, p.navigation_gain, vertical=p.law == "3d")
            cmd = GuidanceCommand(Mode.NAVIGATION, None, a_h, a_v, own.velocity_mps)
            return cmd, GuidanceMemory(pending=pending)
        intr = intruders[threat]
        u_rel = (
            own.velocity_mps[0] - intr.velocity_mps[0],
            own.velocity_mps[1] - intr.velocity_mps[1],
            own.velocity_mps[2] - intr.velocity_mps[2],
        )
        is_tracked = unc.tracked(u, intr)
        if not math.isnan(past_since):  # past, held for the release: no avoidance command (straight flight)
            cmd = GuidanceCommand(Mode.AVOIDANCE, threat, 0.0, 0.0, u_rel, plane if p.law == "3d" else Plane.HORIZONTAL,
                                  side)  # fmt: skip
            return cmd, GuidanceMemory(Mode.AVOIDANCE, threat, side, plane, vertical, radius_m=radius,
                                       half_height_m=half, past_since_s=past_since, pending=pending)  # fmt: skip
        if p.law == "2d":
            g = geoms[threat]
            r = p.protected_radius_m if math.isnan(radius) else radius
            if side == 0:
                if is_tracked:
                    side = unc.side_from_miss(u, own, intr, g.relative_bearing_rad, g.range_m)
                else:
                    side = pncag2d.choose_side(g, p.tie_tolerance_rad)
            elif is_tracked:
                side = unc.reversed_side(u, own, intr, side, g.relative_bearing_rad, g.range_m)
            a_h = pncag2d.avoidance_accel(g, p.navigation_constant, r, side, p.horizon_s)
            one_sided = u.one_sided if is_tracked else p.one_sided_untracked
            if one_sided and g.range_m > r and side * a_h < 0.0:  # never back toward the intruder
                if side * g.relative_bearing_rad >= g.cone_half_angle(r):
                    a_h = 0.0
            cmd = GuidanceCommand(Mode.AVOIDANCE, threat, a_h, 0.0, u_rel, Plane.HORIZONTAL, side)
            return cmd, GuidanceMemory(Mode.AVOIDANCE, threat, side, Plane.HORIZONTAL, radius_m=radius,
                                       past_since_s=past_since, pending=pending)  # fmt: skip
        a_h, a_v, plane, side, vertical = pncag3d.avoidance_command_3d_lean(
            own,
            intr,
            self._latched_3d(radius, half),
            side=side,
            plane=plane if p.latch_plane and plane != Plane.NONE else None,
            vertical_direction=vertical,
        )
        cmd = GuidanceCommand(Mode.AVOIDANCE, threat, a_h, a_v, u_rel, plane, side)
        return cmd, GuidanceMemory(Mode.AVOIDANCE, threat, side, plane, vertical, radius_m=radius, half_height_m=half,
                                   past_since_s=past_since, pending=pending)  # fmt: skip


def time_to_cpa_s(own: AircraftState, intruder: AircraftState, vertical: bool) -> float:
    """Time to the closest point of approach in straight relative motion, s (inf if opening).

    Horizontal only when not ``vertical`` (the 2D law, which ignores altitude). The one
    implementation of the concept in the package.
    """
    rx = intruder.position_m[0] - own.position_m[0]
    ry = intruder.position_m[1] - own.position_m[1]
    ux = own.velocity_mps[0] - intruder.velocity_mps[0]
    uy = own.velocity_mps[1] - intruder.velocity_mps[1]
    if vertical:
        rz = intruder.position_m[2] - own.position_m[2]
        uz = own.velocity_mps[2] - intruder.velocity_mps[2]
    else:
        rz = uz = 0.0
    u2 = ux * ux + uy * uy + uz * uz
    closing = rx * ux + ry * uy + rz * uz
    if u2 == 0.0 or closing <= 0.0:
        return math.inf
    return closing / u2
