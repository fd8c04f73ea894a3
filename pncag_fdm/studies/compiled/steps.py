"""The laws' guidance update as one compiled call, for the scalar simulation loop (:func:`pncag_fdm.sim.loop.run`).

:class:`CompiledPNCAG` and :class:`CompiledMVP` are guidance laws (:class:`~pncag_fdm.guidance.protocol.GuidanceLaw`)
that give the commands of :class:`~pncag_fdm.guidance.law.PNCAG` and :class:`~pncag_fdm.guidance.mvp.MVP`, to the
bit, from one compiled call per update: the law's step on the entries (:func:`.aware.step_pncag`,
:func:`.aware.step_mvp`, the functions the campaign kernels fly on tracks; on perfect information with the
track treatment off, which is what the scalar law does with an entry that is not a track), the navigation
mode and the bound of the command. What the loop pays per update is then the packing of the entries into an
array and one :class:`~pncag_fdm.guidance.types.GuidanceCommand`, instead of the law's Python (about 25 us a
JSBSim update: ``scripts/bench_jsbsim.py``). A JSBSim flight spends most of its time in the loop's Python,
so its campaign flights use them (:func:`compiled_law`); ``tests/studies/test_compiled_steps.py`` flies both
on random encounters and paper cases and demands the same trajectories, commands and rows.

The memory is an array (or a pair of them for MVP), copied at every update: the law stays a pure function
of its inputs and memory. The scalar laws treat an entry as a track when it is one; a source gives entries
of one kind, and a threat coasted with no entry present is of the kind last seen, which the memory keeps.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ...guidance.law import PNCAG
from ...guidance.mvp import MVP
from ...guidance.types import GuidanceCommand, Mode, Plane, ThreatEstimate
from ...guidance.unequipped import Unequipped
from . import aware
from . import mvp as mv
from .common import hypot
from .navigation import RESUMES, accel_enu, bounded, navigation_accel, route_point, speed_recovery
from .tracked import MAX_SLOTS

__all__ = ["CompiledMVP", "CompiledPNCAG", "compiled_law", "entries_array", "update_into"]

#: the navigation's parameters (:func:`pncag_update`, :func:`mvp_update`): the goal, the PN gain, whether it
#: steers in the vertical too, the bound of the command, and MVP's resumption (0 direct, 1 route) with its
#: route look-ahead and speed recovery time constant
NAV = ("goal_x", "goal_y", "goal_z", "gain", "vertical", "max_accel", "resume", "route_lookahead", "time_constant")
_N_GX, _N_GY, _N_GZ, _N_GAIN, _N_VERTICAL, _N_MAX, _N_RESUME, _N_ROUTE, _N_TAU = range(len(NAV))
#: MVP's own memory beside its active conflicts: the nominal speed (NaN before the first update), the start,
#: the speed recovery (0 or 1), and whether the entries last seen were tracks (0 or 1)
S_NOMINAL, S_X0, S_Y0, S_Z0, S_RECOVERING, S_TRACKS = range(6)


@njit(cache=True)
def pncag_update(up, lp, nav, mem, seen, nslot, coast, t, x, y, z, vx, vy, vz):
    """:meth:`PNCAG.step` at time ``t`` on ``seen[:nslot]`` (rows of :mod:`.aware`), ``mem`` updated in place.
    Returns the command: mode, threat (-1: none), plane, side, ``a_h``, ``a_v`` and the reference velocity."""
    mode, a_h, a_v, rux, ruy, ruz, plane, limit = aware.step_pncag(up, lp, mem, seen, nslot, coast, t, x, y, z, vx,
                                                                   vy, vz)  # fmt: skip
    threat, side = -1, 0
    if mode == 0:
        a_h, a_v = navigation_accel(nav[_N_GAIN], nav[_N_VERTICAL] > 0.0, nav[_N_GX], nav[_N_GY], nav[_N_GZ], x, y,
                                    z, vx, vy, vz)  # fmt: skip
        plane = mv.NONE
    else:
        threat, side = int(mem[aware.M_THREAT]), int(mem[aware.M_SIDE])
    a_h, a_v, _ = bounded(a_h, a_v, 0.0, limit)
    return mode, threat, plane, side, a_h, a_v, rux, ruy, ruz


@njit(cache=True)
def _urgent_slot(mem, seen, coast, t, x, y, z, vx, vy, vz):
    """The slot of MVP's most urgent active conflict (least time to CPA, the first on a tie), as
    :meth:`MVP.step` names it, from the conflicts :func:`.aware.step_mvp` kept (their entries: fresh, or the last
    estimate carried to ``t``)."""
    urgent, urgent_t = int(mem[aware.V_CONFLICTS + aware.V_SLOT]), np.inf
    for c in range(int(mem[aware.V_N])):
        row = mem[aware.V_CONFLICTS + c * aware.V_WIDTH : aware.V_CONFLICTS + (c + 1) * aware.V_WIDTH]
        e = row[aware.V_LAST : aware.V_LAST + aware.ROW]
        if row[aware.V_LAST_T] != t:
            aware.coasted(e, row[aware.V_LAST_T], t, coast)
            e = coast
        ok, tc, cx, cy, cz, rng_h, closing = mv.predict(x - e[1], y - e[2], z - e[3], vx - e[4], vy - e[5], vz - e[6])
        if ok and tc < urgent_t:
            urgent, urgent_t = int(row[aware.V_SLOT]), tc
    return urgent


@njit(cache=True)
def mvp_update(up, mp, nav, mem, state, seen, nslot, coast, t, x, y, z, vx, vy, vz):
    """:meth:`MVP.step` at time ``t`` on ``seen[:nslot]``; ``mem`` its active conflicts and ``state`` its nominal
    speed, start and speed recovery, both updated in place. Returns the command: mode, threat (-1: none),
    plane, ``a_h``, ``a_v`` and ``a_along`` (the reference velocity is the ownship's)."""
    if math.isnan(state[S_NOMINAL]):
        state[S_NOMINAL] = hypot(vx, vy)
        state[S_X0], state[S_Y0], state[S_Z0] = x, y, z
    nominal = state[S_NOMINAL]
    recovering = state[S_RECOVERING] > 0.0
    mode, a_h, a_v, a_t, plane, recovering = aware.step_mvp(up, mp, mem, seen, nslot, coast, t, x, y, z, vx, vy, vz,
                                                            nominal, recovering)  # fmt: skip
    threat = -1
    if mode == 0:  # MVP._navigate: direct, or the route's aim point
        tx, ty, tz = nav[_N_GX], nav[_N_GY], nav[_N_GZ]
        if nav[_N_RESUME] > 0.0:
            tx, ty, tz = route_point(tx, ty, tz, state[S_X0], state[S_Y0], state[S_Z0], x, y, z, vx, vy, vz,
                                     nav[_N_ROUTE])  # fmt: skip
        a_h, a_v = navigation_accel(nav[_N_GAIN], nav[_N_VERTICAL] > 0.0, tx, ty, tz, x, y, z, vx, vy, vz)
        a_t = 0.0
        plane = mv.NONE
        if recovering:
            a_t, recovering = speed_recovery(nominal, vx, vy, nav[_N_TAU])
    else:
        threat = _urgent_slot(mem, seen, coast, t, x, y, z, vx, vy, vz)
    state[S_RECOVERING] = 1.0 if recovering else 0.0
    a_h, a_v, a_t = bounded(a_h, a_v, a_t, nav[_N_MAX])
    return mode, threat, plane, a_h, a_v, a_t


# ------------------------------------------------------------------------------ the JSBSim loop's update
#: what :func:`pncag_into`, :func:`mvp_into` and :func:`none_into` write, by slot: the command's row
#: (:data:`pncag_fdm.sim.result.COMMAND_COLUMNS`: mode, threat, plane, side, a_h, a_v and its ENU vector), whether
#: the airframe's bound acted, the bounded ENU vector, and its projection into the autopilot's east, north, up
OUT = ("mode", "threat", "plane", "side", "a_h", "a_v", "ax", "ay", "az", "saturated", "bx", "by", "bz", "east",
       "north", "up")  # fmt: skip
N_OUT = len(OUT)


@njit(cache=True)
def _seam(out, mode, threat, plane, side, a_h, a_v, ux, uy, uz, a_t, vx, vy, seam, jac):
    """The command's row, then what the JSBSim ownship does with it: :meth:`JSBSimOwnship.bounded` (``seam``: its
    :attr:`~pncag_fdm.fdm.ownship.JSBSimOwnship.command_bounds`) and :meth:`JSBSimAircraft.set_command`'s
    projection by ``jac``, into ``out`` (:data:`OUT`)."""
    ax, ay, az = accel_enu(ux, uy, uz, a_h, a_v, a_t)
    out[0], out[1], out[2], out[3], out[4], out[5] = mode, threat, plane, side, a_h, a_v
    out[6], out[7], out[8] = ax, ay, az
    bx, by, bz, sat = ax, ay, az, False
    vxy = hypot(vx, vy)
    if vxy != 0.0:
        cx, cy = vx / vxy, vy / vxy
        along = ax * cx + ay * cy
        h = -ax * cy + ay * cx
        h2 = aware.pymax(-seam[0], aware.pymin(seam[0], h))
        z2 = aware.pymax(seam[1], aware.pymin(seam[2], az))
        if not (h2 == h and z2 == az):
            bx, by, bz, sat = along * cx - h2 * cy, along * cy + h2 * cx, z2, True
    out[9] = 1.0 if sat else 0.0
    out[10], out[11], out[12] = bx, by, bz
    if bx == 0.0 and by == 0.0 and bz == 0.0:
        out[13], out[14], out[15] = bx, by, bz
    else:
        j00, j01, j10, j11 = jac[0], jac[1], jac[2], jac[3]
        det = j00 * j11 - j01 * j10
        out[13] = (j11 * bx - j01 * by) / det
        out[14] = (-j10 * bx + j00 * by) / det
        out[15] = bz


@njit(cache=True)
def pncag_into(out, up, lp, nav, mem, seen, nslot, coast, t, x, y, z, vx, vy, vz, seam, jac):
    """:func:`pncag_update`, then :func:`_seam`."""
    mode, threat, plane, side, a_h, a_v, ux, uy, uz = pncag_update(up, lp, nav, mem, seen, nslot, coast, t, x, y, z,
                                                                   vx, vy, vz)  # fmt: skip
    _seam(out, mode, threat, plane, side, a_h, a_v, ux, uy, uz, 0.0, vx, vy, seam, jac)


@njit(cache=True)
def mvp_into(out, up, mp, nav, mem, state, seen, nslot, coast, t, x, y, z, vx, vy, vz, seam, jac):
    """:func:`mvp_update`, then :func:`_seam` (MVP's reference velocity is the ownship's)."""
    mode, threat, plane, a_h, a_v, a_t = mvp_update(up, mp, nav, mem, state, seen, nslot, coast, t, x, y, z, vx, vy,
                                                    vz)  # fmt: skip
    _seam(out, mode, threat, plane, 0, a_h, a_v, vx, vy, vz, a_t, vx, vy, seam, jac)


@njit(cache=True)
def none_into(out, nav, x, y, z, vx, vy, vz, seam, jac):
    """:class:`~pncag_fdm.guidance.unequipped.Unequipped`'s navigation (unbounded), then :func:`_seam`."""
    a_h, a_v = navigation_accel(nav[_N_GAIN], nav[_N_VERTICAL] > 0.0, nav[_N_GX], nav[_N_GY], nav[_N_GZ], x, y, z,
                                vx, vy, vz)  # fmt: skip
    _seam(out, 0, -1, mv.NONE, 0, a_h, a_v, vx, vy, vz, 0.0, vx, vy, seam, jac)


def entries_array(intruders) -> tuple[np.ndarray, bool | None]:
    """The entries as the rows of :mod:`.aware` (present, position, velocity, covariance, updates, age) and
    whether they are tracks (:class:`ThreatEstimate`; ``None`` with no entry present)."""
    n = len(intruders)
    if n > MAX_SLOTS:
        raise ValueError(f"the compiled law takes at most {MAX_SLOTS} entries, got {n}")
    seen = np.zeros((max(n, 1), aware.ROW))
    tracks = None
    for i, e in enumerate(intruders):
        if e is None:
            continue
        (px, py, pz), (qx, qy, qz) = e.position_m, e.velocity_mps
        seen[i, :7] = (1.0, px, py, pz, qx, qy, qz)
        is_track = isinstance(e, ThreatEstimate)
        if tracks is None:
            tracks = is_track
        elif tracks != is_track:
            raise ValueError("the compiled law takes entries that are all tracks or all states, not both")
        if is_track:
            seen[i, 7:43] = np.asarray(e.covariance, dtype=float).ravel()
            seen[i, 43], seen[i, 44] = e.updates, e.age_s
    return seen, tracks


def _kind_params(law, tracks: bool | None, flags: np.ndarray, i: int) -> np.ndarray:
    """The law's track parameters for entries that are ``tracks`` (``None``: none present, the kind last seen,
    which ``flags[i]`` keeps and is set to the kind now): ``law``'s own, or with the track treatment off."""
    if tracks is None:
        tracks = flags[i] > 0.0
    flags[i] = 1.0 if tracks else 0.0
    return law._up if tracks else law._up_truth


def _truth_params(up: np.ndarray) -> np.ndarray:
    """``up`` with the track treatment off: what the scalar law does with an entry that is not a track."""
    off = up.copy()
    off[aware._U.aware] = 0.0
    return off


class CompiledPNCAG:
    """:class:`~pncag_fdm.guidance.law.PNCAG` (2D and 3D, on states or tracks) by :func:`pncag_update`."""

    name = PNCAG.name

    def __init__(self, law: PNCAG) -> None:
        p = law.params
        self.law = law
        self._up = aware.uncertainty_params(p.uncertainty, p.threat_coast_s, p.preempt_ratio)
        self._up_truth = _truth_params(self._up)
        self._lp = aware.law_params(p)
        g = law.goal_m
        self._nav = np.array([g[0], g[1], g[2], p.navigation_gain, float(p.law == "3d"), p.max_accel_mps2, 0.0, 0.0,
                              0.0])  # fmt: skip

    def initial_memory(self) -> np.ndarray:
        mem = aware.memory(MAX_SLOTS + 1)  # the last slot: whether the entries last seen were tracks
        mem[-1] = 0.0
        return mem

    def step(self, own, intruders, memory: np.ndarray, t_s: float | None = None) -> tuple[GuidanceCommand, np.ndarray]:
        if t_s is None:
            raise ValueError("the compiled law needs the time of its update (t_s)")
        seen, tracks = entries_array(intruders)
        mem = memory.copy()
        up = _kind_params(self, tracks, mem, -1)
        (x, y, z), (vx, vy, vz) = own.position_m, own.velocity_mps
        mode, threat, plane, side, a_h, a_v, ux, uy, uz = pncag_update(
            up, self._lp, self._nav, mem, seen, len(intruders), np.zeros(aware.ROW), float(t_s), x, y, z, vx, vy, vz
        )
        if mode == 0:
            return GuidanceCommand(Mode.NAVIGATION, None, a_h, a_v, own.velocity_mps), mem
        return GuidanceCommand(Mode.AVOIDANCE, threat, a_h, a_v, (ux, uy, uz), Plane(plane), side), mem

    def into(self, memory, out, seen, nslot, tracks, coast, t, x, y, z, vx, vy, vz, seam, jac) -> None:
        """The update written into ``out`` (:data:`OUT`, :func:`pncag_into`), ``memory`` updated in place."""
        up = _kind_params(self, tracks, memory, -1)
        pncag_into(out, up, self._lp, self._nav, memory, seen, nslot, coast, t, x, y, z, vx, vy, vz, seam, jac)


class CompiledMVP:
    """:class:`~pncag_fdm.guidance.mvp.MVP` (each of its options, on states or tracks) by :func:`mvp_update`."""

    name = MVP.name

    def __init__(self, law: MVP) -> None:
        p = law.params
        self.law = law
        self._up = aware.uncertainty_params(p.uncertainty, p.threat_coast_s)
        self._up_truth = _truth_params(self._up)
        self._mp = aware.mvp_params(p)
        g = law.goal_m
        resume = RESUMES[p.resume]
        self._nav = np.array([g[0], g[1], g[2], p.navigation_gain, float(p.vertical_navigation), p.max_accel_mps2,
                              resume, p.route_lookahead_s, p.time_constant_s])  # fmt: skip

    def initial_memory(self) -> tuple[np.ndarray, np.ndarray]:
        return aware.mvp_memory(), np.array([np.nan, 0.0, 0.0, 0.0, 0.0, 0.0])

    def step(self, own, intruders, memory, t_s: float | None = None) -> tuple[GuidanceCommand, tuple]:
        if t_s is None:
            raise ValueError("the compiled law needs the time of its update (t_s)")
        seen, tracks = entries_array(intruders)
        mem, state = memory[0].copy(), memory[1].copy()
        up = _kind_params(self, tracks, state, S_TRACKS)
        (x, y, z), (vx, vy, vz) = own.position_m, own.velocity_mps
        mode, threat, plane, a_h, a_v, a_t = mvp_update(
            up, self._mp, self._nav, mem, state, seen, len(intruders), np.zeros(aware.ROW), float(t_s), x, y, z, vx,
            vy, vz,
        )  # fmt: skip
        v = own.velocity_mps
        if mode == 0:
            return GuidanceCommand(Mode.NAVIGATION, None, a_h, a_v, v, a_along_mps2=a_t), (mem, state)
        return GuidanceCommand(Mode.AVOIDANCE, threat, a_h, a_v, v, Plane(plane), 0, a_t), (mem, state)

    def into(self, memory, out, seen, nslot, tracks, coast, t, x, y, z, vx, vy, vz, seam, jac) -> None:
        """The update written into ``out`` (:data:`OUT`, :func:`mvp_into`), ``memory`` updated in place."""
        mem, state = memory
        up = _kind_params(self, tracks, state, S_TRACKS)
        mvp_into(out, up, self._mp, self._nav, mem, state, seen, nslot, coast, t, x, y, z, vx, vy, vz, seam, jac)


def update_into(law):
    """A function ``(out, seen, nslot, tracks, t, x, y, z, vx, vy, vz, seam, jac)`` that writes ``law``'s update
    into ``out`` (:data:`OUT`): a compiled law's :meth:`~CompiledPNCAG.into` with its memory held inside and
    updated in place (one flight's), or the unequipped ownship's navigation (:func:`none_into`)."""
    coast = np.zeros(aware.ROW)
    if isinstance(law, CompiledPNCAG | CompiledMVP):
        memory = law.initial_memory()

        def update(out, seen, nslot, tracks, t, x, y, z, vx, vy, vz, seam, jac):
            law.into(memory, out, seen, nslot, tracks, coast, t, x, y, z, vx, vy, vz, seam, jac)

        return update
    if isinstance(law, Unequipped):
        g = law.goal_m
        nav = np.array([g[0], g[1], g[2], law.navigation_gain, float(law.vertical), 0.0, 0.0, 0.0, 0.0])

        def none(out, seen, nslot, tracks, t, x, y, z, vx, vy, vz, seam, jac):
            none_into(out, nav, x, y, z, vx, vy, vz, seam, jac)

        return none
    raise TypeError(f"the compiled update flies the laws of compiled_law, not {type(law).__name__}")


def compiled_law(scenario, avoidance: str | None = None):
    """The law of ``scenario`` (:func:`pncag_fdm.guidance.registry.build_law`) with its update compiled: PNCAG and
    MVP as :class:`CompiledPNCAG` and :class:`CompiledMVP`; the unequipped ownship's navigation, a few
    microseconds of Python, as it is."""
    from ...guidance.registry import build_law

    law = build_law(scenario, avoidance)
    if isinstance(law, PNCAG):
        return CompiledPNCAG(law)
    if isinstance(law, MVP):
        return CompiledMVP(law)
    return law
