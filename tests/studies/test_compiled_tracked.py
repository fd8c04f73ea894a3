"""The compiled radar source against the scalar one (TrackedSource): the same estimates, to the bit."""

import dataclasses
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from filterpy.kalman import ExtendedKalmanFilter

from pncag_fdm.core.frames import wrap_pi
from pncag_fdm.core.randomness import RunSeeds
from pncag_fdm.core.state import AircraftState
from pncag_fdm.encounters import EncounterModel
from pncag_fdm.encounters.pairing import pair_encounter
from pncag_fdm.scenarios.intruders import TrajectoryIntruder
from pncag_fdm.scenarios.loader import from_mapping, load_scenario
from pncag_fdm.sensors import sensor_suite_from_mapping
from pncag_fdm.sim.loop import run
from pncag_fdm.sim.sources import information_source
from pncag_fdm.studies.compiled.tracked import CompiledRadarSource, sensors_on, supported
from pncag_fdm.tracking import kernels, models
from pncag_fdm.tracking.config import tracker_config_from_mapping


def _scenario(law: str, seed: int, tracker: dict | None = None, guidance: dict | None = None,
              uncertainty: dict | None = None, radar: dict | None = None):  # fmt: skip
    """An MIT LL encounter (ownship 120 m/s at 3000 m, closest approach at 120 s) for the 2D or 3D law, with
    the tables given merged in."""
    rng = np.random.default_rng(seed)
    enc = pair_encounter(EncounterModel.shipped(), rng, own_speed_mps=120.0, own_altitude_m=3000.0, t_cpa_s=120.0,
                         duration_s=150.0)  # fmt: skip
    mapping = tomllib.loads(Path(load_scenario("paper-2d-case1" if law == "2d" else "paper-3d-case1-fig16").path)
                            .read_text())  # fmt: skip
    mapping.pop("intruder", None)
    mapping["guidance"]["safety_radius_m"] = 1341.0
    if law == "3d":
        mapping["guidance"].update(safety_half_height_m=151.0, altitude_min_m=0.0, altitude_max_m=15000.0)
    mapping["ownship"] = {**mapping["ownship"], "position_m": [0.0, 0.0, 3000.0], "speed_mps": 120.0,
                          "heading_deg": 0.0, "goal_m": [0.0, 40000.0, 3000.0]}  # fmt: skip
    mapping["simulation"] = {**mapping["simulation"], "duration_s": 150.0}
    mapping["sensors"] = {"source": "radar", "radar": radar or {}}
    mapping["tracker"] = tracker or {}
    mapping["guidance"].update(guidance or {})
    mapping["uncertainty"] = uncertainty or {}
    sc = from_mapping(mapping, where="<test>")
    intruder = TrajectoryIntruder("i", enc.times_s, enc.positions_m, enc.velocities_mps)
    return dataclasses.replace(sc, intruders=(intruder,))


def _same(a, b) -> bool:
    if (a is None) != (b is None):
        return False
    if a is None:
        return True
    same_state = a.position_m == b.position_m and a.velocity_mps == b.velocity_mps
    return same_state and a.covariance == b.covariance and a.updates == b.updates and a.age_s == b.age_s


def _open_loop(sc, seed: int, sensor: str = "radar") -> int:
    """Both sources asked along the ownship's own straight flight at 20 Hz: the calls where the estimates
    differ (0 when every estimate, covariance, update count and age is the same float)."""
    ref = information_source(sc, sensor, RunSeeds(seed))
    new = CompiledRadarSource(sc, sc.sensors, sc.tracker, RunSeeds(seed))
    own0 = sc.ownship
    bad = 0
    for k in range(int(sc.duration_s * 20) + 1):
        t = k * 0.05
        own = AircraftState((0.0, own0.speed_mps * t, own0.position_m[2]), (0.0, own0.speed_mps, 0.0))
        a, b = ref(t, own), new(t, own)
        bad += not (len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True)))
    return bad


@pytest.mark.parametrize("law", ["2d", "3d"])
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_closed_loop_flights_are_the_same_rows(law, seed):
    """The law flown on either source: every column of the run the same floats (the compiled source's
    draws come from the same radar stream, its tracker is the scalar tracker's steps)."""
    sc = _scenario(law, seed)
    a = run(sc, model="point-mass", avoidance="pncag", sensor="radar", seed=seed)
    b = run(sc, model="point-mass", avoidance="pncag",
            intruder_source=CompiledRadarSource(sc, sc.sensors, sc.tracker, RunSeeds(seed)))  # fmt: skip
    assert a.columns.keys() == b.columns.keys()
    for name, col in a.columns.items():
        assert np.array_equal(np.asarray(col), np.asarray(b.columns[name]), equal_nan=True), name
    assert any(np.isfinite(v) for v in a.columns["int0_est_x_m"]), "the radar never tracked the intruder"


