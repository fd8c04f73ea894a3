"""Sensor models and the [sensors] scenario keys."""

import math
import tomllib

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from pncag_fdm.core.errors import ScenarioError
from pncag_fdm.core.state import AircraftState
from pncag_fdm.core.units import DEG
from pncag_fdm.sensors import (
    SENSOR_KEYS,
    AdsbConfig,
    AdsbReceiver,
    Attitude,
    IntruderTruth,
    Radar,
    RadarConfig,
    SensorSuiteConfig,
    attitude_from_velocity,
    nacp_sigma_m,
    nacv_sigma_mps,
    sensor_suite_from_mapping,
    wrap_pi,
)
from pncag_fdm.sensors.geometry import body_to_enu, enu_to_body, line_of_sight, polar_to_enu, polar_to_enu_jacobian

OWN = AircraftState(position_m=(0.0, 0.0, 1000.0), velocity_mps=(50.0, 0.0, 0.0))


def _intruder(p, v=(0.0, 0.0, 0.0), tid=7, coop=True):
    return IntruderTruth(tid, AircraftState(position_m=tuple(p), velocity_mps=tuple(v)), coop)


# ----------------------------------------------------------------------------- accuracy figures
def test_nac_sigmas_match_reference():
    """REFERENCE.md section 4: NACp 8 -> 92.6 m 95 % (37.8 m per axis), NACp 9 -> 12.3 m."""
    assert nacp_sigma_m(8) == pytest.approx(37.8, abs=0.05)
    assert nacp_sigma_m(9) == pytest.approx(12.3, abs=0.05)
    # NACv 1 / 2 are 95 % radial bounds of 10 / 3 m/s: per-axis sigma = bound / sqrt(-2 ln 0.05)
    assert nacv_sigma_mps(1)[0] == pytest.approx(10.0 / 2.4477, rel=1e-4)
    assert nacv_sigma_mps(2)[0] == pytest.approx(3.0 / 2.4477, rel=1e-4)


def test_key_table_defaults_match_dataclass_defaults():
    cfg = sensor_suite_from_mapping({}, where="t.toml")
    assert cfg == SensorSuiteConfig()
    keys = [k.dotted for k in SENSOR_KEYS]
    assert len(keys) == len(set(keys))
    assert all(k.unit and k.doc for k in SENSOR_KEYS)
    assert RadarConfig().range_sigma_m == 21.34 and RadarConfig().azimuth_sigma_rad == pytest.approx(1.0 * DEG)


def test_mapping_from_toml_converts_degrees():
    text = """
    [sensors]
    source = "radar"
    [sensors.radar]
    azimuth_sigma_deg = 2.0
    field_of_regard_azimuth_deg = 60
    biases = false
    update_rate_hz = 2
    [sensors.adsb]
    nacp = 9
    latency_s = 0.5
    """
    cfg = sensor_suite_from_mapping(tomllib.loads(text)["sensors"], where="s.toml")
    assert cfg.source == "radar"
    assert cfg.radar.azimuth_sigma_rad == pytest.approx(2.0 * DEG)
    assert cfg.radar.field_of_regard_azimuth_rad == pytest.approx(60.0 * DEG)
    assert cfg.radar.bias_sigma == (0.0, 0.0, 0.0, 0.0)
    assert cfg.adsb.position_sigma_m[0] == pytest.approx(12.26, abs=0.01)


def test_bad_value_message_is_one_line_and_names_the_key():
    with pytest.raises(ScenarioError) as err:
        sensor_suite_from_mapping({"radar": {"range_sigma_m": -1}}, where="case.toml")
    assert str(err.value) == "case.toml: key 'sensors.radar.range_sigma_m': expected a positive number, got -1"


