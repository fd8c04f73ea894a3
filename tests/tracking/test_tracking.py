"""Tracker units: models, initiation, association, confirmation, deletion, sources, scenario keys."""

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from pncag_fdm.core.errors import ScenarioError
from pncag_fdm.core.state import AircraftState
from pncag_fdm.sensors import AdsbConfig, AdsbReceiver, IntruderTruth, Radar, RadarConfig
from pncag_fdm.sensors.adsb import AdsbReport
from pncag_fdm.sensors.radar import RadarDetection, RadarScan
from pncag_fdm.tracking import (
    TRACKER_KEYS,
    Tracker,
    TrackerConfig,
    TrackEstimate,
    tracker_config_from_mapping,
)
from pncag_fdm.tracking.models import (
    converted_position,
    cv_process_noise,
    largest_sigma,
    radar_h,
    radar_h_and_jacobian,
    radar_jacobian,
    radar_mean,
    radar_residual,
)

OWN = AircraftState(position_m=(0.0, 0.0, 1000.0), velocity_mps=(50.0, 0.0, 0.0))


@settings(max_examples=300)
@given(
    dim=st.sampled_from([2, 3]),
    scale=st.floats(1e-4, 1e8),
    seed=st.integers(0, 2**32 - 1),
    rank=st.integers(1, 3),
)
def test_largest_sigma_matches_eigvalsh(dim, scale, seed, rank):
    """The closed-form largest eigenvalue equals numpy's, for full-rank, singular and scaled blocks."""
    rng = np.random.default_rng(seed)
    a = rng.standard_normal((dim, min(rank, dim)))
    block = scale * (a @ a.T)
    p = np.zeros((dim + 3, dim + 3))
    p[2 : 2 + dim, 2 : 2 + dim] = block
    want = math.sqrt(max(float(np.linalg.eigvalsh(block)[-1]), 0.0))
    assert largest_sigma(p, 2, dim) == pytest.approx(want, rel=1e-9)


@pytest.mark.parametrize(
    "block", [np.eye(3) * 7.0, np.diag([4.0, 9.0, 1.0]), np.diag([2.0, 2.0, 5.0]), np.eye(2) * 3.0]
)
def test_largest_sigma_diagonal_and_repeated(block):
    dim = block.shape[0]
    assert largest_sigma(block, 0, dim) == pytest.approx(math.sqrt(block.diagonal().max()), rel=1e-12)
    assert largest_sigma(np.eye(4) * 2.0, 0, 4) == pytest.approx(math.sqrt(2.0))  # eigvalsh fallback


def _truth(p, v, tid=1, coop=True):
    return IntruderTruth(tid, AircraftState(position_m=tuple(p), velocity_mps=tuple(v)), coop)


# ----------------------------------------------------------------------------- scenario keys
def test_tracker_keys_defaults_match_dataclass():
    assert tracker_config_from_mapping({}, where="t.toml") == TrackerConfig()
    cfg = tracker_config_from_mapping({"filter": "ukf", "confirm_m": 2, "confirm_n": 3}, where="t.toml")
    assert (cfg.filter, cfg.confirm_m, cfg.confirm_n) == ("ukf", 2, 3)
    assert {k.section for k in TRACKER_KEYS} == {"tracker"}


@pytest.mark.parametrize(
    "table, key",
    [
        ({"filter": "pf"}, "tracker.filter"),
        ({"process_noise_psd_m2ps3": -1.0}, "tracker.process_noise_psd_m2ps3"),
        ({"process_noise_psd_m2ps3": float("nan")}, "tracker.process_noise_psd_m2ps3"),
        ({"gate_probability": 1.0}, "tracker.gate_probability"),
        ({"gate_probability": 1.5}, "tracker.gate_probability"),
        ({"confirm_m": 5, "confirm_n": 4}, "tracker.confirm_m"),
        ({"confirm_m": 1}, "tracker.confirm_m"),
        ({"confirm_n": 2.5}, "tracker.confirm_n"),
        ({"delete_after_s": 0}, "tracker.delete_after_s"),
        ({"bias_handling": "ignore"}, "tracker.bias_handling"),
        ({"use_range_rate": 1}, "tracker.use_range_rate"),
        ({"gate": 0.99}, "tracker.gate"),
    ],
)
def test_bad_tracker_values_raise_scenario_error(table, key):
    with pytest.raises(ScenarioError, match=f"^f.toml: key '{key}'"):
        tracker_config_from_mapping(table, where="f.toml")


