"""What the law knows of the intruders: the truth, or tracks from noisy sensors.

An information source is called by the simulation loop at every guidance update with
the time and the ownship's state, and returns one entry per *slot*: the estimated
state of an intruder, or ``None`` where there is no confirmed track. On tracks a slot
is a track identity, what a real system knows: each radar track (the tracker's track
number) and each ADS-B track (the aircraft's broadcast address) gets a slot of its own
when it first appears, in that order, and keeps it; a slot is never given to another
track. A track lost and started again is a new track, in a new slot, to the law. Which
intruder a track followed is the evaluation's business, not the law's
(:func:`pncag_fdm.sim.loop.associate_tracks`, recorded in the result).

:class:`TrackedSource` runs the sensors (:mod:`pncag_fdm.sensors`) on the true states
and the tracker (:mod:`pncag_fdm.tracking`) on their measurements. Its random draws
come from the generator it is given; the radar's field of regard is taken about the
ownship's velocity (heading and flight-path angle, no bank), the attitude the
point-mass model has.
"""

from __future__ import annotations

import functools
import math

from ..core.randomness import RunSeeds
from ..core.state import AircraftState
from ..guidance.types import ThreatEstimate, constant_velocity_covariance

SENSOR_CHOICES = ("truth", "radar", "adsb", "radar+adsb")


class TrackedSource:
    """Sensors and tracker of one run, as an information source of the simulation loop.

    Parameters
    ----------
    scenario:
        The encounter (its intruders are the truth the sensors observe).
    sensors:
        :class:`~pncag_fdm.sensors.SensorSuiteConfig`, with a source other than ``truth``.
    tracker:
        :class:`~pncag_fdm.tracking.TrackerConfig`.
    seeds:
        The run's :class:`~pncag_fdm.core.randomness.RunSeeds`: the radar and the ADS-B receiver each
        draw from a stream of their own.
    """

    records_estimates = True
    #: Longest time the source extrapolates the last estimates before asking the tracker again, s.
    REFRESH_S = 1.0

    def __init__(self, scenario, sensors, tracker, seeds: RunSeeds):
        from ..sensors import IntruderTruth, build_sensors
        from ..tracking import Tracker

        self._truth_type = IntruderTruth
        self.intruders = scenario.intruders
        self.radar, self.adsb = build_sensors(sensors, seeds.generator("radar"), seeds.generator("adsb"))
        self.tracker = Tracker(tracker, dimension=3 if scenario.guidance.law == "3d" else 2)
        self._slot_of: dict[tuple, int] = {}
        self._next_slot = 0
        self._base_t = -math.inf
        self._base: list[tuple[int, tuple, tuple, tuple, int, float]] = []

    def _slots(self, estimates) -> list[int]:
        """Slot of each estimate: its track identity's, a new slot for an identity never seen before.

        The identity is ``("adsb", address)`` for an ADS-B track (the address is broadcast) and
        ``("radar", track number)`` for a radar track; the detections' scoring labels are not used.
        """
        out = []
        for e in estimates:
            key = ("adsb", e.truth_id) if e.source == "adsb" else ("radar", e.track_id)
            slot = self._slot_of.get(key)
            if slot is None:
                slot = self._slot_of[key] = self._next_slot
                self._next_slot += 1
            out.append(slot)
        return out

    def __call__(self, t_s: float, own: AircraftState) -> list[ThreatEstimate | None]:
        """The tracks predicted to ``t_s``, by slot, each with its covariance (:class:`ThreatEstimate`).

        The tracker processes the measurements and is asked for its estimates after every
        measurement, and at least every :attr:`REFRESH_S` (then with no measurement: its deletion
        rules still apply, so a silent intruder's track is dropped); in between, each track's
        mean is carried to ``t_s`` by its constant-velocity motion, ``p + v (t - t_k)``, which is
        the filter's own prediction of the mean, and its covariance by the same motion, ``F P F'``
        (the process noise of less than :attr:`REFRESH_S` left out). The covariance is that of the
        relative state too: the ownship's state is known exactly here.
        """
        measurements = []
        if self.radar is not None and self.radar.due(t_s) or self.adsb is not None:
            truths = [
                self._truth_type(i, intr.state_at(t_s), intr.cooperative) for i, intr in enumerate(self.intruders)
            ]
            if self.radar is not None:
                scan = self.radar.scan(t_s, own, truths)
                if scan is not None:
                    measurements.append(scan)
            if self.adsb is not None:
                measurements.extend(self.adsb.receive(t_s, truths))
        refresh = bool(measurements) or t_s - self._base_t >= self.REFRESH_S - 1e-9
        if refresh:
            # also without measurements: the tracker applies its deletion rules at t_s
            self.tracker.process(t_s, own, measurements)
            self._base_t = t_s
            ests = self.tracker.estimates(t_s)
            self._base = [
                (slot, tuple(map(float, e.position_m)), tuple(map(float, e.velocity_mps)), _covariance6(e),
                 e.updates, t_s - e.started_s if math.isfinite(e.started_s) else 0.0)
                for slot, e in zip(self._slots(ests), ests, strict=True)
            ]  # fmt: skip
        dt = t_s - self._base_t
        seen: list[ThreatEstimate | None] = [None] * self._next_slot
        for slot, p, v, c, updates, age in self._base:
            if slot >= len(seen):
                seen.extend([None] * (slot + 1 - len(seen)))
            seen[slot] = ThreatEstimate(
                (p[0] + v[0] * dt, p[1] + v[1] * dt, p[2] + v[2] * dt),
                v,
                constant_velocity_covariance(c, dt) if dt > 0.0 else c,
                updates,
                age + dt,
            )
        return seen


