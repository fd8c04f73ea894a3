"""The law on tracks: sensors and tracker in the closed loop, on both models."""

import dataclasses

import numpy as np
import pytest

from pncag_fdm.core.state import AircraftState
from pncag_fdm.evaluation.metrics import summarize
from pncag_fdm.guidance.types import Mode
from pncag_fdm.scenarios.loader import load_scenario
from pncag_fdm.sim.loop import run


def test_seeded_runs_repeat_and_differ():
    sc = load_scenario("paper-2d-case2")
    a = summarize(run(sc, model="point-mass", sensor="radar", seed=5))
    b = summarize(run(sc, model="point-mass", sensor="radar", seed=5))
    c = summarize(run(sc, model="point-mass", sensor="radar", seed=6))
    assert a == b
    assert a["min_range_m"] != c["min_range_m"]
    assert a["information"] == "radar" and a["seed"] == 5


@pytest.mark.parametrize("seed", [-1, 1.5, True, "3"])
def test_bad_seed_is_refused(seed):
    from pncag_fdm.sim.sources import information_source

    with pytest.raises(ValueError, match="seed must be a non-negative integer"):
        information_source(load_scenario("paper-2d-case2"), "radar", seed)


def _source(sensors, tracker=None, law="3d"):
    from types import SimpleNamespace

    from pncag_fdm.core.randomness import RunSeeds
    from pncag_fdm.scenarios.loader import Intruder
    from pncag_fdm.sim.sources import TrackedSource
    from pncag_fdm.tracking import TrackerConfig

    intr = Intruder("i0", (5000.0, 0.0, 1000.0), 50.0, np.pi, 0.0)
    scenario = SimpleNamespace(intruders=[intr], guidance=SimpleNamespace(law=law), path="test")
    return TrackedSource(scenario, sensors, tracker or TrackerConfig(), RunSeeds(0))


def test_a_restarted_track_is_a_new_slot_to_the_law():
    """Radar blind for 20 s: the track is deleted (15 s); the new one gets a new slot, the old stays empty.

    The slots are track identities: nothing of the simulator's truth (the detections' scoring labels)
    reaches the law, so a track started again is a new track to it.
    """
    from pncag_fdm.sensors import RadarConfig, SensorSuiteConfig

    src = _source(SensorSuiteConfig(source="radar", radar=RadarConfig(biases=False)))
    on = src.radar.config
    own = AircraftState((0.0, 0.0, 1000.0), (1e-3, 0.0, 0.0))
    ids = {}
    for k in range(60):
        t = float(k)
        src.radar.config = dataclasses.replace(on, detection_probability=0.0) if 10 <= t < 30 else on
        seen = src(t, own)
        ids[k] = [e.track_id for e in src.tracker.estimates(t)]
        if k == 9:
            assert len(seen) == 1 and seen[0] is not None
        if k == 29:
            assert all(e is None for e in seen) and ids[k] == []
        if k in (40, 59):
            assert len(seen) == 2 and seen[0] is None and seen[1] is not None
    assert ids[9] != ids[40]  # a new track, in a new slot


def test_a_silent_intruders_track_is_deleted():
    """ADS-B only, the transponder falls silent at t = 5 s: the track goes after delete_after_s."""
    from pncag_fdm.sensors import SensorSuiteConfig
    from pncag_fdm.tracking import TrackerConfig

    src = _source(SensorSuiteConfig(source="adsb"), TrackerConfig(delete_after_s=15.0))
    own = AircraftState((0.0, 0.0, 1000.0), (50.0, 0.0, 0.0))
    seen_at = {}
    for k in range(40):
        t = float(k)
        if k == 5:
            src.adsb.config = dataclasses.replace(src.adsb.config, dropout_probability=1.0)
        seen_at[k] = src(t, own)[0]
    assert seen_at[15] is not None  # coasting within delete_after_s of the last report
    assert all(seen_at[k] is None for k in range(22, 40))