def test_tracker_config_validation():
    with pytest.raises(ValueError, match="filter"):
        TrackerConfig(filter="kf")
    with pytest.raises(ValueError, match="confirm_m"):
        TrackerConfig(confirm_m=4, confirm_n=3)
    with pytest.raises(ValueError, match="dimension"):
        Tracker(dimension=4)


# ----------------------------------------------------------------------------- models
@settings(max_examples=40, deadline=None)
@given(
    st.sampled_from([2, 3]),
    st.booleans(),
    st.lists(st.floats(-5000, 5000), min_size=6, max_size=6),
)
def test_radar_jacobian_matches_finite_differences(dim, rr, xs):
    """The analytic Jacobian against central differences of radar_h (with bias states)."""
    bias_rows = (0, 1, dim + (1 if rr else 0) - 1)
    x = np.concatenate([np.array(xs[:dim]) + 800.0, np.array(xs[3 : 3 + dim]) / 20.0, [3.0, 0.01, 0.02]])
    own_p = np.array([0.0, 0.0, 1000.0])
    own_v = np.array([40.0, -5.0, 1.0])
    assume(math.hypot(x[0] - own_p[0], x[1] - own_p[1]) > 100.0)  # azimuth undefined overhead
    h = radar_jacobian(x, own_p, own_v, dim, rr, bias_rows)
    num = np.zeros_like(h)
    for k in range(x.size):
        e = np.zeros(x.size)
        e[k] = 1e-4 * max(1.0, abs(x[k]))
        num[:, k] = radar_residual(radar_h(x + e, own_p, own_v, dim, rr, bias_rows),
                                   radar_h(x - e, own_p, own_v, dim, rr, bias_rows)) / (2 * e[k])  # fmt: skip
    assert np.allclose(h, num, rtol=1e-5, atol=1e-8)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("rr", [False, True])
@pytest.mark.parametrize("nb", [0, 3])
def test_fused_h_matches_radar_h(dim, rr, nb):
    """The fused function's h equals radar_h; its Jacobian (radar_jacobian) is checked against
    finite differences of radar_h above."""
    rng = np.random.default_rng(7)
    bias_rows = (0, 1, dim + (1 if rr else 0))[:nb]  # the last row is absent without range rate
    for _ in range(20):
        x = np.concatenate([rng.normal(0, 3000, dim), rng.normal(0, 50, dim), rng.normal(0, 0.1, nb)])
        own_p, own_v = rng.normal(0, 500, 3), rng.normal(0, 50, 3)
        h, jac = radar_h_and_jacobian(x, own_p, own_v, dim, rr, bias_rows)
        assert np.allclose(h, radar_h(x, own_p, own_v, dim, rr, bias_rows), rtol=1e-14, atol=1e-12)
        assert jac.shape == (h.size, x.size)