@pytest.mark.parametrize(
    "tracker",
    [
        {"motion_model": "cv"},
        {"bias_handling": "inflate"},
        {"bias_handling": "none", "use_range_rate": False, "confirm_m": 2},
        {"motion_model": "cv", "bias_handling": "none", "delete_after_s": 4.0, "max_position_sigma_m": 400.0},
    ],
)
@pytest.mark.parametrize("law", ["2d", "3d"])
def test_tracker_options_give_the_same_estimates(law, tracker):
    assert _open_loop(_scenario(law, 11, tracker), 5) == 0


@pytest.mark.slow
@pytest.mark.parametrize("law", ["2d", "3d"])
def test_many_encounters_give_the_same_estimates(law):
    """30 MIT LL encounters per dimension (seed 1000 onward), every call of the source compared (the
    unequipped and equipped flights below compare 80 more per dimension through their rows)."""
    bad = [seed for seed in range(30) if _open_loop(_scenario(law, 1000 + seed), seed) != 0]
    assert bad == []


def test_what_the_compiled_source_refuses():
    sc = _scenario("2d", 1)
    tr = sc.tracker
    assert supported(sc.sensors, tr, sc) is None
    adsb = sensor_suite_from_mapping({"source": "adsb"}, where="<test>")
    assert supported(adsb, tr, sc) is None
    both = sensor_suite_from_mapping({"source": "radar+adsb"}, where="<test>")
    assert supported(both, tr, sc) is None
    for off in ("radar", "adsb"):  # one of the two disabled: the other flies alone
        one = sensor_suite_from_mapping({"source": "radar+adsb", off: {"enabled": False}}, where="<test>")
        assert supported(one, tr, sc) is None
        assert sensors_on(one) == (off == "adsb", off == "radar")
    fa = sensor_suite_from_mapping({"source": "radar", "radar": {"false_alarm_rate": 0.5}}, where="<test>")
    assert "false alarms" in supported(fa, tr, sc)
    assert "ukf" in supported(sc.sensors, tracker_config_from_mapping({"filter": "ukf"}, where="<t>"), sc)
    adaptive = tracker_config_from_mapping({"motion_model": "cv", "adaptive_process_noise": True}, where="<t>")
    assert "adaptive" in supported(sc.sensors, adaptive, sc)
    two = dataclasses.replace(sc, intruders=sc.intruders * 2)
    assert "2 intruders" in supported(sc.sensors, tr, two)
    with pytest.raises(ValueError, match="does not fly 2 intruders"):
        CompiledRadarSource(two, sc.sensors, tr, RunSeeds(0))


# ------------------------------------------------------------------------------------- the shared kernels
def test_ekf_update_is_filterpys_update():
    """The compiled Joseph-form update against filterpy's ``ExtendedKalmanFilter.update`` on random states.

    filterpy inverts ``S`` with ``scipy.linalg.inv`` and multiplies with BLAS, the kernel inverts by
    Cholesky and forms ``(I - K H) P (I - K H)'`` without ``I - K H``; all are backward stable, so the states
    agree to a few ulps of ``cond(S)`` and ``cond(P)``: 1e-9 relative is many orders above that for these."""
    rng = np.random.default_rng(0)
    for _ in range(300):
        n, m = int(rng.integers(4, 11)), int(rng.integers(2, 5))
        a = rng.normal(size=(n, n))
        p = a @ a.T + np.eye(n)
        x, hj, y = rng.normal(size=n), rng.normal(size=(m, n)), rng.normal(size=m)
        r = np.diag(rng.uniform(0.5, 4.0, m))
        f = ExtendedKalmanFilter(dim_x=n, dim_z=m)
        f.x, f.P, f.R = x.copy(), p.copy(), r
        f.update(y, lambda _x, h=hj: h, lambda _x, m=m: np.zeros(m))
        xk, pk, s, si = kernels.ekf_update(x, p, y, hj, r)
        assert np.allclose(xk, f.x, rtol=1e-9, atol=1e-9) and np.allclose(pk, f.P, rtol=1e-9, atol=1e-9)
        assert np.allclose(s, f.S, rtol=1e-12) and np.allclose(si, np.linalg.inv(s), rtol=1e-10, atol=1e-14)
        assert np.array_equal(si, si.T)  # symmetric by construction


