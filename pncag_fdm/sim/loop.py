"""One simulation loop for every ownship model.

Data flow: scenario -> (intruder information -> guidance law -> ownship model) -> result.
The loop never prints, plots or writes files: it returns a :class:`SimulationResult`,
which the metrics, the CLI and the exporters consume. Its three parts meet at the
protocols :class:`~pncag_fdm.guidance.protocol.GuidanceLaw`,
:class:`~pncag_fdm.sim.seams.IntruderSource` and :class:`~pncag_fdm.sim.seams.OwnshipModel`;
:func:`run` builds them from a scenario and the names of a model and a law.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..core.errors import EnvelopeExit
from ..core.randomness import RunSeeds
from ..core.state import AircraftState
from ..guidance.protocol import GuidanceLaw
from ..scenarios.loader import Scenario
from .result import COMMAND_COLUMNS, END_REASONS, OWN_COLUMNS, SimulationResult, build_result, command_row
from .seams import IntruderSource, OwnshipModel, TruthSource

__all__ = [
    "COMMAND_COLUMNS",
    "END_REASONS",
    "OWN_COLUMNS",
    "IntruderSource",
    "SimulationResult",
    "associate_tracks",
    "run",
    "simulate",
    "truth_source",
]


def truth_source(scenario: Scenario) -> TruthSource:
    """Perfect information: the intruders' true states."""
    return TruthSource(scenario.intruders)


def associate_tracks(
    seen: Sequence[AircraftState | None], truths: Sequence[AircraftState], horizontal: bool = False
) -> tuple[list[int], list[int]]:
    """Evaluation-side association of the law's entries (tracks) with the true intruders.

    The law sees only track identities (its entries' slots); scoring a run needs to know
    which intruder a track followed. The rule: each entry is associated with the true
    intruder nearest to its estimated position at that time (horizontal distance when
    ``horizontal``, the 2D law's view), and the entry recorded for intruder ``i`` is the
    nearest of the entries associated with it. Returns ``(slot_of_intruder, owner_of_slot)``:
    the entry recorded for each intruder (-1: none) and the intruder of each entry (-1:
    empty slot, or no intruder at all).
    """
    owner = [-1] * len(seen)
    best = [(-1, math.inf)] * len(truths)
    for k, e in enumerate(seen):
        if e is None or not truths:
            continue
        p = e.position_m
        d2 = []
        for q in truths:
            dx, dy, dz = p[0] - q.position_m[0], p[1] - q.position_m[1], p[2] - q.position_m[2]
            d2.append(dx * dx + dy * dy + (0.0 if horizontal else dz * dz))
        i = min(range(len(truths)), key=d2.__getitem__)
        owner[k] = i
        if d2[i] < best[i][1]:
            best[i] = (k, d2[i])
    return [k for k, _ in best], owner


def simulate(
    scenario: Scenario,
    model: OwnshipModel,
    *,
    law: GuidanceLaw,
    model_name: str,
    intruder_source: IntruderSource | None = None,
) -> SimulationResult:
    """Fly ``scenario`` with the ownship ``model`` and the guidance ``law``; see the module docstring.

    ``intruder_source`` is what the law knows of the intruders (default: the truth).
    """
    source, own, per_update, total, rows = start_flight(scenario, model, intruder_source)
    dt = model.dt_s
    cmds: list[tuple] = []
    record = source.records_estimates
    records = EstimateRecord(scenario)
    memory = law.initial_memory()
    end_reason = "duration"
    k = 0
    while k < total:
        t = rows[-1][0]
        seen = source(t, own)
        command, memory = law.step(own, seen, memory, t_s=t)
        if record:
            records.add(t, seen, command.threat)
        crow = command_row(command, command.accel_enu())
        model.set_command(command)
        n = min(per_update, total - k)
        block, end_reason = fly_block(scenario, model, rows[-1], n, dt)
        rows.extend(block)
        cmds.append((crow, len(block)))
        k += n
        if end_reason != "duration":
            break
        own = model.state()
    return finish_result(scenario, model, model_name, law.name, rows, cmds, end_reason, records if record else None)


