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
from pyproj import CRS, Transformer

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
        """``(to_local(lat, lon, h), jacobian(lat, lon))`` from one projection call (cheaper)."""
        s = math.sin(lat_rad)
        w = math.sqrt(1.0 - _WGS84_E2 * s * s)
        dlat = _JAC_STEP_M * w * w * w / (_WGS84_A * (1.0 - _WGS84_E2))
        dlon = _JAC_STEP_M * w / (_WGS84_A * math.cos(lat_rad))
        x, y = self._fwd.transform(
            [lon_rad, lon_rad + dlon, lon_rad - dlon, lon_rad, lon_rad],
            [lat_rad, lat_rad, lat_rad, lat_rad + dlat, lat_rad - dlat],
            radians=True,
        )
        inv2 = 0.5 / _JAC_STEP_M
        j = np.array(
            [
                [(x[1] - x[2]) * inv2, (x[3] - x[4]) * inv2],
                [(y[1] - y[2]) * inv2, (y[3] - y[4]) * inv2],
            ]
        )
        return (float(x[0]), float(y[0]), float(h_m)), j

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