def test_the_filter_kernels_are_their_formulas():
    """cv_predict, imm_mix, imm_combine, gaussian_loglik and quadratic_form against their textbook forms
    in NumPy (F P F' + Q with cv_matrices' F and Q; the IMM's mixing, Bar-Shalom, Li and Kirubarajan 2001,
    section 11.6.6; scipy's Gaussian log-density) on random states: the same to rounding (1e-10 relative)."""
    from scipy.stats import multivariate_normal

    rng = np.random.default_rng(1)
    for _ in range(200):
        dim, nb = int(rng.integers(2, 4)), int(rng.integers(0, 5))
        n, dt, q = 2 * dim + nb, float(rng.uniform(0.01, 8.0)), float(rng.uniform(0.1, 50.0))
        a = rng.normal(size=(n, n))
        p = a @ a.T + np.eye(n)
        x = rng.normal(size=n) * 100.0
        f, qm = kernels.cv_matrices(dim, nb, dt, q)
        xk, pk = kernels.cv_predict(x, p, dim, nb, dt, q)
        assert np.allclose(xk, f @ x, rtol=1e-12, atol=1e-9) and np.allclose(pk, f @ p @ f.T + qm, rtol=1e-10)
        # the IMM of two models
        xs = rng.normal(size=(2, n)) * 10.0
        ps = np.array([p, p + np.diag(rng.uniform(0.0, 3.0, n))])
        mu = rng.dirichlet([1.0, 1.0])
        sw = float(rng.uniform(0.0, 0.2))
        trans = np.array([[1.0 - sw, sw], [sw, 1.0 - sw]])
        x0s, p0s, c = kernels.imm_mix(xs, ps, mu, trans)
        assert np.allclose(c, trans.T @ mu, rtol=1e-14)
        w = trans * mu[:, None] / c[None, :]
        for j in range(2):
            x0 = w[0, j] * xs[0] + w[1, j] * xs[1]
            p0 = sum(w[i, j] * (ps[i] + np.outer(xs[i] - x0, xs[i] - x0)) for i in range(2))
            assert np.allclose(x0s[j], x0, rtol=1e-12, atol=1e-12) and np.allclose(p0s[j], p0, rtol=1e-10)
            assert np.array_equal(p0s[j], p0s[j].T)
        xm, pm = kernels.imm_combine(xs, ps, mu)
        xr = mu[0] * xs[0] + mu[1] * xs[1]
        pr = sum(mu[j] * (ps[j] + np.outer(xs[j] - xr, xs[j] - xr)) for j in range(2))
        assert np.allclose(xm, xr, rtol=1e-12, atol=1e-12) and np.allclose(pm, pr, rtol=1e-10)
        # a residual's likelihood and NIS
        m = int(rng.integers(2, 7))
        b = rng.normal(size=(m, m))
        s = b @ b.T + np.eye(m)
        y = rng.normal(size=m)
        assert kernels.gaussian_loglik(s, y) == pytest.approx(multivariate_normal(np.zeros(m), s).logpdf(y), rel=1e-10)
        assert kernels.quadratic_form(s, y) == pytest.approx(float(y @ np.linalg.solve(s, y)), rel=1e-10)


@pytest.mark.parametrize("dim", [2, 3])
def test_cv_matrices_are_the_models(dim):
    for nb in (0, 2):
        for dt in (0.05, 1.0, 1.0000000000005116, 7.3):
            f, q = kernels.cv_matrices(dim, nb, dt, 10.0)
            assert np.array_equal(f, models.cv_transition(dim, dt, nb))
            assert np.allclose(q, models.cv_process_noise(dim, dt, 10.0, nb), rtol=1e-15, atol=0.0)


@pytest.mark.parametrize("dim", [2, 3])
def test_largest_sigma_is_the_models(dim):
    """The closed form against ``models.largest_sigma`` and against ``eigvalsh``."""
    rng = np.random.default_rng(dim)
    for _ in range(2000):
        a = rng.normal(size=(dim, dim)) * 10 ** rng.uniform(-2, 4)
        p = a @ a.T
        got = kernels.largest_sigma(p, 0, dim)
        assert got == pytest.approx(models.largest_sigma(p, 0, dim), rel=1e-15)
        assert got == pytest.approx(math.sqrt(np.linalg.eigvalsh(p)[-1]), rel=1e-6)