@pytest.mark.parametrize(
    "table, key",
    [
        ({"radar": {"range_sigma_m": 0}}, "sensors.radar.range_sigma_m"),
        ({"radar": {"azimuth_sigma_deg": float("nan")}}, "sensors.radar.azimuth_sigma_deg"),
        ({"radar": {"max_range_m": float("inf")}}, "sensors.radar.max_range_m"),
        ({"radar": {"update_rate_hz": 0.0}}, "sensors.radar.update_rate_hz"),
        ({"radar": {"update_rate_hz": -1}}, "sensors.radar.update_rate_hz"),
        ({"radar": {"detection_probability": 1.2}}, "sensors.radar.detection_probability"),
        ({"radar": {"detection_probability": -0.1}}, "sensors.radar.detection_probability"),
        ({"radar": {"false_alarm_rate": -2}}, "sensors.radar.false_alarm_rate"),
        ({"radar": {"range_bias_m": -1}}, "sensors.radar.range_bias_m"),
        ({"radar": {"field_of_regard_azimuth_deg": 200}}, "sensors.radar.field_of_regard_azimuth_deg"),
        ({"radar": {"field_of_regard_elevation_deg": 120}}, "sensors.radar.field_of_regard_elevation_deg"),
        ({"radar": {"range_sigma_m": "21"}}, "sensors.radar.range_sigma_m"),
        ({"radar": {"range_sigma_m": True}}, "sensors.radar.range_sigma_m"),
        ({"radar": {"biases": "yes"}}, "sensors.radar.biases"),
        ({"radar": {"rang_sigma_m": 3.0}}, "sensors.radar.rang_sigma_m"),
        ({"adsb": {"nacp": 12}}, "sensors.adsb.nacp"),
        ({"adsb": {"nacp": 8.0}}, "sensors.adsb.nacp"),
        ({"adsb": {"nacv": 0}}, "sensors.adsb.nacv"),
        ({"adsb": {"latency_s": -0.1}}, "sensors.adsb.latency_s"),
        ({"adsb": {"dropout_probability": 2}}, "sensors.adsb.dropout_probability"),
        ({"source": "sonar"}, "sensors.source"),
        ({"lidar": {}}, "sensors.lidar"),
        ({"radar": 3}, "sensors.radar"),
    ],
)
def test_bad_values_raise_scenario_error(table, key):
    with pytest.raises(ScenarioError, match=f"^f.toml: key '{key}'") as err:
        sensor_suite_from_mapping(table, where="f.toml")
    assert "\n" not in str(err.value)


def test_dataclass_validation_raises_value_error():
    with pytest.raises(ValueError, match="range_sigma_m"):
        RadarConfig(range_sigma_m=-1.0)
    with pytest.raises(ValueError, match="detection_probability"):
        RadarConfig(detection_probability=1.5)
    with pytest.raises(ValueError, match="nacp"):
        AdsbConfig(nacp=0)
    with pytest.raises(ValueError, match="source"):
        SensorSuiteConfig(source="x")


# ----------------------------------------------------------------------------- geometry
@given(st.floats(-1e4, 1e4, allow_nan=False))
def test_wrap_pi_range_and_congruence(a):
    w = wrap_pi(a)
    assert -math.pi < w <= math.pi
    assert math.isclose(math.cos(w), math.cos(a), abs_tol=1e-9)
    assert math.isclose(math.sin(w), math.sin(a), abs_tol=1e-9)
    assert wrap_pi(np.array([a]))[0] == pytest.approx(w, abs=1e-9)


@given(
    st.floats(-math.pi, math.pi), st.floats(-1.5, 1.5), st.floats(-math.pi, math.pi),
)  # fmt: skip
def test_body_axes_orthonormal_and_forward(psi, theta, phi):
    c = body_to_enu(Attitude(psi, theta, phi))
    assert np.allclose(c.T @ c, np.eye(3), atol=1e-12) and np.linalg.det(c) == pytest.approx(1.0)
    fwd = c[:, 0]
    assert fwd == pytest.approx([math.cos(theta) * math.cos(psi), math.cos(theta) * math.sin(psi), math.sin(theta)])


@given(
    st.floats(-math.pi, math.pi), st.floats(-1.5, 1.5), st.floats(-math.pi, math.pi),
    st.lists(st.floats(-1e5, 1e5), min_size=3, max_size=3),
)  # fmt: skip
def test_enu_to_body_is_the_transposed_body_axes(psi, theta, phi, d):
    """The field of regard's rotation on floats against the direction cosine matrix's transpose (1e-9 m
    relative to the vector's size: the two differ in the order of their sums only)."""
    want = body_to_enu(Attitude(psi, theta, phi)).T @ np.asarray(d)
    got = enu_to_body(psi, theta, phi, *d)
    assert np.allclose(got, want, rtol=0.0, atol=1e-9 * max(1.0, float(np.linalg.norm(d))))


def test_polar_conversion_round_trip_and_jacobian():
    r, az, el = 3000.0, 2.5, 0.1
    p = polar_to_enu(r, az, el)
    rr, aa, ee, _ = line_of_sight(p)
    assert (rr, aa, ee) == pytest.approx((r, az, el))
    jac = polar_to_enu_jacobian(r, az, el)
    eps = np.array([1e-3, 1e-7, 1e-7])
    num = np.column_stack(
        [(polar_to_enu(*(np.array([r, az, el]) + np.eye(3)[k] * eps[k])) - p) / eps[k] for k in range(3)]
    )
    assert np.allclose(num, jac, rtol=1e-4, atol=1e-3)