@pytest.mark.parametrize("nb", [0, 4])
def test_ekf_filter_matches_plain_filterpy_predict_and_update(nb):
    """The EKF's direct predict and precomputed linearisation give filterpy's own predict + update."""
    from filterpy.kalman import ExtendedKalmanFilter

    from pncag_fdm.tracking.models import cv_transition
    from pncag_fdm.tracking.tracker import _RadarFilter

    rows = (0, 1, 2, 3)[:nb]
    x0 = np.concatenate([[4000.0, 1500.0, 1100.0, 20.0, 5.0, 0.0], np.zeros(nb)])
    p0 = np.diag([50.0**2] * 3 + [5.0**2] * 3 + [0.01] * nb)
    ours = _RadarFilter("ekf", 3, 10.0, x0, p0, True, rows)
    assert isinstance(ours.f, ExtendedKalmanFilter)  # still filterpy's filter and its update
    ref = ExtendedKalmanFilter(dim_x=x0.size, dim_z=4)
    ref.x, ref.P = x0.copy(), p0.copy()
    own_p, own_v = np.array([0.0, 0.0, 1000.0]), np.array([50.0, 0.0, 0.0])
    r = np.diag(np.array(SIGMA) ** 2)
    rng = np.random.default_rng(3)
    for k in range(5):
        dt = 1.0 if k != 2 else 0.5
        ours.predict(dt)
        ref.F, ref.Q = cv_transition(3, dt, nb), cv_process_noise(3, dt, 10.0, nb)
        ref.predict()
        z = radar_h(ref.x, own_p, own_v, 3, True, rows) + rng.normal(0.0, 1.0, 4) * np.array(SIGMA)
        zhat, s = ours.predicted(own_p, own_v, r, True)  # gating first, as the tracker does
        nis = ours.update(z, r, own_p, own_v, True)
        args = (own_p, own_v, 3, True, rows)
        ref.update(z, radar_jacobian, radar_h, R=r, args=args, hx_args=args, residual=radar_residual)
        assert np.allclose(ours.x, ref.x, rtol=1e-12, atol=1e-9)
        assert np.allclose(ours.P, ref.P, rtol=1e-10, atol=1e-12)
        assert np.allclose(s, ref.S, rtol=1e-12)
        assert nis == pytest.approx(float(ref.y @ ref.SI @ ref.y), rel=1e-10)
        own_p = own_p + own_v * dt


def test_azimuth_residual_and_mean_wrap():
    a = np.array([1000.0, math.pi - 0.01, 0.0])
    b = np.array([1000.0, -math.pi + 0.01, 0.0])
    assert radar_residual(a, b)[1] == pytest.approx(-0.02)
    sig = np.array([[1.0, math.pi - 0.01, 0.0], [1.0, -math.pi + 0.03, 0.0]])
    assert abs(radar_mean(sig, np.array([0.5, 0.5]))[1]) == pytest.approx(math.pi - 0.01)


SIGMA = RadarConfig().noise_sigma


def _scan(t, own, dets, sigma=SIGMA, bias=(0.0,) * 4):
    return RadarScan(t, tuple(own.position_m), tuple(own.velocity_mps), tuple(dets), sigma, bias)


def test_two_point_initiation_matches_reference_formula():
    """REFERENCE.md section 4: P_pp = R1, P_pv = R1/T, P_vv = (R0 + R1)/T^2 (plus q T / 3 here)."""
    cfg = TrackerConfig(confirm_m=2, confirm_n=2, use_range_rate=False, bias_handling="none")
    tr = Tracker(cfg, dimension=3)
    sig = (21.34, math.radians(1), math.radians(1), 3.0)
    z0 = RadarDetection(5000.0, 0.3, 0.02)
    z1 = RadarDetection(4950.0, 0.31, 0.02)
    tr.process(0.0, OWN, [_scan(0.0, OWN, [z0], sig)])
    own1 = AircraftState(position_m=(50.0, 0.0, 1000.0), velocity_mps=OWN.velocity_mps)
    tr.process(2.0, own1, [_scan(2.0, own1, [z1], sig)])
    (est,) = tr.estimates(2.0)
    r = np.diag(np.array(sig[:3]) ** 2)
    p0, j0 = converted_position((5000.0, 0.3, 0.02), np.array(OWN.position_m), 3)
    p1, j1 = converted_position((4950.0, 0.31, 0.02), np.array(own1.position_m), 3)
    r0, r1, big_t = j0 @ r @ j0.T, j1 @ r @ j1.T, 2.0
    p = est.covariance
    assert np.allclose(p[:3, :3], r1)
    assert np.allclose(p[:3, 3:], r1 / big_t)
    assert np.allclose(p[3:, 3:], (r0 + r1) / big_t**2 + cfg.process_noise_psd_m2ps3 * big_t / 3 * np.eye(3))
    assert est.position_m == pytest.approx(tuple(p1))
    assert est.velocity_mps == pytest.approx(tuple((p1 - p0) / big_t))


