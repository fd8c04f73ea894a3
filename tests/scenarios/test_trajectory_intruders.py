"""Intruders that fly a given time history: the motion, the CSV file form, and encounters on both models."""

import math
from pathlib import Path

import numpy as np
import pytest

from pncag_fdm.core.errors import ScenarioError
from pncag_fdm.evaluation.metrics import summarize
from pncag_fdm.scenarios.intruders import Intruder, TrajectoryIntruder
from pncag_fdm.scenarios.loader import load_scenario
from pncag_fdm.sim.loop import run


def test_integrated_rates_follow_the_steady_turn():
    """A constant 3 deg/s turn integrated in 20 Simpson steps a second agrees with the exact arc to 1 um."""
    w = math.radians(3.0)
    tr = TrajectoryIntruder.from_rates("a", (0.0, 0.0, 1000.0), 100.0, 0.3, 0.0, np.arange(0.0, 61.0), 0.0, 0.0, w)
    exact = Intruder("b", (0.0, 0.0, 1000.0), 100.0, 0.3, 0.0, turn_rate_rad_s=w)
    for t in (0.0, 7.5, 30.0, 60.0):
        a, b = tr.state_at(t), exact.state_at(t)
        assert math.dist(a.position_m, b.position_m) < 1e-6
        assert math.dist(a.velocity_mps, b.velocity_mps) < 1e-6


def test_speed_and_climb_rates():
    tr = TrajectoryIntruder.from_rates("a", (0.0, 0.0, 0.0), 50.0, 0.0, 0.0, [0.0, 10.0], 1.0, 3.0, 0.0)
    s = tr.state_at(10.0)
    assert math.hypot(*s.velocity_mps) == pytest.approx(60.0, rel=1e-12)
    assert s.position_m[2] == pytest.approx(30.0, rel=1e-12) and s.velocity_mps[2] == 3.0
    assert s.position_m[0] == pytest.approx(
        np.trapezoid([math.sqrt((50 + t) ** 2 - 9) for t in np.linspace(0, 10, 20001)], dx=10 / 20000), rel=1e-7
    )


@pytest.mark.parametrize("times", [[0.0], [], [[0.0, 1.0]]])
def test_integrated_rates_need_one_interval(times):
    """Controls act over intervals: fewer than two times is refused by name, not by the table's constructor."""
    with pytest.raises(ValueError, match="from_rates needs at least two times"):
        TrajectoryIntruder.from_rates("a", (0.0, 0.0, 0.0), 50.0, 0.0, 0.0, times, 0.0, 0.0, 0.0)


def test_table_with_velocities_is_met_at_its_nodes_and_extrapolated_straight():
    t = (0.0, 10.0, 20.0)
    p = ((0.0, 0.0, 100.0), (1000.0, 100.0, 100.0), (2000.0, 400.0, 120.0))
    v = ((100.0, 0.0, 0.0), (100.0, 20.0, 1.0), (100.0, 40.0, 2.0))
    tr = TrajectoryIntruder("x", t, p, v)
    for k in range(3):
        s = tr.state_at(t[k])
        assert np.allclose(s.position_m, p[k], atol=1e-9) and np.allclose(s.velocity_mps, v[k], atol=1e-9)
    late = tr.state_at(25.0)
    assert np.allclose(late.position_m, np.add(p[2], np.multiply(v[2], 5.0)))
    assert tr.position_m == p[0]
    pos, vel = tr.track(np.array([0.0, 10.0, 25.0]))
    assert pos.shape == (3, 3) and np.allclose(vel[2], v[2])


@pytest.mark.parametrize(
    ("times", "match"),
    [((0.0,), "at least two"), ((0.0, 0.0), "increase strictly"), ((0.0, math.nan), "finite")],
)
def test_bad_tables_are_refused(times, match):
    with pytest.raises(ValueError, match=match):
        TrajectoryIntruder("x", times, tuple((0.0, 0.0, 0.0) for _ in times))


