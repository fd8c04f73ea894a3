"""Many aircraft in one sky, each flying its own law.

A :class:`Sky` holds aircraft that fly (:class:`Flyer`: a point-mass model, a law of
:data:`~pncag_fdm.guidance.registry.AVOIDANCE_LAWS` and a goal each) and aircraft on fixed paths (a
scenario's intruders). :func:`simulate_traffic` flies them together: at each guidance update every flyer's
law sees every other aircraft then in the sky, its state at that time (perfect information), and all the
commands are taken from the same instant before any aircraft moves on; then each model flies the update's
steps. A flyer leaves the sky when it reaches its goal (or its state stops being finite) and may enter it
later than the start (:attr:`Flyer.start_s`); while it is out of the sky the others see nothing in its slot.

Slots: flyer ``i`` sees the other flyers in their order, then the paths in theirs. A law's threat is a slot;
:class:`TrafficResult` records it as the aircraft's index in the sky (flyers first, then paths).

The one-ownship run is the special case: :func:`sky_of_scenario` makes the scenario's ownship the one flyer
and its intruders the paths, and :func:`simulate_scenario` returns the ownship's
:class:`~pncag_fdm.sim.result.SimulationResult`, the same one :func:`pncag_fdm.sim.loop.run` gives on the
point mass (``tests/sim/test_traffic.py``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from ..core.state import AircraftState, Vec3
from ..dynamics.point_mass import PointMass
from ..guidance.law import PNCAGParams
from ..guidance.mvp import MVPParams
from ..guidance.protocol import GuidanceLaw
from ..guidance.registry import AVOIDANCE_LAWS, law_for
from ..guidance.types import GuidanceCommand
from .loop import finish_result, settle_at
from .result import COMMAND_COLUMNS, SimulationResult, command_row

__all__ = [
    "Flyer", "Sky", "TrafficResult", "equipped_intruders", "simulate_scenario", "simulate_traffic", "sky_of_scenario",
]  # fmt: skip


#: what the point mass flies of a command: ``fly``, all of it, as the paper's model does (a command normal to a
#: reference velocity other than the aircraft's own, PNCAG's ``v_rel``, changes its speed: Eq. 37); ``drop``, the
#: part normal to the aircraft's own velocity, so that its speed is held (an airframe with a speed hold; MVP's
#: speed change is dropped too)
ALONG_TRACK = ("fly", "drop")


def speed_held(command: GuidanceCommand, velocity_mps: Vec3) -> GuidanceCommand:
    """``command``'s ENU acceleration without its component along ``velocity_mps``: the same vector's components
    normal to the aircraft's own velocity (:func:`~pncag_fdm.guidance.types.normal_accel_enu`'s frame), which the
    point mass flies at constant speed."""
    ax, ay, az = command.accel_enu()
    vx, vy, vz = velocity_mps
    vxy = math.hypot(vx, vy)
    vn = math.hypot(vxy, vz)
    if vxy <= 1e-12 * vn or vxy == 0.0:
        a_h, a_v = ax, ay
    else:
        cx, cy = vx / vxy, vy / vxy
        sg, cg = vz / vn, vxy / vn
        a_h = -ax * cy + ay * cx
        a_v = -ax * sg * cx - ay * sg * cy + az * cg
    return replace(command, a_h_mps2=a_h, a_v_mps2=a_v, reference_velocity_mps=tuple(velocity_mps), a_along_mps2=0.0)


@dataclass(frozen=True)
class Flyer:
    """An aircraft that flies its own law (SI, radians; ``psi_rad`` from east, counter-clockwise).

    ``avoidance`` is one of :data:`~pncag_fdm.guidance.registry.AVOIDANCE_LAWS`; ``start_s`` the time it enters
    the sky (at the first guidance update at or after it; 0: from the start)."""

    name: str
    position_m: Vec3
    speed_mps: float
    psi_rad: float
    goal_m: Vec3
    avoidance: str = "none"
    gamma_rad: float = 0.0
    start_s: float = 0.0

    def __post_init__(self) -> None:
        if self.avoidance not in AVOIDANCE_LAWS:
            raise ValueError(
                f"{self.name}: avoidance must be one of {', '.join(AVOIDANCE_LAWS)}, got {self.avoidance!r}"
            )
        if not (math.isfinite(self.speed_mps) and self.speed_mps > 0.0):
            raise ValueError(f"{self.name}: speed_mps must be a positive finite number, got {self.speed_mps!r}")
        if not (math.isfinite(self.start_s) and self.start_s >= 0.0):
            raise ValueError(f"{self.name}: start_s must be a non-negative finite number, got {self.start_s!r}")


@dataclass(frozen=True)
class Sky:
    """The aircraft of one traffic run and what they share: the laws' parameters (PNCAG's ``guidance``, MVP's
    ``mvp``), the integration step, the guidance rate, the longest flight time, the goal radius, the wind and what
    the point mass flies of a command (:data:`ALONG_TRACK`)."""

    flyers: tuple[Flyer, ...]
    guidance: PNCAGParams
    mvp: MVPParams = field(default_factory=MVPParams)
    paths: tuple = ()
    dt_s: float = 0.05
    rate_hz: float = 10.0
    duration_s: float = 600.0
    goal_radius_m: float = 500.0
    wind_mps: Vec3 = (0.0, 0.0, 0.0)
    along_track: str = "fly"

    def __post_init__(self) -> None:
        if not self.flyers:
            raise ValueError("a sky needs at least one flyer")
        if self.along_track not in ALONG_TRACK:
            raise ValueError(f"along_track must be one of {', '.join(ALONG_TRACK)}, got {self.along_track!r}")
        names = [a.name for a in self.flyers] + [p.name for p in self.paths]
        if len(set(names)) != len(names):
            raise ValueError("the aircraft of a sky need distinct names")
        for key in ("dt_s", "rate_hz", "duration_s", "goal_radius_m"):
            v = getattr(self, key)
            if not (math.isfinite(v) and v > 0.0):
                raise ValueError(f"{key} must be a positive finite number, got {v!r}")

    @property
    def names(self) -> list[str]:
        """The aircraft's names: flyers first, then paths (the sky's indices)."""
        return [a.name for a in self.flyers] + [p.name for p in self.paths]

    @property
    def steps_per_update(self) -> int:
        return max(1, round(1.0 / (self.rate_hz * self.dt_s)))


@dataclass
class TrafficResult:
    """The time histories of a traffic run.

    Attributes
    ----------
    sky:
        What was flown.
    t_s:
        Sample times (S,), s: the start and every step after it.
    states:
        (S, A, 6): each aircraft's ``x, y, z, vx, vy, vz`` (ENU, m and m/s) at each sample, flyers first and
        then paths; NaN where it is not in the sky.
    update_samples:
        (U,): the sample of each guidance update.
    commands:
        (U, F, len(COMMAND_COLUMNS)): each flyer's command at each update
        (:data:`~pncag_fdm.sim.result.COMMAND_COLUMNS`; NaN where it is not in the sky), its ``threat`` the
        aircraft's index in the sky (-1: none).
    end_reasons:
        Each flyer's: ``goal``, ``duration``, ``non-finite``, or ``not-entered`` (its ``start_s`` after the run).
    """

    sky: Sky
    t_s: np.ndarray
    states: np.ndarray
    update_samples: np.ndarray
    commands: np.ndarray
    end_reasons: list[str]

    def present(self) -> np.ndarray:
        """(S, A): whether each aircraft is in the sky at each sample."""
        return np.isfinite(self.states[:, :, 0])


def sky_of_scenario(scenario, avoidance: str | None = None, intruder_avoidance: str | None = None) -> Sky:
    """The scenario as a sky: its ownship a flyer (flying ``avoidance``, default the scenario's); each intruder a
    path, or a flyer if its ``avoidance`` key names a law. With ``intruder_avoidance`` every intruder is a flyer
    flying that law. A flying intruder starts from its start state, bound for where its straight path would be at
    the scenario's end (a straight intruder only)."""
    return _sky_and_order(scenario, avoidance, intruder_avoidance)[0]


def _sky_and_order(scenario, avoidance, intruder_avoidance) -> tuple[Sky, list[int]]:
    """:func:`sky_of_scenario`'s sky, and the scenario's intruder in each of the ownship's slots."""
    from ..scenarios.intruders import Intruder

    own = scenario.ownship
    name = scenario.avoidance if avoidance is None else avoidance
    flyers = [Flyer("ownship", own.position_m, own.speed_mps, own.psi_rad, own.goal_m, name, own.gamma_rad)]
    paths, flying, still = [], [], []
    for k, intr in enumerate(scenario.intruders):
        law = getattr(intr, "avoidance", "none") if intruder_avoidance is None else intruder_avoidance
        if intruder_avoidance is None and law == "none":
            paths.append(intr)
            still.append(k)
            continue
        if not isinstance(intr, Intruder) or intr.turn_rate_rad_s != 0.0:
            raise ValueError(f"{scenario.path}: intruder {intr.name!r}: only a straight intruder can fly a law")
        goal = intr.state_at(scenario.duration_s).position_m
        flyers.append(Flyer(intr.name, intr.position_m, intr.speed_mps, intr.psi_rad, goal, law, intr.gamma_rad))
        flying.append(k)
    sky = Sky(tuple(flyers), scenario.guidance, scenario.mvp, tuple(paths), scenario.dt_s, scenario.rate_hz,
              scenario.duration_s, scenario.goal_radius_m, scenario.wind_mps)  # fmt: skip
    return sky, flying + still


def equipped_intruders(scenario) -> list[int]:
    """The intruders of ``scenario`` whose ``avoidance`` key names a law (they fly it: :func:`simulate_scenario`)."""
    return [k for k, intr in enumerate(scenario.intruders) if getattr(intr, "avoidance", "none") != "none"]


def _laws(sky: Sky) -> list[GuidanceLaw]:
    return [law_for(a.avoidance, sky.guidance, sky.mvp, a.goal_m) for a in sky.flyers]


def _fly(sky: Sky, laws: Sequence[GuidanceLaw]):
    """The traffic loop (see the module): per flyer its samples and its ``(command row, samples held)`` per
    update, the update of its entry and its end reason, and the times of the updates."""
    n_f = len(sky.flyers)
    if len(laws) != n_f:
        raise ValueError(f"{len(laws)} laws for {n_f} flyers")
    dt = float(sky.dt_s)
    per_update = sky.steps_per_update
    total = math.ceil(sky.duration_s / dt - 1e-9)
    models = [PointMass(dt, wind_enu_mps=sky.wind_mps) for _ in range(n_f)]
    memories: list = [None] * n_f
    states: list[AircraftState | None] = [None] * n_f
    rows: list[list] = [[] for _ in range(n_f)]
    cmds: list[list] = [[] for _ in range(n_f)]
    entered = [-1] * n_f  # the update of each flyer's entry
    ended: list[str | None] = [None] * n_f
    update_t: list[float] = []
    t = 0.0
    k = 0
    u = 0
    while k < total:
        for i, a in enumerate(sky.flyers):  # entries at this update
            if entered[i] < 0 and ended[i] is None and a.start_s <= t:
                models[i].reset(position_m=a.position_m, speed_mps=a.speed_mps, psi_rad=a.psi_rad,
                                gamma_rad=a.gamma_rad)  # fmt: skip
                models[i].time_s = t  # the sky's clock: the same sequential sums as every other model's
                states[i] = models[i].state()
                rows[i].append((t, *states[i].position_m, *states[i].velocity_mps))
                memories[i] = laws[i].initial_memory()
                entered[i] = u
        flying = [i for i in range(n_f) if entered[i] >= 0 and ended[i] is None]
        if not flying and all(entered[i] >= 0 or sky.flyers[i].start_s > sky.duration_s for i in range(n_f)):
            break  # every flyer has left, and none is still to enter
        paths = [p.state_at(t) for p in sky.paths]
        update_t.append(t)
        view = [states[j] if entered[j] >= 0 and ended[j] is None else None for j in range(n_f)]
        for i in flying:  # every command from the same instant
            seen = view[:i] + view[i + 1 :] + paths
            command, memories[i] = laws[i].step(states[i], seen, memories[i], t_s=t)
            crow = command_row(command, command.accel_enu())
            models[i].set_command(command if sky.along_track == "fly" else speed_held(command, states[i].velocity_mps))
            cmds[i].append([crow, u])
        n = min(per_update, total - k)
        for i in flying:
            block = models[i].advance(n)
            block, end = settle_at(sky.flyers[i].goal_m, sky.goal_radius_m, block, rows[i][-1], n * dt, "duration")
            rows[i].extend(block)
            cmds[i][-1].append(len(block))
            if end != "duration":
                ended[i] = end
            else:
                states[i] = models[i].state()
        for _ in range(n):
            t += dt
        k += n
        u += 1
    reasons = [ended[i] or ("duration" if entered[i] >= 0 else "not-entered") for i in range(n_f)]
    return rows, cmds, entered, reasons, update_t, per_update, k


def simulate_traffic(sky: Sky, laws: Sequence[GuidanceLaw] | None = None) -> TrafficResult:
    """Fly ``sky`` (see the module); ``laws`` the flyers' laws (default: each flyer's ``avoidance`` with the sky's
    parameters, e.g. :func:`pncag_fdm.studies.compiled.steps.compiled_law`'s compiled ones instead)."""
    rows, cmds, entered, reasons, update_t, per_update, steps = _fly(sky, _laws(sky) if laws is None else laws)
    n_f, n_p = len(sky.flyers), len(sky.paths)
    t = np.empty(steps + 1)
    acc = 0.0
    t[0] = acc
    for s in range(1, steps + 1):  # the clock's sequential sums
        acc += sky.dt_s
        t[s] = acc
    states = np.full((steps + 1, n_f + n_p, 6), np.nan)
    commands = np.full((len(update_t), n_f, len(COMMAND_COLUMNS)), np.nan)
    for i in range(n_f):
        if entered[i] < 0:
            continue
        s0 = entered[i] * per_update
        r = np.asarray(rows[i], dtype=float)
        states[s0 : s0 + len(r), i] = r[:, 1:]
        for crow, uu, _ in cmds[i]:
            commands[uu, i] = crow
            if crow[1] >= 0:  # the threat's slot as the aircraft's index in the sky (slot s of flyer i)
                commands[uu, i, 1] = crow[1] + (crow[1] >= i)
    for j, p in enumerate(sky.paths):
        pos, vel = p.track(t)
        states[:, n_f + j, :3], states[:, n_f + j, 3:] = pos, vel
    updates = np.arange(len(update_t)) * per_update
    return TrafficResult(sky, t, states, updates, commands, reasons)


def simulate_scenario(
    scenario, avoidance: str | None = None, law: GuidanceLaw | None = None, intruder_avoidance: str | None = None
) -> SimulationResult:
    """The scenario's ownship flown in the traffic loop: its result, as :func:`pncag_fdm.sim.loop.run` gives it on
    the point mass on perfect information (``law`` instead of the one ``avoidance`` names). Intruders that fly a
    law (their ``avoidance`` key, or ``intruder_avoidance`` for all: :func:`sky_of_scenario`) are in the result as
    the trajectories they flew (each a :class:`~pncag_fdm.scenarios.intruders.TrajectoryIntruder` through its
    samples, straight after it leaves the sky), so the figures and plots of a run read them as any intruder."""
    from dataclasses import replace

    from ..scenarios.intruders import TrajectoryIntruder

    sky, order = _sky_and_order(scenario, avoidance, intruder_avoidance)
    laws = _laws(sky)
    if law is not None:
        laws[0] = law
    rows, cmds, _, reasons, _, _, _ = _fly(sky, laws)
    model = PointMass(sky.dt_s, wind_enu_mps=sky.wind_mps)
    held = []
    for crow, _, count in cmds[0]:  # the threat as the scenario's intruder (the slots put flying intruders first)
        held.append(((crow[0], order[crow[1]], *crow[2:]) if crow[1] >= 0 else crow, count))
    flown = scenario
    if len(sky.flyers) > 1:
        intruders = list(scenario.intruders)
        for j, k in enumerate(order[: len(sky.flyers) - 1]):
            r = np.asarray(rows[j + 1], dtype=float)
            intruders[k] = TrajectoryIntruder(scenario.intruders[k].name, r[:, 0], r[:, 1:4], r[:, 4:7],
                                              cooperative=scenario.intruders[k].cooperative)  # fmt: skip
        flown = replace(scenario, intruders=tuple(intruders))
    result = finish_result(flown, model, "point-mass", laws[0].name, rows[0], held, reasons[0], None)
    result.info.update(information="truth", seed=0, spawn_key=[])  # perfect information draws nothing
    if len(sky.flyers) > 1:
        result.info["intruder_avoidance"] = [a.avoidance for a in sky.flyers[1:]]
    return result
