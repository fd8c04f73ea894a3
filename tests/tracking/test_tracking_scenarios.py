"""Tracker scenarios: a pass behind the ownship, a blackout, crossing intruders, a turning intruder."""

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.stats import chi2

import pncag_fdm.tracking.tracker as tracker_mod
from pncag_fdm.core.state import AircraftState
from pncag_fdm.sensors import IntruderTruth, Radar, RadarConfig
from pncag_fdm.tracking import Tracker, TrackerConfig
from pncag_fdm.tracking.consistency import nees, run_turn

WIDE = replace(RadarConfig(), field_of_regard_azimuth_rad=math.pi)  # a 360-deg surveillance radar


def _own(t, v=50.0):
    return AircraftState(position_m=(v * t, 0.0, 1000.0), velocity_mps=(v, 0.0, 0.0))


def _behind_pass(filt, seed, runs, steps=50):
    """Ownship east at 50 m/s; the intruder keeps 400 m behind it and crosses from north to south.

    Relative position (-400, 1500 - 60 t, 0): the local-level azimuth crosses +-180 deg at t = 25 s
    at 8.6 deg/s. Default radar (biases on, Pd 0.95) with a full-circle field of regard.
    """
    out = np.zeros((runs, steps))
    ids = []
    for r, child in enumerate(np.random.SeedSequence(seed).spawn(runs)):
        rng = np.random.default_rng(child)
        radar = Radar(WIDE, rng)
        tr = Tracker(TrackerConfig(filter=filt), dimension=3)
        run_ids = set()
        for k in range(steps):
            t = float(k)
            own = _own(t)
            st = AircraftState(
                position_m=(50.0 * t - 400.0, 1500.0 - 60.0 * t, 1000.0), velocity_mps=(50.0, -60.0, 0.0)
            )
            tr.process(t, own, [radar.scan(t, own, [IntruderTruth(1, st)])])
            ests = tr.estimates(t)
            if k >= 3:
                out[r, k] = nees(ests[0], st) if ests else np.inf
                run_ids.update(e.track_id for e in ests)
        ids.append(run_ids)
    return out, ids


@pytest.mark.parametrize("filt", ["ekf", "ukf"])
def test_pass_behind_keeps_a_consistent_track(filt):
    runs = 20
    ne, ids = _behind_pass(filt, seed=0, runs=runs)
    assert all(len(s) == 1 for s in ids)  # one track per run throughout: no break at +-180 deg
    window = ne[:, 15:36].mean(axis=0)  # ensemble NEES over the 20 s around the crossing
    upper = chi2.ppf(0.995, runs * 6) / runs  # per-step 99.5 % bound: 8.5 for 20 runs, 6 states
    assert window.max() <= upper, window


def test_without_azimuth_wrapping_the_pass_behind_blows_up(monkeypatch):
    """Negative control (REFERENCE.md section 4 reports NEES ~965 without wrapping)."""
    monkeypatch.setattr(tracker_mod, "radar_residual", np.subtract)
    ne, ids = _behind_pass("ekf", seed=0, runs=6)
    # measured: a 2 pi residual only arises when a scan falls within a degree or two of the crossing
    # (here in 1 run of 3); there the NEES jumps to ~6e4 and the track is replaced
    assert ne[:, 20:36].max() > 1000.0
    assert any(len(s) > 1 for s in ids)


@pytest.mark.parametrize("filt", ["ekf", "ukf"])
@pytest.mark.parametrize("empty_scans", [False, True])
def test_blackout_coasts_grows_and_recovers(filt, empty_scans):
    """10 s without radar data (no scans, or scans with no detection): coast, grow, recover."""
    bound = chi2.ppf(0.9999, 4)
    for seed in range(3):
        rng = np.random.default_rng(seed)
        radar = Radar(RadarConfig(detection_probability=1.0), rng)
        tr = Tracker(TrackerConfig(filter=filt), dimension=2)
        sig, tids = {}, set()
        for k in range(45):
            t = float(k)
            own = _own(t)
            st = AircraftState(position_m=(5000.0 - 30.0 * t, 800.0, 1000.0), velocity_mps=(-30.0, 0.0, 0.0))
            scan = radar.scan(t, own, [IntruderTruth(1, st)])
            if 20 <= k < 30:
                scan = replace(scan, detections=()) if empty_scans else None
            tr.process(t, own, [scan] if scan is not None else [])
            ests = tr.estimates(t)
            if k < 3:
                continue
            assert len(ests) == 1
            e = ests[0]
            tids.add(e.track_id)
            sig[k] = math.sqrt(np.trace(e.covariance[:2, :2]))
            if k in (19, 29, 30, 35, 44):
                assert nees(e, st) < bound, (k, nees(e, st))
        assert len(tids) == 1
        grow = [sig[k] for k in range(19, 30)]
        assert all(b > a for a, b in zip(grow, grow[1:], strict=False))  # coasting: sigma grows every second
        assert sig[29] > 2.0 * sig[19]
        assert sig[30] < sig[29] and sig[35] < 1.5 * sig[19]  # recovered