def start_flight(scenario: Scenario, model: OwnshipModel, intruder_source: IntruderSource | None):
    """A flight's start: its information source (the truth by default), the ownship's state after ``model``'s
    reset at the scenario's start, the model's steps per guidance update, the steps of the whole flight and
    the samples so far (the first)."""
    source = intruder_source if intruder_source is not None else truth_source(scenario)
    own0 = scenario.ownship
    own = model.reset(
        position_m=own0.position_m, speed_mps=own0.speed_mps, psi_rad=own0.psi_rad, gamma_rad=own0.gamma_rad
    )
    per_update = max(1, round(1.0 / (scenario.rate_hz * model.dt_s)))
    total = math.ceil(scenario.duration_s / model.dt_s - 1e-9)
    return source, own, per_update, total, [(0.0, *own.position_m, *own.velocity_mps)]


def fly_block(scenario: Scenario, model: OwnshipModel, r0: tuple, n: int, dt: float) -> tuple[list, str]:
    """``n`` steps of ``model`` after the sample ``r0``: the samples flown (to an envelope exit, a non-finite
    sample or the goal; :func:`settle_block`) and the flight's end reason then (``duration``: it goes on)."""
    end_reason = "duration"
    try:
        block = model.advance(n)
    except EnvelopeExit as exc:
        block = list(exc.rows)
        end_reason = exc.reason
    return settle_block(scenario, block, r0, n * dt, end_reason)


def settle_block(scenario: Scenario, block: list, r0: tuple, span_s: float, end_reason: str) -> tuple[list, str]:
    """A block of samples flown ``span_s`` after the sample ``r0``, cut at a non-finite sample or where the goal
    is reached, with the flight's end reason then."""
    return settle_at(scenario.ownship.goal_m, scenario.goal_radius_m, block, r0, span_s, end_reason)


def settle_at(
    goal_m: tuple, goal_radius_m: float, block: list, r0: tuple, span_s: float, end_reason: str
) -> tuple[list, str]:
    """:func:`settle_block` for an aircraft bound for ``goal_m`` (reached within ``goal_radius_m``)."""
    if block and not all(map(math.isfinite, block[-1])):  # a NaN or an infinity stays to the block's end
        block = block[: next(j for j, r in enumerate(block) if not all(map(math.isfinite, r)))]
        end_reason = "non-finite"
    gx, gy, gz = goal_m
    goal_r2 = goal_radius_m**2
    # the goal can only be reached in this block if it is within the distance flown
    reach = goal_radius_m + span_s * (abs(r0[4]) + abs(r0[5]) + abs(r0[6])) * 2.0
    dx, dy, dz = r0[1] - gx, r0[2] - gy, r0[3] - gz
    for j, r in enumerate(block if dx * dx + dy * dy + dz * dz <= reach * reach else ()):
        dx, dy, dz = r[1] - gx, r[2] - gy, r[3] - gz
        if dx * dx + dy * dy + dz * dz <= goal_r2:
            return block[: j + 1], "goal"
    return block, end_reason


class EstimateRecord:
    """What a flight on tracks records at each guidance update beside the truth: each intruder's associated
    entry (:func:`associate_tracks`) and its estimate, and the intruder of the law's threat."""

    def __init__(self, scenario: Scenario) -> None:
        self.scenario = scenario
        self.n_int = len(scenario.intruders)
        self.horizontal = scenario.guidance.law == "2d"
        self.rows: list[tuple] = []
        self.times: list[float] = []
        self.threat_owner: list[int] = []
        self._slot_owner: dict[int, int] = {}

    def add(self, t: float, seen: Sequence[AircraftState | None], threat: int | None) -> None:
        """The update at ``t``: the entries ``seen`` and the slot of the law's threat (``None``: none)."""
        truths = [intr.state_at(t) for intr in self.scenario.intruders]
        slots, owner = associate_tracks(seen, truths, self.horizontal)
        est = []
        for i in range(self.n_int):
            e = None if slots[i] < 0 else seen[slots[i]]
            est.extend(_NAN6 if e is None else (*e.position_m, *e.velocity_mps))
        self.rows.append(tuple(est) + tuple(slots))
        # a track keeps its intruder: the threat's owner also while the law coasts it (no entry now)
        self._slot_owner.update((slot, i) for slot, i in enumerate(owner) if i >= 0)
        self.threat_owner.append(-1 if threat is None else self._slot_owner.get(threat, -1))
        self.times.append(t)