def _scenario(tmp_path, csv_text: str, extra: str = "") -> str:
    (tmp_path / "track.csv").write_text(csv_text)
    base = load_scenario("trajectory-intruder-3d").path
    text = Path(base).read_text()
    text = text.replace('trajectory_csv = "trajectory-intruder-3d.csv"', 'trajectory_csv = "track.csv"' + extra)
    path = tmp_path / "enc.toml"
    path.write_text(text)
    return str(path)


def test_geodetic_table_is_converted_to_the_local_frame(tmp_path):
    from pncag_fdm.core.geodesy import LocalFrame

    frame = LocalFrame(36.0, 127.0)
    rows = ["t_s,lat_deg,lon_deg,alt_m"]
    for t in (0.0, 60.0, 120.0):
        lat, lon, h = frame.to_geodetic(8000.0 - 80.0 * t, 14000.0, 3000.0)
        rows.append(f"{t},{math.degrees(lat)!r},{math.degrees(lon)!r},{h!r}")
    sc = load_scenario(_scenario(tmp_path, "\n".join(rows) + "\n"))
    s = sc.intruders[0].state_at(60.0)
    assert np.allclose(s.position_m, (3200.0, 14000.0, 3000.0), atol=1e-6)
    assert np.allclose(s.velocity_mps, (-80.0, 0.0, 0.0), atol=1e-6)


@pytest.mark.parametrize(
    ("csv", "extra", "match"),
    [
        ("t_s,x,y\n0,1,2\n", "", r"track.csv: key 'intruder\[0\].trajectory_csv': line 1: expected the header"),
        ("t_s,x_m,y_m,z_m\n0,0,0,0\n0,1,1,1\n", "", r"line 3: expected times increasing strictly"),
        ("t_s,x_m,y_m,z_m\n0,0,0,0\n", "", r"expected at least two rows"),
        ("t_s,x_m,y_m,z_m\n0,0,0,0\n1,a,0,0\n", "", r"line 3: expected numbers"),
        ("t_s,x_m,y_m,z_m\n0,0,0,0\n1,0,0\n", "", r"line 3: expected 4 values, got 3"),
        ("t_s,x_m,y_m,z_m\n0,0,0,0\n1,nan,0,0\n", "", r"line 3: expected finite numbers"),
        ("", "", r"the trajectory file is empty"),
        ("t_s,x_m,y_m,z_m\n0,0,0,0\n1,1,1,1\n", "\nspeed_mps = 50.0", r"key 'intruder\[0\].speed_mps': expected no"),
    ],
)
def test_bad_trajectory_files_are_one_line_errors(tmp_path, csv, extra, match):
    with pytest.raises(ScenarioError, match=match) as info:
        load_scenario(_scenario(tmp_path, csv, extra))
    assert "\n" not in str(info.value)


def test_a_missing_trajectory_file_names_the_file_and_the_key(tmp_path):
    path = _scenario(tmp_path, "t_s,x_m,y_m,z_m\n0,0,0,0\n1,1,1,1\n")
    (tmp_path / "track.csv").unlink()
    with pytest.raises(ScenarioError, match=r"track.csv: key 'intruder\[0\].trajectory_csv': cannot read"):
        load_scenario(path)


@pytest.mark.parametrize(("model", "sensor"), [("point-mass", None), ("point-mass", "radar+adsb"), ("jsbsim", None)])
def test_the_manoeuvring_intruder_is_avoided_on_both_models(model, sensor):
    """Unequipped, the table brings the intruder into the cylinder (0.34); the law keeps it out on both models,
    on truth and on tracks (the sensors observe the same table)."""
    sc = load_scenario("trajectory-intruder-3d")
    s = summarize(run(sc, model=model, sensor=sensor, seed=2))
    assert s["min_normalized_separation"] >= 0.99 and not s["nmac"] and s["reached_goal"]
    assert s["time_in_avoidance_s"] > 20.0
    if model == "point-mass" and sensor is None:
        none = summarize(run(sc, model=model, avoidance="none"))
        assert none["min_normalized_separation"] < 0.5