def test_the_law_sees_tracks_not_the_truth():
    """The recorded estimates differ from the truth by the sensor noise, and an intruder the sensors
    cannot see (no ADS-B, ADS-B the only sensor) is never avoided."""
    sc = load_scenario("paper-2d-case2")
    r = run(sc, model="point-mass", sensor="adsb", seed=1)
    c = r.columns
    have = np.isfinite(c["int0_est_x_m"])
    err = np.hypot(c["int0_est_x_m"] - c["int0_x_m"], c["int0_est_y_m"] - c["int0_y_m"])[have]
    # NACp 8: 37.8 m per axis (REFERENCE.md s.4); a filtered track is better, but not exact
    assert have.any() and 0.5 < np.median(err) < 100.0
    silent = dataclasses.replace(sc, intruders=(dataclasses.replace(sc.intruders[0], cooperative=False),))
    s = run(silent, model="point-mass", sensor="adsb", seed=1)
    assert not np.any(s.columns["mode"] == Mode.AVOIDANCE)
    assert summarize(s)["min_normalized_separation"] < 0.1


@pytest.mark.parametrize("case", ["paper-2d-case1", "paper-2d-case2", "paper-2d-case3"])
def test_2d_paper_cases_with_radar_on_the_point_mass_model(case):
    """Radar + EKF over 5 seeds: no NMAC, median separation >= 0.95 (the issue's floor)."""
    sc = load_scenario(case)
    sums = [summarize(run(sc, model="point-mass", sensor="radar", seed=k)) for k in range(5)]
    assert not any(s["nmac"] for s in sums)
    assert np.median([s["min_normalized_separation"] for s in sums]) >= 0.95
    assert all(s["intruders"][0]["track_position_error_at_cpa_m"] is not None for s in sums)


def test_turning_intruder_tracked_and_avoided():
    """A 3 deg/s turn: the constant-velocity EKF lags it, the error is reported, the law avoids."""
    sc = load_scenario("turning-intruder-2d")
    for k in range(3):
        s = summarize(run(sc, model="point-mass", seed=k))
        assert s["information"] == "radar" and s["reached_goal"]
        assert s["min_normalized_separation"] >= 0.9 and not s["nmac"]
        assert s["intruders"][0]["track_position_error_at_cpa_m"] > 0.0


def test_3d_case_with_adsb_on_the_point_mass_model():
    sc = load_scenario("paper-3d-case2-fig18")
    for k in range(2):
        s = summarize(run(sc, model="point-mass", sensor="adsb", seed=k))
        assert s["reached_goal"] and s["min_normalized_separation"] >= 0.95


@pytest.mark.slow
def test_jsbsim_on_radar_tracks():
    s = summarize(run(load_scenario("paper-2d-case2"), model="jsbsim", sensor="radar", seed=0))
    assert s["reached_goal"] and s["min_normalized_separation"] >= 0.9 and not s["nmac"]
    assert s["intruders"][0]["track_position_error_at_cpa_m"] is not None


@pytest.mark.parametrize("model", ["point-mass", "jsbsim"])
def test_recorded_estimates_are_carried_to_each_sample(model):
    """A source that reports the exact truth at each guidance update: the recorded estimate, carried
    by its velocity to every sample of the hold, equals the truth at every sample (the intruder flies
    straight), so its error at closest approach is zero to rounding, not the distance flown since
    the update (1.5 m on the point-mass model before, about 5 m on JSBSim)."""
    from pncag_fdm.sim.loop import truth_source

    sc = load_scenario("paper-2d-case1")

    class Perfect:
        records_estimates = True

        def __init__(self):
            self.f = truth_source(sc)

        def __call__(self, t, own):
            return self.f(t, own)

    r = run(sc, model=model, intruder_source=Perfect())
    c = r.columns
    err = np.hypot(c["int0_est_x_m"] - c["int0_x_m"], c["int0_est_y_m"] - c["int0_y_m"])
    assert err.max() < 1e-6
    assert summarize(r)["intruders"][0]["track_position_error_at_cpa_m"] < 1e-6


def test_continuous_law_refuses_wind():
    from pncag_fdm.core.errors import ScenarioError

    sc = dataclasses.replace(load_scenario("paper-2d-case1"), wind_mps=(0.0, -30.0, 0.0))
    with pytest.raises(ScenarioError, match="environment.wind_mps"):
        run(sc, model="point-mass-continuous")


def test_continuous_law_refuses_sensors():
    with pytest.raises(ValueError, match="perfect information"):
        run(load_scenario("paper-2d-case1"), model="point-mass-continuous", sensor="radar")