def _covariance6(e) -> tuple[tuple[float, ...], ...]:
    """A track's covariance as the 6x6 of ``[x, y, z, vx, vy, vz]`` (a 2D track's vertical rows zero)."""
    c = e.covariance
    if e.dimension == 3:
        return tuple(tuple(float(x) for x in row) for row in c)
    index = (0, 1, None, 2, 3, None)
    return tuple(tuple(0.0 if i is None or j is None else float(c[i][j]) for j in index) for i in index)


def information_source(scenario, sensor: str | None = None, seed: int | RunSeeds = 0):
    """The information source of a run: ``None`` for perfect information, else a :class:`TrackedSource`.

    ``sensor`` overrides the scenario's ``sensors.source``; a scenario without a ``[sensors]``
    table flies on perfect information unless ``sensor`` asks otherwise.
    """
    seeds = seed if isinstance(seed, RunSeeds) else RunSeeds(seed)
    suite = sensor_suite(scenario, sensor)
    return None if suite is None else TrackedSource(scenario, suite, scenario.tracker, seeds)


@functools.cache
def _default_suite(source: str):
    """The default sensors with ``source`` (one of :data:`SENSOR_CHOICES`): a frozen value, built once per
    source rather than parsed again for every flight (a campaign flies thousands)."""
    from ..sensors import sensor_suite_from_mapping

    return sensor_suite_from_mapping({"source": source}, where="the default sensors")


def sensor_suite(scenario, sensor: str | None = None):
    """The sensors a run flies: the scenario's ``[sensors]`` (its defaults without one) with ``sensor``
    overriding its source; ``None`` for perfect information."""
    if sensor is not None and sensor not in SENSOR_CHOICES:
        raise ValueError(f"sensor must be one of {SENSOR_CHOICES}, got {sensor!r}")
    suite = scenario.sensors
    if suite is None:
        if sensor in (None, "truth"):
            return None
        suite = _default_suite(sensor)
    elif sensor is not None:
        from dataclasses import replace

        suite = replace(suite, source=sensor)
    return None if suite.source == "truth" else suite


def track_errors_at(result, i: int, k: int) -> tuple[float | None, float | None]:
    """Position and velocity error of the estimate of intruder ``i`` at sample ``k`` (None: no track)."""
    c = result.columns
    if f"int{i}_est_x_m" not in c:
        return None, None
    ep = [c[f"int{i}_est_{a}_m"][k] - c[f"int{i}_{a}_m"][k] for a in "xyz"]
    ev = [c[f"int{i}_est_v{a}_mps"][k] - c[f"int{i}_v{a}_mps"][k] for a in "xyz"]
    if not all(math.isfinite(v) for v in ep + ev):
        return None, None
    if result.scenario.guidance.law == "2d":
        ep[2] = ev[2] = 0.0
    return math.sqrt(sum(e * e for e in ep)), math.sqrt(sum(e * e for e in ev))