def test_wrap_pi_is_the_frames_wrap_to_the_bit():
    rng = np.random.default_rng(3)
    values = np.concatenate([rng.normal(0.0, 1.0, 5000), rng.uniform(-1e4, 1e4, 5000),
                             [math.pi, -math.pi, 3 * math.pi, -3 * math.pi, 0.0, 2 * math.pi]])  # fmt: skip
    for v in values:
        assert kernels.wrap_pi(float(v)) == wrap_pi(float(v))
    assert kernels.wrap_pi(-math.pi) == math.pi


def test_tracking_along_a_flight_is_the_source_asked_at_each_time():
    """``along`` (one compiled loop) against the scalar source asked at the same times: the first slot's
    estimate, to the bit."""
    sc = _scenario("3d", 4)
    t = np.arange(0, 3001) * 0.05
    own_p = np.column_stack([np.zeros_like(t), 120.0 * t, np.full_like(t, 3000.0)])
    own_v = np.tile([0.0, 120.0, 0.0], (len(t), 1))
    rows = CompiledRadarSource(sc, sc.sensors, sc.tracker, RunSeeds(9)).along(t, own_p, own_v)
    ref = information_source(sc, "radar", RunSeeds(9))
    tracked = 0
    for k in range(len(t)):
        seen = [e for e in ref(float(t[k]), AircraftState(tuple(own_p[k]), tuple(own_v[k]))) if e is not None]
        assert (rows[k, 0] != 0.0) == bool(seen)
        if seen:
            tracked += 1
            e = seen[0]
            assert tuple(rows[k, 1:4]) == e.position_m and tuple(rows[k, 4:7]) == e.velocity_mps
            assert tuple(rows[k, 7:43]) == sum(e.covariance, ()) and rows[k, 44] == e.age_s
    assert tracked > 1000


# ------------------------------------------------------------------ the unequipped flight on radar, compiled
def _rows_agree(a: dict, b: dict) -> list:
    """The keys where two summary rows differ: floats beyond 1e-9 relative (the compiled path's standard: its
    sums of sample weights are sequential where NumPy's are pairwise), anything else at all."""
    out = []
    for key in sorted(set(a) | set(b)):
        x, y = a.get(key, "missing"), b.get(key, "missing")
        if isinstance(x, float) and isinstance(y, float):
            if not (x == y or (math.isnan(x) and math.isnan(y)) or abs(x - y) <= 1e-9 * max(1.0, abs(x))):
                out.append((key, x, y))
        elif x != y:
            out.append((key, x, y))
    return out


def _unequipped_both_ways(sc, seed: int, key: tuple) -> list:
    from pncag_fdm.evaluation.metrics import summary_row
    from pncag_fdm.studies import compiled

    a = summary_row(run(sc, model="point-mass", avoidance="none", sensor="radar", seed=seed, spawn_key=key))
    b = compiled.fly(sc, "none", seed=seed, spawn_key=key, sensor="radar")
    return _rows_agree(a, b)


@pytest.mark.parametrize("law", ["2d", "3d"])
@pytest.mark.parametrize("seed", [21, 22, 23])
def test_the_unequipped_flight_on_radar_is_the_scalar_row(law, seed):
    """The baseline kernel's unequipped flight with the compiled radar source: the scalar row, the alerting
    figures included (tracks, first track, time tracked, the track's errors at the closest approach)."""
    sc = _scenario(law, seed)
    assert _unequipped_both_ways(sc, 3, (seed,)) == []


@pytest.mark.parametrize("name", ["paper-2d-case1", "paper-3d-case1-fig16", "paper-2d-case3"])
def test_the_unequipped_flight_on_radar_flies_the_shipped_intruders(name):
    """Straight and turning intruders of the shipped cases, on their own radar defaults."""
    sc = load_scenario(name)
    assert _unequipped_both_ways(sc, 5, ()) == []


@pytest.mark.slow
@pytest.mark.parametrize("law", ["2d", "3d"])
def test_many_unequipped_flights_on_radar_are_the_scalar_rows(law):
    """60 MIT LL encounters per dimension (seed 2000 onward): the same rows both ways."""
    bad = [seed for seed in range(60) if _unequipped_both_ways(_scenario(law, 2000 + seed), seed, (seed, 1))]
    assert bad == []