def test_tracks_are_predicted_to_the_guidance_time():
    """Between tracker updates the source carries each track's mean to the guidance time: the same
    mean as the tracker's own prediction (constant-velocity model) to rounding. Its covariance is carried
    by the same motion without the process noise: the tracker's own prediction less ``Q(dt)`` (the CV
    model's discretisation composes exactly, ``F(b) Q(a) F(b)' + Q(b) = Q(a + b)``; ``q`` is the track's
    effective one, the IMM's mixture ``sum mu_j q_j``), and the law is told the track's updates."""
    from pncag_fdm.guidance.types import ThreatEstimate
    from pncag_fdm.sim.sources import information_source
    from pncag_fdm.tracking.models import cv_process_noise

    sc = load_scenario("paper-2d-case2")
    src = information_source(sc, "radar", seed=2)
    own0 = sc.ownship.initial_state()
    checked = 0
    for k in range(0, 400):
        t = 0.05 * k
        own = AircraftState(
            tuple(p + v * t for p, v in zip(own0.position_m, own0.velocity_mps, strict=True)), own0.velocity_mps
        )
        seen = src(t, own)
        if seen and seen[0] is not None and t - src._base_t > 0.2:
            est = next(e for e in src.tracker.estimates(t) if src._slot_of.get(("radar", e.track_id)) == 0)
            assert np.allclose(seen[0].position_m, est.position_m, rtol=0, atol=1e-6)
            assert np.allclose(seen[0].velocity_mps, est.velocity_mps, rtol=0, atol=1e-9)
            assert isinstance(seen[0], ThreatEstimate) and seen[0].updates == est.updates >= 2
            q_eff = next(tr for tr in src.tracker._radar if tr.track_id == est.track_id).filt.q_effective
            q = cv_process_noise(2, t - src._base_t, q_eff)
            mine = np.array(seen[0].covariance)
            assert np.allclose(mine[np.ix_([0, 1, 3, 4], [0, 1, 3, 4])] + q, est.covariance, rtol=1e-9, atol=1e-9)
            assert not mine[2].any() and not mine[:, 5].any()  # a 2D track: no vertical error
            checked += 1
    assert checked > 50


class _BlindedRadar:
    """The run's tracked source with the radar blind (detection probability 0) over ``[t0, t1)``."""

    records_estimates = True

    def __init__(self, source, t0, t1):
        self.source, self.t0, self.t1 = source, t0, t1
        self.on = source.radar.config

    def __call__(self, t, own):
        blind = self.t0 <= t < self.t1
        self.source.radar.config = dataclasses.replace(self.on, detection_probability=0.0) if blind else self.on
        return self.source(t, own)


def test_a_lost_and_restarted_track_is_a_new_threat_and_the_summary_names_both_tracks():
    """two-intruders-2d on radar (seed 1), blind from 6 s to 24 s while the head-on intruder is the threat.

    Its track is deleted after 15 s without detections (21 s), the law coasts it 5 s and releases it; the
    track restarted after the blind period is a new slot, which the law takes as a new threat. The
    evaluation associates both tracks with the one intruder. The law flies the tracks as the paper's law
    does (``uncertainty.mode = "off"``): the aware law's larger region leaves the restarted track clear
    of conflict, and the subject here is the slots, not the region.
    """
    from pncag_fdm.dynamics.point_mass import PointMass
    from pncag_fdm.guidance.registry import build_law
    from pncag_fdm.guidance.uncertainty import UncertaintyParams
    from pncag_fdm.sim.loop import simulate
    from pncag_fdm.sim.sources import information_source

    sc = load_scenario("two-intruders-2d")
    src = _BlindedRadar(information_source(sc, "radar", seed=1), 6.0, 24.0)
    law = build_law(sc)
    law = dataclasses.replace(law, params=dataclasses.replace(law.params, uncertainty=UncertaintyParams(mode="off")))
    result = simulate(sc, PointMass(sc.dt_s), law=law, model_name="point-mass", intruder_source=src)
    s = summarize(result)
    head_on = s["intruders"][0]
    assert head_on["tracks"] == [0, 1]
    c = result.columns
    avoid = c["mode"] == Mode.AVOIDANCE
    slots = set(c["threat"][avoid & (c["threat_intruder"] == 0)].astype(int))
    assert slots == {0, 1}  # the law avoided it under both track numbers, one after the other
    first_new = c["t_s"][np.argmax(avoid & (c["threat"] == 1))]
    assert first_new > c["t_s"][avoid & (c["threat"] == 0)].max() > 21.0  # coasted after the deletion
    assert not s["nmac"] and head_on["min_normalized_separation"] >= 0.99


