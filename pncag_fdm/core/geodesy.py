"""Geodetic <-> local ENU frame of a scenario.

The local frame is x east, y north, z up with z the geodetic (WGS84 ellipsoidal)
height. The horizontal is an azimuthal equidistant projection (pyproj ``aeqd``)
about the scenario origin: distances from the origin are exact and distances
between points are kept to well under 0.1 % out to 100 km, which a tangent-plane
ENU frame cannot do for the height (it drops by ``d^2 / (2 R)``, 430 m at 74 km).

The projection's grid north differs from true north by the grid (meridian)
convergence and its scale differs slightly from 1 across the radial direction.
Velocities that JSBSim reports in the local geodetic NED frame are mapped with the
Jacobian of the projection, so that they equal the time derivative of the projected
position; headings likewise.

SI units and radians throughout.
"""

from __future__ import annotations

import math

import numpy as np
from pyproj import CRS, Geod, Transformer

#: Step of the numerical Jacobian, m. The projection is smooth on the 100 km scale,
#: so a 1 m central difference is accurate to about 1e-10 relative (roundoff-bound).
_JAC_STEP_M = 1.0
#: WGS84 radii used only to turn the Jacobian step into angle increments.
_WGS84_A = 6378137.0
_WGS84_F = 1.0 / 298.257223563
_WGS84_E2 = _WGS84_F * (2.0 - _WGS84_F)