# ------------------------------------------------------------------------ the laws on radar, compiled
def _equipped_both_ways(sc, seed: int, key: tuple, law: str = "pncag", sensor: str = "radar") -> list:
    from pncag_fdm.evaluation.metrics import summary_row
    from pncag_fdm.studies import compiled

    a = summary_row(run(sc, model="point-mass", avoidance=law, sensor=sensor, seed=seed, spawn_key=key))
    b = compiled.fly(sc, law, seed=seed, spawn_key=key, sensor=sensor)
    return _rows_agree(a, b)


#: the campaign defaults' law: the well-clear region with its margin, a bounded command, 20 Hz
CAMPAIGN_2D = {"region": "do365", "region_margin": 0.2, "max_accel_mps2": 20.0, "rate_hz": 20.0}


@pytest.mark.parametrize("guidance", [{}, CAMPAIGN_2D], ids=["paper-region", "well-clear-region"])
@pytest.mark.parametrize("seed", [31, 32, 33])
def test_the_2d_law_on_radar_is_the_scalar_row(guidance, seed):
    """The 2D kernel on the compiled radar source with the uncertainty-aware law (aware.step_2d): the scalar
    row, the alerting figures included."""
    sc = _scenario("2d", seed, guidance=guidance)
    assert _equipped_both_ways(sc, seed, (seed, 2)) == []


@pytest.mark.parametrize(
    "uncertainty, radar",
    [
        ({"mode": "off"}, {}),  # the paper's law on tracks: no gate, no growth, the paper's side rule
        ({"one_sided": False, "release_s": 0.0}, {}),
        ({"persistence_s": 0.0, "maturity_updates": 0, "max_inflation_m": 200.0}, {}),
        ({"urgent_time_s": 200.0, "inflation_horizon_s": 5.0}, {}),
        # a radar that misses half its scans: tracks lost and started again, the threat coasted
        ({}, {"detection_probability": 0.5}),
        ({"mode": "off"}, {"detection_probability": 0.4, "max_range_m": 6000.0}),
        # the tracks' look-ahead and urgency counted to the predicted loss
        ({"lookahead_to": "loss", "lookahead_s": 25.0, "side_z_score": 0.0}, {}),
        # a latched side reversed when the miss lies on the other side (a low threshold, so that it does)
        ({"reversal": True, "reversal_z_score": 0.0, "side_z_score": 3.0}, {}),
        # far conflicts counted on the estimate alone (a short look-ahead, so that the far one matters)
        ({"lookahead_s": 20.0, "far_lookahead_s": 120.0}, {}),
    ],
    ids=["off", "two-sided", "no-gates", "urgent", "coasting", "off-coasting", "to-loss", "reversal", "far"],
)
def test_each_option_of_the_law_on_tracks_is_the_scalar_row(uncertainty, radar):
    bad = []
    for seed in (41, 42, 43):
        sc = _scenario("2d", seed, guidance=CAMPAIGN_2D, uncertainty=uncertainty, radar=radar)
        bad += _equipped_both_ways(sc, seed, (seed,))
    assert bad == []


def test_the_coasting_cases_coast_a_threat():
    """The radar that misses half its scans reaches the law's coast: in one of those flights the law avoids
    at an update where the intruder has no track (its threat's last estimate carried forward)."""
    from pncag_fdm.guidance.types import Mode

    def coasts(seed: int) -> bool:
        sc = _scenario("2d", seed, guidance=CAMPAIGN_2D, radar={"detection_probability": 0.5})
        c = run(sc, model="point-mass", avoidance="pncag", sensor="radar", seed=seed, spawn_key=(seed,)).columns
        return bool(np.any((c["mode"] == Mode.AVOIDANCE) & (c["int0_track"] < 0)))

    assert any(coasts(seed) for seed in (41, 42, 43))


#: the 3D campaign defaults' law: the well-clear region, 20 Hz
CAMPAIGN_3D = {"region": "do365", "region_margin": 0.2, "rate_hz": 20.0}


@pytest.mark.parametrize(
    "law, guidance, avoidance",
    [("3d", {}, "pncag"), ("3d", CAMPAIGN_3D, "pncag"), ("2d", CAMPAIGN_2D, "mvp"), ("3d", CAMPAIGN_3D, "mvp")],
    ids=["3d-paper-region", "3d-well-clear-region", "mvp-2d", "mvp-3d"],
)
def test_the_3d_law_and_mvp_on_radar_are_the_scalar_rows(law, guidance, avoidance):
    """The baseline kernel on the compiled radar source: the 3D law (aware.step_pncag on the latched
    cylinder) and MVP (aware.step_mvp, its zones grown by the track's error) against the scalar rows."""
    bad = []
    for seed in (51, 52, 53):
        bad += _equipped_both_ways(_scenario(law, seed, guidance=guidance), seed, (seed, 3), avoidance)
    assert bad == []


