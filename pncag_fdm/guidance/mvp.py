r"""The modified voltage potential (MVP), the baseline law flown beside PNCAG.

MVP (Eby 1994; Hoekstra, van Gent and Ruigrok 2002) resolves each predicted conflict by the
velocity change that moves its predicted closest point of approach (CPA) out to the edge of
the protected zone, enlarged by a margin factor ``f``. For an intruder at relative position
``d = p_own - p_int`` and relative velocity ``v = v_own - v_int`` (horizontal components)

.. math::

    t_{cpa} = -\frac{d \cdot v}{|v|^2}, \qquad d_{cpa} = d + v\, t_{cpa},

the intruder is in conflict when the straight relative motion is inside the protected zone (the
circle of ``R_p``; for the 3D law the cylinder of ``R_p`` and ``R_h``) at some time between now
and ``lookahead_s``: the look-ahead counts to the loss of separation, not to the CPA, so that a
slow overtake whose CPA is minutes away is caught before it is inside the zone. The velocity
changes are

.. math::

    \Delta v_h = \frac{f R_p - |d_{cpa,h}|}{t_{cpa}} \frac{d_{cpa,h}}{|d_{cpa,h}|}, \qquad
    \Delta v_z = \frac{f R_h - |d_z(t_{in})|}{t_{in}} \operatorname{sign}(d_z(t_{in})),

with ``t_in`` the time the relative motion enters the circle of ``R_p`` (the cylinder is entered
there, before the horizontal CPA, so a climb sized for the CPA alone would be late; ``t_cpa`` when
the motion passes outside the circle) and every time floored at the law's time constant (a
change cannot be flown faster than that).
Changes from several conflicts add up. Which of them is flown is a parameter (``directions``):
``horizontal`` (heading, and speed when ``speed`` is on), ``vertical`` (climb or descent) or
``both`` (per conflict the smaller of the two changes, the nearest way out of the cylinder,
kept for the rest of that conflict).

One-sided (``one_sided``, and on a tracked conflict with ``uncertainty.mode = "aware"``
``uncertainty.one_sided``): a change is never negative, ``max(f R_p - |d_cpa,h|, 0)`` and
``max(f R_h - |d_z(t_in)|, 0)``: a held conflict whose predicted miss is already beyond ``f R``
keeps the present velocity (BlueSky's MVP holds it too, since a pair that is no longer in conflict
adds no change) instead of being pulled back to the zone's edge. Two-sided, the change has the
sign of the error, and a miss beyond the edge is pulled in to it: on radar tracks a vertical
resolution flown to the wrong side by a track's vertical-rate error (the intruder predicted above
while it is below) overshoots the intruder's altitude and is then pulled back through it, which
on the MIT LL encounters induced NMACs.

Ties: a predicted CPA on the intruder's track (``|d_cpa,h|`` below ``1e-9 R_p``) moves to the
right of the relative motion (a head-on passes right, 14 CFR 91.113(e)); a CPA at the
intruder's altitude moves up.

The new velocity ``v_des = v + sum(dv)`` is flown as a heading, speed and flight-path command
through the acceleration seam (:class:`~.types.GuidanceCommand` normal to the ownship's own
velocity, with the along-track component for speed), each error closed with the time
constant ``tau``:

.. math::

    a_h = |v_h| \frac{\psi_{des} - \psi}{\tau}, \quad
    a_v = |v| \frac{\gamma_{des} - \gamma}{\tau}, \quad
    a_{along} = \frac{|v_{des}| - |v|}{\tau},

the commanded horizontal speed kept within ``max_speed_change_fraction`` of the nominal speed
(the speed at the start of the encounter). With ``speed`` off the horizontal speed is kept
and only the heading turns.

Conflict logic: a conflict, once detected, stays *active* until the intruder is past (the
horizontal range opening and the ownship outside the protected zone), so that the resolution
is held while its CPA sits at ``f R_p`` (where the conflict test alone would release it and
the ownship would turn back into the conflict). An active conflict whose entry goes missing
(a lost track) is coasted for ``threat_coast_s`` on its last estimate.

Return to the route (``resume``): with no active conflict the ownship flies navigation mode,
``direct`` to the goal (the PN homing of :mod:`.navigation`, as the unequipped ownship and
PNCAG do) or back onto the ``route``, the straight line from its start to the goal, by homing
on a point of the route ``route_lookahead_s`` of flight ahead of its projection on it. After a
resolution that changed the speed, the speed returns to the nominal one with the time
constant; the along-track channel is then left alone.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import ClassVar

from . import uncertainty as unc
from .navigation import navigation_accel
from .types import AircraftState, GuidanceCommand, Mode, Plane, Vec3, bounded_command, coasted

#: the resolution directions ``directions`` can name
DIRECTIONS = ("horizontal", "vertical", "both")
#: the ways back to the route ``resume`` can name
RESUMES = ("direct", "route")
#: a speed within this of the nominal one ends the speed recovery after a resolution, m/s
SPEED_RECOVERED_MPS = 0.05
#: a predicted CPA closer than this fraction of ``R_p`` to the intruder's track is a tie
_TIE_FRACTION = 1e-9


@dataclass(frozen=True, slots=True)
class MVPParams:
    """Parameters of the MVP law (the scenario's ``[mvp]`` table; see the module docstring).

    Attributes
    ----------
    safety_radius_m, safety_half_height_m:
        ``R_p`` and ``R_h`` of the protected zone (the scenario's ``guidance.safety_radius_m`` and
        ``guidance.safety_half_height_m``: the same zone PNCAG keeps clear), m.
    cylinder:
        Test the vertical too (the 3D law's cylinder); ``False``: the circle of the 2D law.
    lookahead_s:
        Conflicts whose CPA is further ahead are ignored, s.
    margin:
        ``f``, the protected zone's margin factor (>= 1).
    directions:
        ``horizontal``, ``vertical`` or ``both``.
    speed:
        Horizontal resolutions change the speed too (``False``: heading only).
    time_constant_s:
        ``tau``, the time constant of the heading, speed and flight-path errors, s.
    max_speed_change_fraction:
        The commanded horizontal speed stays within this fraction of the nominal speed.
    resume:
        ``direct`` (to the goal) or ``route`` (back onto the start-goal line).
    route_lookahead_s:
        ``route``: the aim point's distance ahead on the route, in seconds of flight.
    navigation_gain:
        PN gain of navigation mode (``guidance.navigation_gain``).
    threat_coast_s:
        An active conflict whose entry goes missing is kept this long on its last estimate, s.
    max_accel_mps2:
        Bound on the command's magnitude (``guidance.max_accel_mps2``), m/s^2.
    one_sided:
        No change that pulls a miss beyond ``f R`` back to the zone's edge (module docstring), on an
        untracked conflict; ``False`` (the default) flies the change from either side. A tracked conflict
        with ``uncertainty.mode = "aware"`` follows ``uncertainty.one_sided``.
    uncertainty:
        How a tracked entry is treated (the scenario's ``[uncertainty]``): with ``mode = "aware"`` a
        tracked conflict's zone is grown as PNCAG's is (:func:`.uncertainty.radius_inflation_m`, and the
        half height with the cylinder), computed when the conflict is found and latched for it (it may
        shrink as the track improves, never grow); MVP
        flies the grown zone as it flies the plain one. ``"off"``: BlueSky's MVP on the track as is.
    """

    safety_radius_m: float = 1000.0
    safety_half_height_m: float = 304.8
    cylinder: bool = False
    lookahead_s: float = 60.0
    margin: float = 1.05
    directions: str = "horizontal"
    speed: bool = True
    time_constant_s: float = 3.0
    max_speed_change_fraction: float = 0.2
    resume: str = "direct"
    route_lookahead_s: float = 30.0
    navigation_gain: float = 3.0
    threat_coast_s: float = 5.0
    max_accel_mps2: float = math.inf
    one_sided: bool = False
    uncertainty: unc.UncertaintyParams = unc.UncertaintyParams()

    def __post_init__(self) -> None:
        for name in ("safety_radius_m", "safety_half_height_m", "lookahead_s", "time_constant_s",
                     "route_lookahead_s", "navigation_gain"):  # fmt: skip
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0.0):
                raise ValueError(f"{name} must be a positive finite number, got {v!r}")
        if not (math.isfinite(self.margin) and self.margin >= 1.0):
            raise ValueError(f"margin must be a finite number >= 1, got {self.margin!r}")
        if not (0.0 <= self.max_speed_change_fraction < 1.0):
            raise ValueError(f"max_speed_change_fraction must be in [0, 1), got {self.max_speed_change_fraction!r}")
        if self.directions not in DIRECTIONS:
            raise ValueError(f"directions must be one of {', '.join(DIRECTIONS)}, got {self.directions!r}")
        if self.resume not in RESUMES:
            raise ValueError(f"resume must be one of {', '.join(RESUMES)}, got {self.resume!r}")
        if not (math.isfinite(self.threat_coast_s) and self.threat_coast_s >= 0.0):
            raise ValueError(f"threat_coast_s must be a non-negative finite number, got {self.threat_coast_s!r}")
        if not self.max_accel_mps2 > 0.0:
            raise ValueError(f"max_accel_mps2 must be positive, got {self.max_accel_mps2!r}")

    @property
    def vertical_navigation(self) -> bool:
        """Navigation steers the altitude too: the 3D law's, or after a vertical resolution."""
        return self.cylinder or self.directions != "horizontal"


@dataclass(frozen=True, slots=True)
class Conflict:
    """One active conflict: its slot, the plane its change is flown in, its last estimate, its zone's growth."""

    slot: int
    plane: Plane
    last_seen: AircraftState
    last_seen_t_s: float
    grown_m: tuple[float, float] = (0.0, 0.0)  #: what the radius and half height grew by (a track's error), m


@dataclass(frozen=True, slots=True)
class MVPMemory:
    """What MVP remembers between updates of one encounter."""

    nominal_speed_mps: float | None = None  #: the horizontal speed at the first update
    start_m: Vec3 | None = None  #: the position at the first update (the route's start)
    active: tuple[Conflict, ...] = ()
    recovering_speed: bool = False  #: a resolution changed the speed; it returns to the nominal one


@dataclass(frozen=True)
class Prediction:
    """The straight-line relative motion of one intruder (:func:`predict`)."""

    t_cpa_s: float  #: time to the horizontal CPA, s
    d_cpa_m: Vec3  #: ownship minus intruder at the horizontal CPA
    range_h_m: float  #: the horizontal range now
    closing: bool  #: the horizontal range is closing
    d_m: Vec3  #: ownship minus intruder now
    v_mps: Vec3  #: ownship minus intruder velocity


def predict(own: AircraftState, intruder: AircraftState) -> Prediction | None:
    """The horizontal CPA of straight relative motion (``None`` with no horizontal relative motion)."""
    dx = own.position_m[0] - intruder.position_m[0]
    dy = own.position_m[1] - intruder.position_m[1]
    dz = own.position_m[2] - intruder.position_m[2]
    vx = own.velocity_mps[0] - intruder.velocity_mps[0]
    vy = own.velocity_mps[1] - intruder.velocity_mps[1]
    vz = own.velocity_mps[2] - intruder.velocity_mps[2]
    v2 = vx * vx + vy * vy
    rh = math.hypot(dx, dy)
    if v2 == 0.0:
        return None
    t = -(dx * vx + dy * vy) / v2
    cpa = (dx + vx * t, dy + vy * t, dz + vz * t)
    return Prediction(t, cpa, rh, dx * vx + dy * vy < 0.0, (dx, dy, dz), (vx, vy, vz))


def horizontal_entry_s(pred: Prediction, radius_m: float) -> float | None:
    """When the straight relative motion enters the circle of ``radius_m`` (negative: inside now), s.

    ``None`` when it passes outside the circle.
    """
    dh = math.hypot(pred.d_cpa_m[0], pred.d_cpa_m[1])
    if dh >= radius_m:
        return None
    return pred.t_cpa_s - math.sqrt(radius_m * radius_m - dh * dh) / math.hypot(pred.v_mps[0], pred.v_mps[1])


def intrusion_interval(pred: Prediction, p: MVPParams) -> tuple[float, float] | None:
    """The times ``(t_in, t_out)`` the straight relative motion is inside the protected zone (``None``: never).

    The zone is the circle of ``R_p`` or, with ``cylinder``, the cylinder of ``R_p`` and ``R_h``.
    """
    dh = math.hypot(pred.d_cpa_m[0], pred.d_cpa_m[1])
    if dh >= p.safety_radius_m:
        return None
    half = math.sqrt(p.safety_radius_m**2 - dh * dh) / math.hypot(pred.v_mps[0], pred.v_mps[1])
    lo, hi = pred.t_cpa_s - half, pred.t_cpa_s + half
    if p.cylinder:
        dz, vz = pred.d_m[2], pred.v_mps[2]
        if vz == 0.0:
            if abs(dz) >= p.safety_half_height_m:
                return None
        else:
            a, b = (-p.safety_half_height_m - dz) / vz, (p.safety_half_height_m - dz) / vz
            lo, hi = max(lo, min(a, b)), min(hi, max(a, b))
    return (lo, hi) if lo < hi else None


def velocity_change(
    own: AircraftState, intruder: AircraftState, pred: Prediction, plane: Plane, p: MVPParams, one_sided: bool = False
) -> Vec3:
    """MVP's velocity change for one conflict in ``plane`` (module docstring), m/s (ENU); ``one_sided``: never
    toward the intruder."""
    floor = 0.0 if one_sided else -math.inf
    if plane == Plane.VERTICAL:
        t, dz = _vertical_target(pred, p)
        s = 1.0 if dz >= 0.0 else -1.0
        return (0.0, 0.0, max(p.margin * p.safety_half_height_m - abs(dz), floor) / t * s)
    t = max(pred.t_cpa_s, p.time_constant_s)
    cx, cy, _ = pred.d_cpa_m
    dh = math.hypot(cx, cy)
    if dh > _TIE_FRACTION * p.safety_radius_m:
        nx, ny = cx / dh, cy / dh
    else:  # on the intruder's track: to the right of the relative motion
        vx, vy, _ = pred.v_mps
        vn = math.hypot(vx, vy)
        nx, ny = vy / vn, -vx / vn
    k = max(p.margin * p.safety_radius_m - dh, floor) / t
    return (k * nx, k * ny, 0.0)


def _vertical_target(pred: Prediction, p: MVPParams) -> tuple[float, float]:
    """The time a vertical change is sized for and the vertical separation predicted then.

    The cylinder is entered when the ownship enters the circle of ``R_p``, before the horizontal CPA: the
    vertical change is sized to reach ``f R_h`` then (at the CPA when the motion passes outside the circle),
    floored at the time constant.
    """
    entry = horizontal_entry_s(pred, p.safety_radius_m)
    t = pred.t_cpa_s if entry is None else entry
    return max(t, p.time_constant_s), pred.d_m[2] + pred.v_mps[2] * max(t, 0.0)


def choose_plane(pred: Prediction, p: MVPParams) -> Plane:
    """The plane a new conflict is resolved in: the allowed one, or with ``both`` the smaller velocity change."""
    if p.directions == "horizontal":
        return Plane.HORIZONTAL
    if p.directions == "vertical":
        return Plane.VERTICAL
    cx, cy, _ = pred.d_cpa_m
    dv_h = (p.margin * p.safety_radius_m - math.hypot(cx, cy)) / max(pred.t_cpa_s, p.time_constant_s)
    t, dz = _vertical_target(pred, p)
    dv_z = (p.margin * p.safety_half_height_m - abs(dz)) / t
    return Plane.VERTICAL if dv_z < dv_h else Plane.HORIZONTAL


def _wrap(a: float) -> float:
    return math.remainder(a, 2.0 * math.pi)


@dataclass(frozen=True)
class MVP:
    """The MVP law (module docstring). Call :meth:`step` at each guidance update."""

    params: MVPParams
    goal_m: Vec3
    name: ClassVar[str] = "mvp"

    def initial_memory(self) -> MVPMemory:
        return MVPMemory()

    def _zone(self, grown_m: tuple[float, float]) -> MVPParams:
        """The parameters with the zone grown by ``grown_m`` (radius, half height)."""
        if grown_m == (0.0, 0.0):
            return self.params
        p = self.params
        return replace(p, safety_radius_m=p.safety_radius_m + grown_m[0],
                       safety_half_height_m=p.safety_half_height_m + grown_m[1])  # fmt: skip

    def _growth(self, own: AircraftState, entry: AircraftState) -> tuple[float, float]:
        u = self.params.uncertainty
        if not unc.tracked(u, entry):
            return (0.0, 0.0)
        vertical = unc.half_height_inflation_m(u, own, entry) if self.params.cylinder else 0.0
        return (unc.radius_inflation_m(u, own, entry), vertical)

    def _in_conflict(self, pred: Prediction | None, p: MVPParams | None = None) -> bool:
        """The straight relative motion is inside the zone at some time from now to ``lookahead_s``."""
        if pred is None:
            return False
        p = self.params if p is None else p
        span = intrusion_interval(pred, p)
        return span is not None and span[1] > 0.0 and span[0] <= p.lookahead_s

    def _is_past(
        self, own: AircraftState, intruder: AircraftState, pred: Prediction | None, p: MVPParams | None = None
    ) -> bool:
        p = self.params if p is None else p
        if pred is None:
            return True
        inside = pred.range_h_m < p.safety_radius_m and (
            not p.cylinder or abs(own.position_m[2] - intruder.position_m[2]) < p.safety_half_height_m
        )
        return not pred.closing and not inside

    def step(
        self,
        own: AircraftState,
        intruders: Sequence[AircraftState | None],
        memory: MVPMemory,
        t_s: float | None = None,
    ) -> tuple[GuidanceCommand, MVPMemory]:
        """One guidance update at time ``t_s``: the command and the memory for the next update."""
        p = self.params
        vx, vy, vz = own.velocity_mps
        vh = math.hypot(vx, vy)
        if memory.nominal_speed_mps is None:
            memory = replace(memory, nominal_speed_mps=vh, start_m=tuple(own.position_m))
        t_now = -math.inf if t_s is None else t_s
        # the active conflicts, each with its entry now: fresh, coasted on its last estimate, or released
        active: list[Conflict] = []
        entries: list[AircraftState] = []
        for c in memory.active:
            entry = intruders[c.slot] if c.slot < len(intruders) else None
            if entry is not None:
                c = replace(c, last_seen=entry, last_seen_t_s=t_now)
            elif t_s is not None and t_s - c.last_seen_t_s <= p.threat_coast_s:
                entry = coasted(c.last_seen, c.last_seen_t_s, t_s)
            else:
                continue
            if c.grown_m != (0.0, 0.0):  # the latched growth may shrink as the track improves, never grow
                now = self._growth(own, entry)
                c = replace(c, grown_m=(min(c.grown_m[0], now[0]), min(c.grown_m[1], now[1])))
            if not self._is_past(own, entry, predict(own, entry), self._zone(c.grown_m)):
                active.append(c)
                entries.append(entry)
        known = {c.slot for c in active}
        for i, entry in enumerate(intruders):
            if entry is None or i in known:
                continue
            pred = predict(own, entry)
            grown = self._growth(own, entry)
            pc = self._zone(grown)
            if self._in_conflict(pred, pc):
                active.append(Conflict(i, choose_plane(pred, pc), entry, t_now, grown))
                entries.append(entry)
        if not active:
            return self._navigate(own, memory)
        dvx = dvy = dvz = 0.0
        urgent, urgent_t = active[0], math.inf
        for c, entry in zip(active, entries, strict=True):
            pred = predict(own, entry)
            if pred is None:
                continue
            one_sided = p.uncertainty.one_sided if unc.tracked(p.uncertainty, entry) else p.one_sided
            d = velocity_change(own, entry, pred, c.plane, self._zone(c.grown_m), one_sided)
            dvx, dvy, dvz = dvx + d[0], dvy + d[1], dvz + d[2]
            if pred.t_cpa_s < urgent_t:
                urgent, urgent_t = c, pred.t_cpa_s
        # the new velocity, as heading, horizontal speed and climb
        hx, hy = vx + dvx, vy + dvy
        if p.speed and (dvx or dvy):
            v0 = memory.nominal_speed_mps
            sh = min(max(math.hypot(hx, hy), v0 * (1.0 - p.max_speed_change_fraction)),
                     v0 * (1.0 + p.max_speed_change_fraction))  # fmt: skip
            recovering = True
        else:
            sh = vh
            recovering = memory.recovering_speed
        psi_err = _wrap(math.atan2(hy, hx) - math.atan2(vy, vx)) if (hx or hy) and vh > 0.0 else 0.0
        tau = p.time_constant_s
        a_h = vh * psi_err / tau
        vn = math.hypot(vh, vz)
        gamma_err = math.atan2(vz + dvz, sh) - math.atan2(vz, vh)
        a_v = vn * gamma_err / tau
        a_along = (math.hypot(sh, vz + dvz) - vn) / tau if p.speed and (dvx or dvy) else 0.0
        cmd = GuidanceCommand(Mode.AVOIDANCE, urgent.slot, a_h, a_v, own.velocity_mps, urgent.plane, 0, a_along)
        mem = replace(memory, active=tuple(active), recovering_speed=recovering)
        return bounded_command(cmd, self.params.max_accel_mps2), mem

    def _navigate(self, own: AircraftState, memory: MVPMemory) -> tuple[GuidanceCommand, MVPMemory]:
        p = self.params
        target = self.goal_m if p.resume == "direct" else self._route_point(own, memory.start_m)
        a_h, a_v = navigation_accel(own, target, p.navigation_gain, vertical=p.vertical_navigation)
        a_along = 0.0
        recovering = memory.recovering_speed
        if recovering:
            vh = math.hypot(own.velocity_mps[0], own.velocity_mps[1])
            err = memory.nominal_speed_mps - vh
            if abs(err) <= SPEED_RECOVERED_MPS:
                recovering = False
            else:
                a_along = err / p.time_constant_s
        cmd = GuidanceCommand(Mode.NAVIGATION, None, a_h, a_v, own.velocity_mps, a_along_mps2=a_along)
        return bounded_command(cmd, self.params.max_accel_mps2), replace(memory, active=(), recovering_speed=recovering)

    def _route_point(self, own: AircraftState, start: Vec3) -> Vec3:
        """The aim point on the start-goal line, ``route_lookahead_s`` of flight ahead of the ownship's projection."""
        gx, gy, gz = (self.goal_m[k] - start[k] for k in range(3))
        length = math.sqrt(gx * gx + gy * gy + gz * gz)
        if length == 0.0:
            return self.goal_m
        ex, ey, ez = gx / length, gy / length, gz / length
        px, py, pz = (own.position_m[k] - start[k] for k in range(3))
        s = px * ex + py * ey + pz * ez
        speed = math.sqrt(sum(c * c for c in own.velocity_mps))
        s_aim = max(s, 0.0) + self.params.route_lookahead_s * speed
        if s_aim >= length:
            return self.goal_m
        return (start[0] + s_aim * ex, start[1] + s_aim * ey, start[2] + s_aim * ez)