class LocalFrame:
    """Local ENU frame about a geodetic origin (WGS84), horizontal by aeqd projection.

    Parameters
    ----------
    origin_lat_deg, origin_lon_deg:
        Geodetic latitude and longitude of the origin, degrees (the only degrees in
        this module: a scenario key).
    """

    def __init__(self, origin_lat_deg: float, origin_lon_deg: float):
        lat = float(origin_lat_deg)
        lon = float(origin_lon_deg)
        if not (math.isfinite(lat) and -89.0 <= lat <= 89.0):
            raise ValueError(f"LocalFrame origin latitude must be finite and within +-89 deg, got {lat!r}")
        if not (math.isfinite(lon) and -180.0 <= lon <= 360.0):
            raise ValueError(f"LocalFrame origin longitude must be finite and within [-180, 360] deg, got {lon!r}")
        self.origin_lat_deg = lat
        self.origin_lon_deg = lon
        geographic = CRS.from_epsg(4326)
        proj = CRS.from_proj4(f"+proj=aeqd +lat_0={lat!r} +lon_0={lon!r} +x_0=0 +y_0=0 +ellps=WGS84 +units=m")
        self._fwd = Transformer.from_crs(geographic, proj, always_xy=True)
        self._inv = Transformer.from_crs(proj, geographic, always_xy=True)
        self._geod = Geod(ellps="WGS84")
        self._lat0_rad = math.radians(lat)
        self._lon0_rad = math.radians(lon)
        s0 = math.sin(self._lat0_rad)
        # Gaussian radius sqrt(M N) at the origin
        self._r_gauss = _WGS84_A * math.sqrt(1.0 - _WGS84_E2) / (1.0 - _WGS84_E2 * s0 * s0)

    def __repr__(self) -> str:
        return f"LocalFrame(origin_lat_deg={self.origin_lat_deg!r}, origin_lon_deg={self.origin_lon_deg!r})"

    # ------------------------------------------------------------------ positions
    def to_local(self, lat_rad, lon_rad, h_m):
        """Geodetic (rad, rad, m) -> local (x east, y north, z up), m. Scalars or arrays."""
        x, y = self._fwd.transform(lon_rad, lat_rad, radians=True)
        if np.ndim(x) == 0:
            return float(x), float(y), float(h_m)
        return np.asarray(x), np.asarray(y), np.asarray(h_m, dtype=float) + 0.0 * np.asarray(x)

    def to_geodetic(self, x_m, y_m, z_m):
        """Local (x, y, z), m -> geodetic (lat rad, lon rad, h m). Scalars or arrays."""
        lon, lat = self._inv.transform(x_m, y_m, radians=True)
        if np.ndim(lat) == 0:
            return float(lat), float(lon), float(z_m)
        return np.asarray(lat), np.asarray(lon), np.asarray(z_m, dtype=float) + 0.0 * np.asarray(lat)

    # ------------------------------------------------------------------ Jacobian
    def local_and_jacobian(self, lat_rad: float, lon_rad: float, h_m: float):
        """``(to_local(lat, lon, h), J)`` from one geodesic: the position and :meth:`jacobian`, cheaply.

        The aeqd projection puts a point at ``s (sin a1, cos a1)``, with ``s`` the geodesic
        distance from the origin and ``a1`` its azimuth there (PROJ computes it so); pyproj's
        ``Geod.inv`` gives both, and ``a2``, the geodesic's azimuth at the point. A step along
        the geodesic maps to the same length along the grid's radial direction; a step across
        it to ``k = s / m12`` times its length across (``m12`` the reduced length). ``m12`` is
        taken on the sphere of the origin's Gaussian radius, ``R sin(s / R)``: ``k - 1`` is
        ``s^2 / (6 R^2)``, 4e-5 at 100 km, and the ellipsoid changes it by a small fraction of
        that: ``J`` matches the finite-difference :meth:`jacobian` to 5e-9 within 100 km
        (tested), the differences' own noise. Its rotation (the grid convergence) is exact.
        ``J`` is returned as ``((j00, j01), (j10, j11))``, columns the image of a 1 m step east
        and north.
        """
        a1, a21, dist = self._geod.inv(self._lon0_rad, self._lat0_rad, lon_rad, lat_rad, radians=True)
        s1, c1 = math.sin(a1), math.cos(a1)
        a2 = a21 + math.pi
        s2, c2 = math.sin(a2), math.cos(a2)
        u = dist / self._r_gauss
        k = 1.0 + u * u / 6.0 if u < 1e-4 else u / math.sin(u)
        j = ((s1 * s2 + k * c1 * c2, s1 * c2 - k * c1 * s2), (c1 * s2 - k * s1 * c2, c1 * c2 + k * s1 * s2))
        return (dist * s1, dist * c1, float(h_m)), j

    def jacobian(self, lat_rad: float, lon_rad: float) -> np.ndarray:
        """2x2 matrix ``J`` with ``(dx, dy) = J @ (d_east, d_north)`` for metric steps on the ellipsoid.

        Columns: the image of a 1 m step due east and of a 1 m step due north. Its
        rotation part is the grid convergence; its singular values the point scales.
        """
        s = math.sin(lat_rad)
        w = math.sqrt(1.0 - _WGS84_E2 * s * s)
        r_n = _WGS84_A / w  # prime-vertical radius
        r_m = _WGS84_A * (1.0 - _WGS84_E2) / (w * w * w)  # meridian radius
        dlat = _JAC_STEP_M / r_m
        dlon = _JAC_STEP_M / (r_n * math.cos(lat_rad))
        lons = np.array([lon_rad + dlon, lon_rad - dlon, lon_rad, lon_rad])
        lats = np.array([lat_rad, lat_rad, lat_rad + dlat, lat_rad - dlat])
        x, y = self._fwd.transform(lons, lats, radians=True)
        inv2 = 0.5 / _JAC_STEP_M
        return np.array(
            [
                [(x[0] - x[1]) * inv2, (x[2] - x[3]) * inv2],
                [(y[0] - y[1]) * inv2, (y[2] - y[3]) * inv2],
            ]
        )

    def convergence_rad(self, lat_rad: float, lon_rad: float) -> float:
        """Angle from grid north to the grid image of true north, rad, positive counter-clockwise seen from above.

        A true-north direction appears in the grid rotated by this angle toward -x (west).
        """
        j = self.jacobian(lat_rad, lon_rad)
        return math.atan2(-j[0, 1], j[1, 1])

    # ------------------------------------------------------------------ velocities
    def ned_to_enu_velocity(self, lat_rad: float, lon_rad: float, v_ned_mps) -> tuple[float, float, float]:
        """Local-geodetic NED velocity (m/s) -> projection ENU velocity (m/s).

        The horizontal goes through the projection Jacobian (convergence and scale),
        so the result equals d/dt of :meth:`to_local`; the vertical is ``-v_down``
        (z is geodetic height).
        """
        vn, ve, vd = (float(v) for v in v_ned_mps)
        j = self.jacobian(lat_rad, lon_rad)
        return (j[0, 0] * ve + j[0, 1] * vn, j[1, 0] * ve + j[1, 1] * vn, -vd)

    def enu_to_geodetic_enu(self, lat_rad: float, lon_rad: float, vec_enu) -> tuple[float, float, float]:
        """Projection ENU vector -> local-geodetic (true) ENU vector (inverse of the Jacobian map)."""
        gx, gy, gz = (float(v) for v in vec_enu)
        j = self.jacobian(lat_rad, lon_rad)
        det = j[0, 0] * j[1, 1] - j[0, 1] * j[1, 0]
        e = (j[1, 1] * gx - j[0, 1] * gy) / det
        n = (-j[1, 0] * gx + j[0, 0] * gy) / det
        return (e, n, gz)

    # ------------------------------------------------------------------ headings
    def psi_from_true_heading(self, lat_rad: float, lon_rad: float, heading_rad: float) -> float:
        """True (aviation) heading, rad from true north clockwise -> grid psi, rad from x toward y."""
        j = self.jacobian(lat_rad, lon_rad)
        e, n = math.sin(heading_rad), math.cos(heading_rad)
        return math.atan2(j[1, 0] * e + j[1, 1] * n, j[0, 0] * e + j[0, 1] * n)

    def true_heading_from_psi(self, lat_rad: float, lon_rad: float, psi_rad: float) -> float:
        """Grid psi (rad from x toward y) -> true (aviation) heading in [0, 2 pi), rad."""
        e, n, _ = self.enu_to_geodetic_enu(lat_rad, lon_rad, (math.cos(psi_rad), math.sin(psi_rad), 0.0))
        return math.atan2(e, n) % (2.0 * math.pi)