@pytest.mark.parametrize(
    "law, avoidance, uncertainty, radar, mvp",
    [
        ("3d", "pncag", {"mode": "off"}, {"detection_probability": 0.5}, {}),
        ("3d", "pncag", {"persistence_s": 0.0, "release_s": 0.0}, {}, {}),
        ("2d", "mvp", {"mode": "off"}, {"detection_probability": 0.5}, {}),
        ("3d", "mvp", {}, {"detection_probability": 0.5}, {"directions": "both", "resume": "route"}),
        ("2d", "mvp", {"max_inflation_m": 300.0}, {}, {"speed": False, "lookahead_s": 90.0}),
        ("3d", "pncag", {"lookahead_to": "loss", "lookahead_s": 25.0}, {}, {}),
        ("3d", "pncag", {"lookahead_s": 20.0, "far_lookahead_s": 120.0}, {}, {}),
    ],
    ids=[
        "3d-off-coasting",
        "3d-no-gates",
        "mvp-off-coasting",
        "mvp-both-coasting",
        "mvp-heading-only",
        "3d-to-loss",
        "3d-far",
    ],  # fmt: skip
)
def test_each_option_of_the_baseline_laws_on_tracks_is_the_scalar_row(law, avoidance, uncertainty, radar, mvp):
    bad = []
    for seed in (61, 62):
        sc = _scenario(law, seed, guidance=CAMPAIGN_3D if law == "3d" else CAMPAIGN_2D, uncertainty=uncertainty,
                       radar=radar)  # fmt: skip
        if mvp:
            sc = dataclasses.replace(sc, mvp=dataclasses.replace(sc.mvp, **mvp))
        bad += _equipped_both_ways(sc, seed, (seed,), avoidance)
    assert bad == []


# ---------------------------------------------------------------------------- ADS-B, compiled
def _adsb(sc, adsb: dict | None = None):
    return dataclasses.replace(sc, sensors=sensor_suite_from_mapping({"source": "adsb", "adsb": adsb or {}},
                                                                      where="<test>"))  # fmt: skip


@pytest.mark.parametrize("law", ["2d", "3d"])
@pytest.mark.parametrize(
    "adsb", [{}, {"dropout_probability": 0.6, "latency_s": 0.7, "update_rate_hz": 2.0, "nacp": 6}],
    ids=["defaults", "dropouts-latency"],
)  # fmt: skip
def test_the_compiled_adsb_source_gives_the_same_estimates(law, adsb):
    """The ADS-B receiver (its schedule, dropouts, noise from the run's ``adsb`` stream, the delivery
    latency) and its tracks (the tracker's Kalman filter, deletion, one slot by address) compiled, against
    TrackedSource, every call along a flight at 20 Hz."""
    assert _open_loop(_adsb(_scenario(law, 13), adsb), 4, "adsb") == 0


@pytest.mark.parametrize(
    "law, avoidance", [("2d", "pncag"), ("2d", "mvp"), ("2d", "none"), ("3d", "pncag"), ("3d", "mvp"), ("3d", "none")]
)
def test_the_laws_on_adsb_are_the_scalar_rows(law, avoidance):
    sc = _adsb(_scenario(law, 71, guidance=CAMPAIGN_3D if law == "3d" else CAMPAIGN_2D), {"dropout_probability": 0.2})
    assert _equipped_both_ways(sc, 71, (71,), avoidance, "adsb") == []


# ------------------------------------------------------------------------ radar and ADS-B, compiled
def _fused(sc, adsb: dict | None = None, cooperative: bool = True):
    sc = dataclasses.replace(sc, sensors=sensor_suite_from_mapping({"source": "radar+adsb", "adsb": adsb or {}},
                                                                    where="<test>"))  # fmt: skip
    if not cooperative:
        sc = dataclasses.replace(sc, intruders=(dataclasses.replace(sc.intruders[0], cooperative=False),))
    return sc


#: an ADS-B receiver that loses most reports: its track goes stale and the radar's is chosen
_SPARSE_ADSB = {"dropout_probability": 0.9, "update_rate_hz": 0.5}