_NAN6 = (math.nan,) * 6


def finish_result(
    scenario: Scenario,
    model: OwnshipModel,
    model_name: str,
    law_name: str,
    rows: list[tuple],
    cmds: list[tuple],
    end_reason: str,
    records: EstimateRecord | None,
) -> SimulationResult:
    """The result of a flight from its samples ``rows`` and its commands ``cmds`` (``(row, samples held)`` per
    guidance update), with the estimates ``records`` of a flight on tracks (``None``: none)."""
    # one command (and one view of the intruders) per guidance update, held over its steps;
    # the initial sample carries the first
    counts = np.array([c for _, c in cmds], dtype=int)
    if len(counts):
        counts[0] += 1
    per_update = np.asarray([c for c, _ in cmds], dtype=float).reshape(len(cmds), len(COMMAND_COLUMNS))
    result = build_result(
        scenario, model_name, rows, np.repeat(per_update, counts, axis=0), end_reason, model.telemetry_columns()
    )
    result.info["avoidance"] = law_name
    if records is not None and records.rows:
        n_int = records.n_int
        # the estimate the law saw at each update, carried to every sample of its hold by its own
        # velocity (the constant-velocity prediction), so that it compares with the truth at that time
        per_update = np.asarray(records.rows, dtype=float)
        slot_cols = np.repeat(per_update[:, 6 * n_int :], counts, axis=0)
        for i in range(n_int):
            result.columns[f"int{i}_track"] = slot_cols[:, i]
        result.columns["threat_intruder"] = np.repeat(np.asarray(records.threat_owner, dtype=float), counts)
        est = np.repeat(per_update[:, : 6 * n_int], counts, axis=0).reshape(-1, n_int, 6)
        age = result.columns["t_s"] - np.repeat(np.asarray(records.times, dtype=float), counts)
        est[:, :, :3] += est[:, :, 3:] * age[:, None, None]
        est = est.reshape(-1, 6 * n_int)
        names = [f"int{i}_est_{q}" for i in range(n_int) for q in ("x_m", "y_m", "z_m", "vx_mps", "vy_mps", "vz_mps")]
        for j, name in enumerate(names):
            result.columns[name] = est[:, j]
    return result