def test_estimates_predict_without_modifying_the_filters():
    rng = np.random.default_rng(0)
    radar = Radar(RadarConfig(detection_probability=1.0), rng)
    tr = Tracker(TrackerConfig(), dimension=3)
    for k in range(5):
        truth = _truth((4000.0 - 30 * k, 500.0, 1000.0), (-30.0, 0.0, 0.0))
        tr.process(float(k), OWN, [radar.scan(float(k), OWN, [truth])])
    before = tr.estimates(4.0)
    ahead = tr.estimates(9.0)
    after = tr.estimates(4.0)
    assert [e.state_vector().tolist() for e in before] == [e.state_vector().tolist() for e in after]
    assert np.array_equal(before[0].covariance, after[0].covariance)
    dt = 5.0
    assert ahead[0].state_vector()[:3] == pytest.approx(
        before[0].state_vector()[:3] + dt * before[0].state_vector()[3:]
    )
    assert np.trace(ahead[0].covariance) > np.trace(before[0].covariance)
    s = before[0].to_aircraft_state()
    assert isinstance(s, AircraftState) and s.position_m == before[0].position_m
    with pytest.raises(ValueError):
        before[0].covariance[0, 0] = 1.0  # read-only


def test_m_of_n_confirmation_and_deletion():
    cfg = TrackerConfig(confirm_m=3, confirm_n=4, delete_after_s=5.0)
    tr = Tracker(cfg, dimension=2)
    rng = np.random.default_rng(1)
    radar = Radar(RadarConfig(detection_probability=1.0, biases=False), rng)
    truth = [_truth((4000.0, 0.0, 1000.0), (0.0, 0.0, 0.0))]
    for k in range(2):
        tr.process(float(k), OWN, [radar.scan(float(k), OWN, truth, force=True)])
    assert tr.estimates(1.0) == [] and len(tr.estimates(1.0, confirmed_only=False)) == 1  # 2 hits: tentative
    tr.process(2.0, OWN, [radar.scan(2.0, OWN, truth, force=True)])
    (est,) = tr.estimates(2.0)
    assert est.confirmed and est.truth_id == 1 and est.source == "radar"
    for k in range(3, 12):  # empty scans: the confirmed track coasts, then is deleted after 5 s
        tr.process(float(k), OWN, [_scan(float(k), OWN, [])])
        assert (len(tr.estimates(float(k))) == 1) == (k - 2 <= 5)
    # a tentative track that misses two of its next scans fails 3-of-4 and is deleted
    tr2 = Tracker(cfg, dimension=2)
    for k, dets in enumerate([truth, truth, [], []]):
        tr2.process(float(k), OWN, [radar.scan(float(k), OWN, dets, force=True)])
    assert tr2.estimates(3.0, confirmed_only=False) == []


def test_covariance_bound_deletes_a_coasting_track():
    tr = Tracker(TrackerConfig(max_position_sigma_m=200.0, delete_after_s=100.0), dimension=2)
    radar = Radar(RadarConfig(detection_probability=1.0, biases=False), np.random.default_rng(2))
    truth = [_truth((4000.0, 0.0, 1000.0), (0.0, 0.0, 0.0))]
    for k in range(4):
        tr.process(float(k), OWN, [radar.scan(float(k), OWN, truth, force=True)])
    assert len(tr.estimates(3.0)) == 1
    k = 4
    while tr.estimates(float(k - 1)) and k < 100:
        tr.process(float(k), OWN, [])
        k += 1
    assert 4 < k < 100  # deleted once its position sigma passed 200 m