@pytest.mark.parametrize("law", ["2d", "3d"])
@pytest.mark.parametrize(
    "adsb, tracker, cooperative, reported",
    [
        ({}, {}, True, {("adsb",)}),
        (_SPARSE_ADSB, {}, True, {("adsb",), ("radar",)}),
        ({}, {"gate_probability": 0.3}, True, {("adsb",), ("adsb", "radar")}),
        ({}, {}, False, {("radar",)}),
        ({"latency_s": 0.7}, {"motion_model": "cv", "bias_handling": "inflate"}, True, {("adsb",)}),
    ],
    ids=["defaults", "stale-adsb", "unassociated", "non-cooperative", "latency-cv"],
)  # fmt: skip
def test_the_compiled_radar_and_adsb_source_gives_the_same_estimates(law, adsb, tracker, cooperative, reported):
    """Both sensors (each from its own stream), both kinds of track, the track-to-track choice (the ADS-B
    track while fresh, the radar's when it is stale, both when the gate does not pair them): every call along
    a flight at 20 Hz the same as TrackedSource's. ``reported``: sources of the tracks the scalar tracker
    reports that the flight must show (so each case reaches the branch it is named for)."""
    from pncag_fdm.sim.sources import information_source as source

    sc = _fused(_scenario(law, 13, tracker=tracker), adsb, cooperative)
    ref = source(sc, "radar+adsb", RunSeeds(4))
    seen = set()
    for k in range(int(sc.duration_s * 20) + 1):
        t = k * 0.05
        ref(t, AircraftState((0.0, 120.0 * t, 3000.0), (0.0, 120.0, 0.0)))
        seen.add(tuple(sorted(set(e.source for e in ref.tracker.estimates(t)))))
    assert reported <= seen
    assert _open_loop(sc, 4, "radar+adsb") == 0


@pytest.mark.parametrize(
    "law, avoidance", [("2d", "pncag"), ("2d", "mvp"), ("3d", "pncag"), ("3d", "mvp"), ("3d", "none")]
)
def test_the_laws_on_radar_and_adsb_are_the_scalar_rows(law, avoidance):
    sc = _fused(_scenario(law, 72, guidance=CAMPAIGN_3D if law == "3d" else CAMPAIGN_2D), _SPARSE_ADSB)
    assert _equipped_both_ways(sc, 72, (72,), avoidance, "radar+adsb") == []


@pytest.mark.parametrize("name", ["paper-2d-case1", "paper-2d-case3", "paper-3d-case1-fig16"])
@pytest.mark.parametrize("avoidance", ["pncag", "mvp"])
def test_the_laws_on_radar_fly_the_shipped_intruders(name, avoidance):
    """Straight and turning intruders of the shipped cases, on their own radar defaults."""
    assert _equipped_both_ways(load_scenario(name), 5, (), avoidance) == []


@pytest.mark.slow
@pytest.mark.parametrize(
    "law, avoidance, guidance",
    [
        ("2d", "pncag", CAMPAIGN_2D),
        ("3d", "pncag", CAMPAIGN_3D),
        ("2d", "mvp", CAMPAIGN_2D),
        ("3d", "mvp", CAMPAIGN_3D),
    ],
    ids=["2d", "3d", "mvp-2d", "mvp-3d"],
)
def test_many_flights_of_the_laws_on_tracks_are_the_scalar_rows(law, avoidance, guidance):
    """20 MIT LL encounters per law on radar, 6 on ADS-B and 6 on both (seed 3000 onward): the same rows both ways
    (outside the suite a campaign of 200 and the README's earlier 1,000 on radar were compared in full)."""
    bad = [s for s in range(20)
           if _equipped_both_ways(_scenario(law, 3000 + s, guidance=guidance), s, (s,), avoidance)]  # fmt: skip
    bad += [
        s
        for s in range(6)
        if _equipped_both_ways(_adsb(_scenario(law, 3100 + s, guidance=guidance)), s, (s,), avoidance, "adsb")
    ]
    for s in range(6):
        sc = _fused(_scenario(law, 3200 + s, guidance=guidance), _SPARSE_ADSB if s % 2 else None)
        bad += [s] if _equipped_both_ways(sc, s, (s,), avoidance, "radar+adsb") else []
    assert bad == []