# ----------------------------------------------------------------------------- radar
def _quiet(**kw):
    base = dict(range_sigma_m=1e-9, azimuth_sigma_rad=1e-12, elevation_sigma_rad=1e-12,
                range_rate_sigma_mps=1e-9, biases=False, detection_probability=1.0)  # fmt: skip
    base.update(kw)
    return RadarConfig(**base)


def test_radar_angles_are_local_level_enu():
    """Intruder due north: azimuth +90 deg (from east toward north); 100 m above at 1000 m: el = atan(0.1)."""
    radar = Radar(_quiet(field_of_regard_azimuth_rad=math.pi), np.random.default_rng(0))
    scan = radar.scan(0.0, OWN, [_intruder((0.0, 1000.0, 1100.0), (0.0, -10.0, 0.0))])
    (d,) = scan.detections
    assert d.azimuth_rad == pytest.approx(math.pi / 2)
    assert d.elevation_rad == pytest.approx(math.atan(0.1))
    assert d.range_m == pytest.approx(math.hypot(1000.0, 100.0))
    # range rate: d . (v_i - v_o) / r with v_i - v_o = (-50, -10, 0)
    assert d.range_rate_mps == pytest.approx(-10.0 * 1000.0 / math.hypot(1000.0, 100.0))
    assert d.truth_id == 7 and scan.ownship_position_m == OWN.position_m


def test_field_of_regard_and_max_range():
    radar = Radar(_quiet(), np.random.default_rng(0))  # +-110 deg az, +-15 deg el, 15 km
    cases = {
        1: ((3000.0, 0.0, 1000.0), True),  # ahead
        2: ((-3000.0, 0.0, 1000.0), False),  # behind
        3: ((3000.0 * math.cos(1.8), 3000.0 * math.sin(1.8), 1000.0), True),  # 103 deg left
        4: ((3000.0, 0.0, 1000.0 + 3000.0 * math.tan(20 * DEG)), False),  # 20 deg above
        5: ((16000.0, 0.0, 1000.0), False),  # beyond 15 km
    }
    scan = radar.scan(0.0, OWN, [_intruder(p, tid=k) for k, (p, _) in cases.items()])
    seen = {d.truth_id for d in scan.detections}
    assert seen == {k for k, (_, vis) in cases.items() if vis}


def test_field_of_regard_follows_attitude_or_velocity():
    radar = Radar(_quiet(), np.random.default_rng(0))
    north = _intruder((0.0, 3000.0, 1000.0))
    assert len(radar.scan(0.0, OWN, [north], force=True).detections) == 1  # 90 deg left of east: inside
    heading_south = Attitude(heading_rad=-math.pi / 2)
    assert radar.scan(0.0, OWN, [north], heading_south, force=True).detections == ()  # behind
    own_south = AircraftState(position_m=OWN.position_m, velocity_mps=(0.0, -50.0, 0.0))
    assert radar.scan(0.0, own_south, [north], force=True).detections == ()  # heading from velocity
    pitched_up = Attitude(heading_rad=math.pi / 2, pitch_rad=20 * DEG)
    assert radar.scan(0.0, OWN, [north], pitched_up, force=True).detections == ()  # 20 deg below the nose
    assert attitude_from_velocity((0.0, 50.0, 50.0)).pitch_rad == pytest.approx(math.pi / 4)


def test_update_rate_schedule():
    radar = Radar(_quiet(update_rate_hz=1.0), np.random.default_rng(0))
    times = [t for t in np.arange(0.0, 5.0, 0.1) if radar.scan(float(t), OWN, [_intruder((3000, 0, 1000))])]
    assert times == pytest.approx([0.0, 1.0, 2.0, 3.0, 4.0])