def test_false_alarms_do_not_make_confirmed_tracks_often():
    rng = np.random.default_rng(4)
    radar = Radar(RadarConfig(false_alarm_rate=2.0), rng)
    tr = Tracker(TrackerConfig(), dimension=3)
    confirmed_fa = 0
    for k in range(60):
        t = float(k)
        own = AircraftState(position_m=(50.0 * t, 0.0, 1000.0), velocity_mps=(50.0, 0.0, 0.0))
        moved = [_truth((5000.0 - 20 * t, 500.0, 1100.0), (-20.0, 0.0, 0.0), tid=9)]
        tr.process(t, own, [radar.scan(t, own, moved)])
        ests = tr.estimates(t)
        confirmed_fa += sum(e.truth_id != 9 for e in ests)
        if k > 5:
            assert any(e.truth_id == 9 for e in ests)
    assert confirmed_fa == 0


def test_process_rejects_bad_input():
    tr = Tracker()
    with pytest.raises(TypeError):
        tr.process(0.0, OWN, [object()])
    with pytest.raises(ValueError, match="later than"):
        tr.process(0.0, OWN, [_scan(1.0, OWN, [])])
    tr.process(5.0, OWN, [_scan(5.0, OWN, [])])
    with pytest.raises(ValueError, match="older"):
        tr.process(6.0, OWN, [_scan(4.0, OWN, [])])
    with pytest.raises(ValueError, match="before"):
        tr.process(1.0, OWN, [])


# ----------------------------------------------------------------------------- ADS-B and sources
def _adsb(t, tid, p, v, sp=37.8, sv=4.1):
    return AdsbReport(t, t, tid, tuple(p), tuple(v), (sp, sp, 23.0), (sv, sv, 7.8))


def test_adsb_tracks_associate_by_identity():
    tr = Tracker(dimension=3)
    rx = AdsbReceiver(AdsbConfig(dropout_probability=0.0), np.random.default_rng(3))
    a = lambda t: _truth((3000.0 - 40 * t, 0.0, 1000.0), (-40.0, 0.0, 0.0), tid=0xA1)  # noqa: E731
    b = lambda t: _truth((3000.0 - 40 * t, 50.0, 1000.0), (-40.0, 0.0, 0.0), tid=0xB2)  # noqa: E731
    for k in range(10):
        t = float(k)
        tr.process(t, OWN, rx.receive(t, [a(t), b(t)]))
    ests = tr.estimates(9.0)
    assert sorted(e.truth_id for e in ests) == [0xA1, 0xB2]  # 50 m apart, closer than 2 sigma: kept apart
    for e in ests:
        ref = a(9.0) if e.truth_id == 0xA1 else b(9.0)
        err = np.subtract(e.position_m, ref.state.position_m)
        assert e.source == "adsb" and e.last_nis is not None and e.nis_dof == 6
        assert float(err @ np.linalg.solve(e.covariance[:3, :3], err)) < 16.27  # chi2(3) 99.9 %


def test_fresh_adsb_preferred_over_radar_then_radar_when_stale():
    cfg = TrackerConfig(adsb_fresh_s=3.0)
    tr = Tracker(cfg, dimension=3)
    radar = Radar(RadarConfig(detection_probability=1.0, biases=False), np.random.default_rng(5))
    truth = lambda t: _truth((4000.0 - 30 * t, 300.0, 1050.0), (-30.0, 0.0, 0.0), tid=0x77)  # noqa: E731
    for k in range(8):
        t = float(k)
        tr.process(t, OWN, [radar.scan(t, OWN, [truth(t)], force=True), _adsb(t, 0x77, truth(t).state.position_m,
                                                                          truth(t).state.velocity_mps)])  # fmt: skip
    (est,) = tr.estimates(7.0)
    assert est.source == "adsb"
    assert len(tr.estimates(7.0, combine=False)) == 2
    for k in range(8, 13):  # ADS-B stops: after 3 s the radar track is reported instead
        t = float(k)
        tr.process(t, OWN, [radar.scan(t, OWN, [truth(t)], force=True)])
    (est,) = tr.estimates(12.0)
    assert est.source == "radar" and est.truth_id == 0x77