def _crossing(seed, offset_s, steps=80):
    """Two intruders 60 m/s on courses 90 deg apart through (5000, 1000); B arrives offset_s later."""
    rng = np.random.default_rng(seed)
    radar = Radar(RadarConfig(), rng)  # defaults: biases on, Pd 0.95, +-110 deg
    tr = Tracker(TrackerConfig(), dimension=2)
    c = np.array([5000.0, 1000.0])
    va = 60.0 * np.array([math.cos(math.pi / 4), math.sin(math.pi / 4)])
    vb = 60.0 * np.array([-math.cos(math.pi / 4), math.sin(math.pi / 4)])
    prev: dict[int, int] = {}
    violations, close_swaps, min_ratio, both = 0, 0, math.inf, 0
    prev_far = False
    for k in range(steps):
        t = float(k)
        own = AircraftState(position_m=(10.0 * t, 0.0, 1000.0), velocity_mps=(10.0, 0.0, 0.0))
        pa = c + va * (t - 40.0)
        pb = c + vb * (t - 40.0 - offset_s)
        truth = [
            IntruderTruth(1, AircraftState((pa[0], pa[1], 1000.0), (va[0], va[1], 0.0))),
            IntruderTruth(2, AircraftState((pb[0], pb[1], 1000.0), (vb[0], vb[1], 0.0))),
        ]
        tr.process(t, own, [radar.scan(t, own, truth)])
        ests = {e.track_id: e for e in tr.estimates(t) if e.truth_id in (1, 2)}
        by_truth = {}
        for e in ests.values():
            by_truth.setdefault(e.truth_id, e)
        if len(by_truth) < 2:
            prev_far = False
            continue
        both += 1
        s = by_truth[1].covariance[:2, :2] + by_truth[2].covariance[:2, :2]
        ratio = float(np.linalg.norm(pa - pb)) / math.sqrt(float(np.max(np.linalg.eigvalsh(s))))
        min_ratio = min(min_ratio, ratio)
        far = ratio > 5.0
        for tid, e in ests.items():
            if tid in prev and prev[tid] != e.truth_id:
                if far and prev_far:
                    violations += 1
                else:
                    close_swaps += 1
        prev = {tid: e.truth_id for tid, e in ests.items()}
        prev_far = far
    return violations, close_swaps, min_ratio, both / (steps - 3)


@pytest.mark.parametrize("offset_s", [6.0, 0.0])
def test_crossing_intruders_no_identity_swap_while_far_apart(offset_s):
    ratios = []
    for seed in range(6):
        violations, _, min_ratio, both = _crossing(seed, offset_s)
        assert violations == 0
        assert both > 0.9  # both intruders held by confirmed tracks on more than 90 % of the scans
        ratios.append(min_ratio)
    if offset_s == 0.0:
        assert min(ratios) < 5.0  # the simultaneous crossing does bring them within 5 sigma


def test_turning_intruder_error():
    """3 deg/s coordinated turn at 60 m/s: default q = 10 tracks it, q = 1 loses it.

    Measured with 20 runs (scripts/tracker_consistency.py prints it): q = 10, EKF 2D: RMS position
    error 19.5 m against 39.8 m for the raw converted radar position, NEES 3.6; q = 1: the track
    breaks in every run.
    """
    good = run_turn(filter="ekf", dimension=2, q=TrackerConfig().process_noise_psd_m2ps3, runs=8, seed=2)
    assert good.lost_runs == 0
    assert good.rms_position_m < 0.75 * good.rms_measurement_m
    assert good.nees_mean < 2 * 4  # no blow-up despite the model mismatch
    bad = run_turn(filter="ekf", dimension=2, q=1.0, runs=8, seed=2)
    assert bad.lost_runs >= 4