def test_detection_probability_false_alarms_and_noise_statistics():
    n = 2000
    cfg = RadarConfig(detection_probability=0.8, false_alarm_rate=1.5, biases=False)
    radar = Radar(cfg, np.random.default_rng(3))
    truth = _intruder((5000.0, 0.0, 1000.0))
    hits, fas, rng_err = 0, [], []
    for k in range(n):
        scan = radar.scan(float(k), OWN, [truth])
        true = [d for d in scan.detections if d.truth_id == 7]
        hits += len(true)
        rng_err += [d.range_m - 5000.0 for d in true]
        fa = [d for d in scan.detections if d.truth_id is None]
        fas.append(len(fa))
        for d in fa:
            assert 0.0 <= d.range_m <= cfg.max_range_m
            assert abs(wrap_pi(d.azimuth_rad)) <= 110 * DEG + 1e-9  # ownship heading east, level
            assert abs(d.elevation_rad) <= 15 * DEG + 1e-9
    # binomial / Poisson / Gaussian sampling tolerances at 4.5 sigma
    assert abs(hits / n - 0.8) < 4.5 * math.sqrt(0.8 * 0.2 / n)
    assert abs(np.mean(fas) - 1.5) < 4.5 * math.sqrt(1.5 / n)
    s = np.std(rng_err)
    assert abs(s - 21.34) < 4.5 * 21.34 / math.sqrt(2 * hits)
    assert abs(np.mean(rng_err)) < 4.5 * 21.34 / math.sqrt(hits)


def test_bias_drawn_once_per_run_with_the_configured_sigma():
    cfg = RadarConfig()
    radar = Radar(cfg, np.random.default_rng(5))
    draws = np.array([Radar(cfg, np.random.default_rng(s)).bias for s in range(800)])
    sd = draws.std(axis=0)
    expect = np.array(cfg.bias_sigma)
    assert np.all(np.abs(sd / expect - 1.0) < 4.5 / math.sqrt(2 * 800))
    assert Radar(RadarConfig(biases=False), np.random.default_rng(1)).bias == (0.0, 0.0, 0.0, 0.0)
    # the bias shows in the measurements: mean range error over many scans equals the drawn bias
    errs = [radar.scan(float(k), OWN, [_intruder((5000.0, 0.0, 1000.0))], force=True) for k in range(400)]
    m = np.mean([s.detections[0].range_m - 5000.0 for s in errs if s.detections])
    assert m == pytest.approx(radar.bias[0], abs=4.5 * 21.34 / math.sqrt(300))


def test_same_seed_same_scans():
    def run(seed):
        radar = Radar(RadarConfig(false_alarm_rate=1.0), np.random.default_rng(seed))
        return [radar.scan(float(k), OWN, [_intruder((4000.0, 0.0, 1000.0))]) for k in range(5)]

    assert run(11) == run(11)
    assert run(11) != run(12)


# ----------------------------------------------------------------------------- ADS-B
def test_adsb_latency_identity_dropouts_and_noise():
    cfg = AdsbConfig(latency_s=0.5, dropout_probability=0.3, nacp=8, nacv=2)
    rx = AdsbReceiver(cfg, np.random.default_rng(2))
    coop = _intruder((4000.0, 100.0, 1200.0), (-30.0, 0.0, 0.0), tid=0xABC)
    silent = _intruder((3000.0, 0.0, 1000.0), tid=5, coop=False)
    reps, n = [], 3000
    for k in range(n):
        got = rx.receive(float(k), [coop, silent])
        assert all(r.received_s == r.t_s + 0.5 and r.t_s == k - 1 for r in got)
        reps += got
    assert {r.truth_id for r in reps} == {0xABC}
    assert abs(len(reps) / n - 0.7) < 4.5 * math.sqrt(0.21 / n)
    e = np.array([np.subtract(r.position_m, coop.state.position_m) for r in reps])
    ev = np.array([np.subtract(r.velocity_mps, coop.state.velocity_mps) for r in reps])
    m = len(reps)
    assert abs(e[:, 0].std() / nacp_sigma_m(8) - 1) < 4.5 / math.sqrt(2 * m)
    assert abs(e[:, 2].std() / cfg.altitude_sigma_m - 1) < 4.5 / math.sqrt(2 * m)
    assert abs(ev[:, 1].std() / nacv_sigma_mps(2)[0] - 1) < 4.5 / math.sqrt(2 * m)


def test_build_sensors_follows_the_source():
    from pncag_fdm.sensors import build_sensors

    rng = np.random.default_rng(0)
    for source, want in [("radar", (True, False)), ("adsb", (False, True)), ("radar+adsb", (True, True)),
                         ("truth", (False, False))]:  # fmt: skip
        radar, adsb = build_sensors(SensorSuiteConfig(source=source), rng)
        assert (radar is not None, adsb is not None) == want
    off = SensorSuiteConfig(radar=RadarConfig(enabled=False))
    assert build_sensors(off, rng)[0] is None