def test_non_finite_measurements_are_ignored():
    """A NaN radar detection neither updates nor starts a track; a NaN ADS-B report is dropped."""
    cfg = RadarConfig()
    own = lambda t: AircraftState((50.0 * t, 0.0, 1000.0), (50.0, 0.0, 0.0))  # noqa: E731
    tr = Tracker(dimension=2)
    for k in range(6):
        t = float(k)
        rng_m = math.nan if k == 2 else 4000.0 - 40.0 * t
        det = RadarDetection(rng_m, 0.1, 0.0, -90.0, 1)
        scan = RadarScan(t, own(t).position_m, own(t).velocity_mps, (det,), cfg.noise_sigma, cfg.bias_sigma)
        tr.process(t, own(t), [scan])
    (est,) = tr.estimates(5.0, confirmed_only=False)
    assert np.isfinite(est.state_vector()).all() and np.isfinite(est.covariance).all()
    assert est.confirmed  # 3 hits of 4 (scans 0, 1, 3): the NaN scan counted as a miss
    ta = Tracker(dimension=3)
    for k in range(5):
        t = float(k)
        p = (math.nan, 0.0, 1000.0) if k == 2 else (4000.0 - 30 * t, 0.0, 1000.0)
        ta.process(t, OWN, [_adsb(t, 0x42, p, (-30.0, 0.0, 0.0))])
    (est,) = ta.estimates(4.0)
    assert np.isfinite(est.state_vector()).all() and est.last_update_s == 4.0


def test_track_estimate_validation():
    with pytest.raises(ValueError, match="covariance"):
        TrackEstimate(1, 0.0, (0, 0, 0), (0, 0, 0), np.eye(4), "radar", True, 0.0, dimension=3)
    assert cv_process_noise(2, 1.0, 2.0)[0, 0] == pytest.approx(2.0 / 3.0)  # q dt^3 / 3


def test_adaptive_process_noise_keeps_a_mismatched_track_honest():
    """A 3 deg/s turn at 60 m/s (3.1 m/s^2) tracked with q = 3 m^2/s^3, a model that does not expect it (20 runs,
    seed 0): the NIS-scaled q keeps more tracks (lost 4 of 20 -> 1) and brings the NEES toward the state count
    n = 4 (9.8 -> 6.5, measured)."""
    from pncag_fdm.tracking.consistency import run_turn

    plain, adaptive = run_turn(q=3.0, runs=20, seed=0), run_turn(q=3.0, runs=20, seed=0, adaptive=True)
    assert adaptive.lost_runs < plain.lost_runs
    assert 4.0 < adaptive.nees_mean < 0.8 * plain.nees_mean


def test_the_imm_follows_a_turn_that_its_quiet_model_alone_loses():
    """The 3 deg/s turn with q = 1 m^2/s^3: the constant-velocity filter loses the track in all 20 runs; the IMM
    of q and 20 q (the default motion model) keeps every run, with a NEES near the state count n = 4 (seed 0,
    measured 3.4; RMS velocity error 5.8 m/s, the constant-velocity filter of q = 10 has 5.7)."""
    from pncag_fdm.tracking.consistency import run_turn

    cv = run_turn(q=1.0, runs=20, seed=0)
    imm = run_turn(q=1.0, runs=20, seed=0, motion_model="imm")
    assert cv.lost_runs == 20 and imm.lost_runs == 0
    assert 2.0 < imm.nees_mean < 8.0
    assert TrackerConfig().motion_model == "imm"


def test_the_gate_is_scipys_chi_square_quantile():
    """gate_threshold is chi2.ppf to the bit (the same function SciPy's chi2 calls), for the gate
    probabilities a user sets and the 1 to 6 channels a radar or ADS-B track has."""
    from scipy.stats import chi2

    from pncag_fdm.tracking.tracker import gate_threshold

    for p in (0.9, 0.95, 0.99, 0.9973, 0.999):
        for m in range(1, 7):
            assert gate_threshold(p, m) == float(chi2.ppf(p, m))