@pytest.mark.parametrize(
    "source, sensors",
    [
        ("radar", {}),
        ("adsb", {"adsb": {"latency_s": 0.7, "update_rate_hz": 2.0, "dropout_probability": 0.3}}),
        ("radar+adsb", {"radar": {"update_rate_hz": 0.7}, "adsb": {"latency_s": 0.3}}),
    ],
)
def test_a_quiet_update_is_the_carry_alone(source, sensors):
    """The kernels skip the source's step where :func:`source_quiet` says it would do nothing but carry its
    estimates. Along a flight, at every update, the step and the carry on copies of the source's state: where
    quiet, the same state after (no draw, no scan, no report, no refresh) and the same estimates; where not,
    the step changes the state or draws. Quiet updates are most of them (20 Hz against 0.7-2 Hz reports)."""
    from pncag_fdm.studies.compiled.tracked import MAX_SLOTS, carry_estimates, source_quiet, source_step

    sc = _scenario("2d", 3)
    sc = dataclasses.replace(sc, sensors=sensor_suite_from_mapping({"source": source, **sensors}, where="<test>"))
    src = CompiledRadarSource(sc, sc.sensors, sc.tracker, RunSeeds(2))
    own0, intr = sc.ownship, sc.intruders[0]
    quiet = tracked = 0
    for k in range(int(sc.duration_s * 20) + 1):
        t = k * 0.05
        own_p = np.array([0.0, own0.speed_mps * t, own0.position_m[2]])
        own_v = np.array([0.0, own0.speed_mps, 0.0])
        s = intr.state_at(t)
        ip, iv = np.array(s.position_m, float), np.array(s.velocity_mps, float)
        arrays, rngs = src.arrays()[:-1], src.arrays()[-1]
        copies = [a.copy() for a in arrays]
        draws = tuple(g.bit_generator.state for g in rngs)
        seen_step, seen_carry = np.zeros((MAX_SLOTS, 45)), np.zeros((MAX_SLOTS, 45))
        is_quiet = source_quiet(arrays[0], arrays[1], arrays[8], t)
        n_carry = carry_estimates(copies[1], copies[10], seen_carry, t, True)
        n_step = source_step(*arrays, rngs, t, own_p, own_v, ip, iv, seen_step, True)
        changed = any(not np.array_equal(a, c, equal_nan=True) for a, c in zip(arrays, copies, strict=True))
        drew = tuple(g.bit_generator.state for g in rngs) != draws
        if is_quiet:
            quiet += 1
            assert not changed and not drew, t
            assert n_carry == n_step and np.array_equal(seen_carry[:n_step], seen_step[:n_step]), t
        else:
            assert changed or drew, t
        tracked += bool(n_step and seen_step[:n_step, 0].any())
    updates = int(sc.duration_s * 20) + 1
    assert quiet > 0.7 * updates and tracked > 0.5 * updates, (quiet, tracked)


def test_the_carry_without_covariances_carries_the_rest_alike():
    """The unequipped flight's source carries its estimates without their covariances (no law reads them, its
    evaluation associates by position): the same positions, velocities, update counts and ages as the full
    carry, each slot's covariance entries as they were."""
    from pncag_fdm.studies.compiled.tracked import MAX_SLOTS, R_BASE_T, R_NBASE, carry_estimates

    sc = _scenario("3d", 4)
    src = CompiledRadarSource(sc, sensor_suite_from_mapping({"source": "radar"}, where="<test>"), sc.tracker,
                              RunSeeds(3))  # fmt: skip
    t = np.arange(0.0, sc.duration_s, 0.05)
    own0 = sc.ownship
    own_p = np.column_stack([np.zeros_like(t), own0.speed_mps * t, np.full_like(t, own0.position_m[2])])
    own_v = np.tile([0.0, own0.speed_mps, 0.0], (t.size, 1))
    src.along(t[: t.size // 2], own_p[: t.size // 2], own_v[: t.size // 2])  # a state with tracks
    arrays = src.arrays()
    run, base = arrays[1], arrays[10]
    assert run[R_NBASE] > 0
    rng = np.random.default_rng(5)
    carried = 0
    for dt in (0.0, 0.05, 0.4, 0.95):
        full = rng.normal(size=(MAX_SLOTS, 45))
        lean = full.copy()
        before = full.copy()
        when = run[R_BASE_T] + dt
        n_full = carry_estimates(run, base, full, when, True)
        n_lean = carry_estimates(run, base, lean, when, False)
        assert n_full == n_lean
        rest = np.r_[0:7, 43:45]
        assert np.array_equal(full[:n_full, rest], lean[:n_lean, rest])
        assert np.array_equal(lean[:, 7:43], before[:, 7:43])
        carried += int(np.count_nonzero(full[:n_full, 0]))
        if dt > 0.0:  # the full carry moved the covariance of each estimate it carried
            present = full[:n_full, 0] != 0.0
            assert not np.array_equal(full[:n_full][present, 7:43], before[:n_full][present, 7:43])
    assert carried > 0
