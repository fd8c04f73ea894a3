"""LocalFrame: aeqd horizontal, geodetic height, velocity and heading maps."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pyproj import Geod

from pncag_fdm.core.geodesy import LocalFrame

FRAME = LocalFrame(37.0, 127.0)
GEOD = Geod(ellps="WGS84")


def test_round_trip_to_the_millimetre():
    rng = np.random.default_rng(1)
    x = rng.uniform(-100e3, 100e3, 200)
    y = rng.uniform(-100e3, 100e3, 200)
    z = rng.uniform(0.0, 8000.0, 200)
    lat, lon, h = FRAME.to_geodetic(x, y, z)
    x2, y2, z2 = FRAME.to_local(lat, lon, h)
    assert np.max(np.abs(x2 - x)) < 1e-3
    assert np.max(np.abs(y2 - y)) < 1e-3
    assert np.array_equal(z2, z)
    lat0, lon0, h0 = FRAME.to_geodetic(0.0, 0.0, 5490.0)
    assert (lat0, lon0, h0) == pytest.approx((math.radians(37.0), math.radians(127.0), 5490.0), abs=1e-12)


@pytest.mark.parametrize("r_km", [1.0, 10.0, 74.03, 100.0])
def test_distances_match_the_geodesic(r_km):
    """Point-to-point distances within 0.1 % of the WGS84 geodesic out to 100 km."""
    rng = np.random.default_rng(int(r_km * 100))
    ang = rng.uniform(0, 2 * math.pi, (50, 2))
    rad = rng.uniform(0, r_km * 1e3, (50, 2))
    x, y = rad * np.cos(ang), rad * np.sin(ang)
    lat, lon, _ = FRAME.to_geodetic(x.ravel(), y.ravel(), np.zeros(x.size))
    lat, lon = lat.reshape(x.shape), lon.reshape(x.shape)
    _, _, d_geo = GEOD.inv(np.degrees(lon[:, 0]), np.degrees(lat[:, 0]), np.degrees(lon[:, 1]), np.degrees(lat[:, 1]))
    d_loc = np.hypot(x[:, 0] - x[:, 1], y[:, 0] - y[:, 1])
    ok = d_geo > 100.0
    assert np.max(np.abs(d_loc[ok] - d_geo[ok]) / d_geo[ok]) < 1e-3


@pytest.mark.parametrize("point", [(0.0, 0.0), (50e3, 60e3), (-70e3, 20e3)])
def test_velocity_is_the_derivative_of_position(point):
    """A NED velocity mapped to ENU equals the finite difference of projected positions."""
    lat, lon, _ = FRAME.to_geodetic(point[0], point[1], 5000.0)
    v_ned = (120.0, -45.0, 3.0)
    dt = 0.01
    # move along the geodesic for dt: north/east metric steps on the ellipsoid
    az = math.degrees(math.atan2(v_ned[1], v_ned[0]))
    dist = math.hypot(v_ned[0], v_ned[1]) * dt
    lon1, lat1, _ = GEOD.fwd(math.degrees(lon), math.degrees(lat), az, dist)
    x0, y0, z0 = FRAME.to_local(lat, lon, 5000.0)
    x1, y1, z1 = FRAME.to_local(math.radians(lat1), math.radians(lon1), 5000.0 - v_ned[2] * dt)
    v_fd = ((x1 - x0) / dt, (y1 - y0) / dt, (z1 - z0) / dt)
    v_map = FRAME.ned_to_enu_velocity(lat, lon, v_ned)
    # 1.2 m steps: the finite difference is exact to ~1e-6 m/s; 1e-4 m/s is roundoff headroom
    assert v_map == pytest.approx(v_fd, abs=1e-4)


def test_heading_conversion_round_trips_and_has_convergence():
    lat, lon, _ = FRAME.to_geodetic(80e3, 0.0, 0.0)
    psi = FRAME.psi_from_true_heading(lat, lon, 0.0)  # true north
    # east of the origin, true north is rotated west of grid north (northern hemisphere)
    assert math.pi / 2 < psi < math.pi / 2 + 0.02
    assert FRAME.convergence_rad(lat, lon) == pytest.approx(psi - math.pi / 2, abs=1e-9)
    for heading in (0.1, 1.0, 3.0, 5.5):
        p = FRAME.psi_from_true_heading(lat, lon, heading)
        assert FRAME.true_heading_from_psi(lat, lon, p) == pytest.approx(heading, abs=1e-9)
    v = FRAME.enu_to_geodetic_enu(lat, lon, FRAME.ned_to_enu_velocity(lat, lon, (3.0, 4.0, 5.0)))
    assert v == pytest.approx((4.0, 3.0, -5.0), abs=1e-9)


def test_bad_origin_is_rejected():
    with pytest.raises(ValueError, match="latitude"):
        LocalFrame(95.0, 0.0)


@pytest.mark.parametrize("point", [(0.0, 0.0), (0.3, -0.2), (50e3, 60e3), (-70e3, 20e3), (0.0, -100e3), (99e3, 0.0)])
def test_one_geodesic_gives_the_projection_and_its_jacobian(point):
    """local_and_jacobian (one Geod.inv) against to_local and the finite-difference jacobian.

    Positions: PROJ's aeqd is the same geodesic, to roundoff (measured 1e-9 m; 1e-6 m allowed).
    J: its transverse scale uses the sphere's reduced length; the difference from the 1 m
    central differences of :meth:`jacobian` measures 5e-9 at most (at 37, 13.5, 60 and -45 deg
    origins), the level of the differences' own noise (1e-9 m in each projected coordinate over
    2 m), so 2e-8.
    """
    lat, lon, _ = FRAME.to_geodetic(point[0], point[1], 5000.0)
    pos, j = FRAME.local_and_jacobian(lat, lon, 5000.0)
    assert pos == pytest.approx(FRAME.to_local(lat, lon, 5000.0), abs=1e-6)
    assert np.array(j) == pytest.approx(FRAME.jacobian(lat, lon), abs=2e-8)