def _overtaking(cooperative: bool):
    from pncag_fdm.scenarios.loader import from_mapping

    return from_mapping(
        {
            "name": "overtaken-from-behind",
            "source": "test",
            "origin_lat_deg": 36.0,
            "origin_lon_deg": 127.0,
            "guidance": {"law": "2d", "safety_radius_m": 1000.0},
            "ownship": {"position_m": [0.0, 0.0, 5000.0], "speed_mps": 100.0, "heading_deg": 0.0,
                        "goal_m": [0.0, 60000.0, 5000.0]},
            "intruder": [{"position_m": [0.0, -4000.0, 5000.0], "speed_mps": 150.0, "heading_deg": 0.0,
                          "cooperative": cooperative}],
            "simulation": {"duration_s": 120.0},
        },
        where="<overtaking>",
    )  # fmt: skip


@pytest.mark.parametrize(("sensor", "cooperative", "seen"), [("radar", True, False), ("adsb", False, False),
                                                             ("adsb", True, True)])  # fmt: skip
def test_an_intruder_never_seen_leaves_a_trace_in_the_summary(sensor, cooperative, seen):
    """Overtaken from behind, outside the radar's field of regard (+-110 deg) until it has passed: no alert.

    On ADS-B a non-cooperative intruder is never seen either; a cooperative one is tracked, and the alerting
    time (time to closest approach at the first avoidance update) is reported.
    """
    s = summarize(run(_overtaking(cooperative), model="point-mass", sensor=sensor, seed=1))
    i = s["intruders"][0]
    if not seen:
        assert s["nmac"] and i["time_to_cpa_at_first_avoidance_s"] is None
        if sensor == "adsb":  # never seen at all
            assert i["first_track_time_s"] is None and i["time_to_cpa_at_first_track_s"] is None
            assert i["time_tracked_s"] == 0.0 and i["tracks"] == []
        else:  # the radar sees it only once it is ahead, after the closest approach
            assert i["first_track_time_s"] > i["t_cpa_s"] and i["time_to_cpa_at_first_track_s"] < 0.0
    else:
        assert not s["nmac"]
        assert i["first_track_time_s"] is not None and i["first_track_time_s"] < 5.0
        assert i["time_to_cpa_at_first_avoidance_s"] > 20.0
        assert len(i["tracks"]) == 1


def test_perfect_information_alerting_figures():
    s = summarize(run(load_scenario("paper-2d-case1"), model="point-mass"))
    i = s["intruders"][0]
    assert i["first_track_time_s"] == 0.0 and i["tracks"] is None
    assert i["time_to_cpa_at_first_avoidance_s"] == pytest.approx(i["t_cpa_s"], abs=1e-9)  # avoiding from t = 0


def test_each_component_draws_from_its_own_stream():
    """Switching ADS-B on leaves the radar's noise as it was; the run records its seed and spawn key."""
    sc = load_scenario("paper-2d-case2")
    radar = run(sc, model="point-mass", sensor="radar", seed=4)
    both = run(sc, model="point-mass", sensor="radar+adsb", seed=4)
    from pncag_fdm.sim.sources import information_source

    r1 = information_source(sc, "radar", 4).radar
    r2 = information_source(sc, "radar+adsb", 4).radar
    assert r1.bias == r2.bias  # the same per-run biases, drawn from the radar's stream
    assert radar.info["seed"] == 4 and radar.info["spawn_key"] == []
    assert both.info["information"] == "radar+adsb"
    other = run(sc, model="point-mass", sensor="radar", seed=4, spawn_key=(7,))
    assert other.info["spawn_key"] == [7]
    assert not np.array_equal(other.columns["int0_est_x_m"], radar.columns["int0_est_x_m"], equal_nan=True)


def test_run_seeds_streams_are_independent_and_checked():
    from pncag_fdm.core.randomness import COMPONENTS, RunSeeds

    s = RunSeeds(3, (2,))
    draws = {c: s.generator(c).random() for c in COMPONENTS}
    assert len(set(draws.values())) == len(COMPONENTS)
    assert s.generator("radar").random() == draws["radar"]  # a fresh generator repeats its stream
    assert RunSeeds(3, (2,)).integer_seed("turbulence") != RunSeeds(3, (3,)).integer_seed("turbulence")
    for bad in ({"seed": -1}, {"seed": 1.5}, {"seed": 0, "spawn_key": (-1,)}):
        with pytest.raises(ValueError):
            RunSeeds(**bad)