def run(
    scenario: Scenario,
    *,
    model: str = "point-mass",
    airframe: str | None = None,
    aircraft=None,
    sensor: str | None = None,
    seed: int = 0,
    spawn_key: tuple[int, ...] = (),
    avoidance: str | None = None,
    law: GuidanceLaw | None = None,
    telemetry: bool = True,
    flight=None,
    **options,
) -> SimulationResult:
    """Fly ``scenario`` on the named model with the named avoidance law.

    Parameters
    ----------
    scenario:
        The encounter.
    model:
        ``"point-mass"`` (fixed step, law sampled at ``rate_hz``), ``"point-mass-continuous"``
        (the continuous law, ``solve_ivp``) or ``"jsbsim"``.
    airframe:
        JSBSim: the airframe profile, overriding the scenario's ``ownship.airframe``.
    aircraft:
        JSBSim: a :class:`~pncag_fdm.fdm.aircraft.JSBSimAircraft` to reuse (one FDM per worker);
        it must have been built for the same airframe and the scenario's origin.
    sensor:
        Information source: ``truth``, ``radar``, ``adsb`` or ``radar+adsb``; ``None`` takes the
        scenario's ``[sensors]`` table, or perfect information without one
        (:func:`pncag_fdm.sim.sources.information_source`).
    seed, spawn_key:
        The run's :class:`~pncag_fdm.core.randomness.RunSeeds`: one stream each for the radar, the
        ADS-B receiver and JSBSim's turbulence (unless the scenario fixes
        ``environment.turbulence_seed``). Both are recorded in ``info``.
    avoidance:
        The avoidance law (:data:`pncag_fdm.guidance.registry.AVOIDANCE_LAWS`), overriding the scenario's
        ``guidance.avoidance``.
    law:
        The law object to fly instead of the one ``avoidance`` names (e.g. the same law with its update
        compiled, :func:`pncag_fdm.studies.compiled.steps.compiled_law`); not with ``avoidance``.
    telemetry:
        JSBSim: record the airframe's telemetry (attitude, air data, surfaces, the loops' commands and
        saturation flags) beside the state; without, the result holds the state and the commands, which is
        all its summary reads (:class:`~pncag_fdm.fdm.ownship.JSBSimOwnship`).
    flight:
        The loop that flies it, called as :func:`simulate` is (default :func:`simulate`; e.g. the JSBSim
        loop with the law's update compiled, :func:`pncag_fdm.studies.compiled.jsbsim_loop.simulate_jsbsim`).
    options:
        Passed to :func:`simulate` (``intruder_source``, which overrides ``sensor``).
    """
    from ..guidance.registry import build_law

    flying = [i.name for i in scenario.intruders if getattr(i, "avoidance", "none") != "none"]
    if flying:  # an intruder that flies a law is an aircraft of a traffic run, not a path
        raise ValueError(f"{scenario.path}: intruder {flying[0]!r} flies a law (its avoidance key): fly the scenario "
                         "with pncag_fdm.sim.traffic.simulate_scenario (pncag run does)")  # fmt: skip
    if law is None:
        law = build_law(scenario, avoidance)
    elif avoidance is not None:
        raise ValueError("give either avoidance or law, not both")
    seeds = RunSeeds(seed, tuple(spawn_key))
    if "intruder_source" not in options:
        from .sources import information_source

        options["intruder_source"] = information_source(scenario, sensor, seeds)
    info = {
        "information": (sensor or (scenario.sensors.source if scenario.sensors else "truth")),
        "seed": int(seed),
        "spawn_key": [int(k) for k in spawn_key],
    }
    if model == "point-mass":
        from ..dynamics.point_mass import PointMass

        pm = PointMass(scenario.dt_s, wind_enu_mps=scenario.wind_mps)
        result = (flight or simulate)(scenario, pm, law=law, model_name=model, **options)
        result.info.update(info)
        return result
    if model == "point-mass-continuous":
        from .continuous import simulate_continuous

        if options.pop("intruder_source") is not None:
            raise ValueError("the continuous law flies on perfect information only")
        result = simulate_continuous(scenario, law, **options)
        result.info.update(info)
        return result
    if model == "jsbsim":
        from ..core.errors import ProfileError, TrimError
        from ..core.geodesy import LocalFrame
        from ..fdm.ownship import JSBSimOwnship
        from ..fdm.profile import load_profile

        name = airframe or scenario.ownship.airframe
        try:
            profile = load_profile(name) if aircraft is None else aircraft.profile
        except ProfileError as exc:
            if airframe is None:  # the scenario's key named it
                raise ProfileError(f"{scenario.path}: key 'ownship.airframe': {exc}") from None
            raise
        frame = LocalFrame(scenario.origin_lat_deg, scenario.origin_lon_deg) if aircraft is None else aircraft.frame
        own = JSBSimOwnship(
            profile,
            frame=frame,
            dt_s=1.0 / scenario.jsbsim_rate_hz,
            along_track=scenario.along_track,
            wind_enu_mps=scenario.wind_mps,
            turbulence_severity=scenario.turbulence_severity,
            turbulence_seed=(
                seeds.integer_seed("turbulence") if scenario.turbulence_seed is None else scenario.turbulence_seed
            ),
            aircraft=aircraft,
            telemetry=telemetry,
        )
        try:
            result = (flight or simulate)(scenario, own, law=law, model_name=model, **options)
        except TrimError as exc:  # the start state the scenario asks for cannot be trimmed
            raise TrimError(
                f"{scenario.path}: keys 'ownship.speed_mps', 'ownship.position_m' (altitude), "
                f"'ownship.flight_path_deg': {exc}"
            ) from None
        result.info.update(info, airframe=profile.name)
        return result
    raise ValueError(f"unknown model {model!r}")
