"""The local frame and angle conventions.

One local frame throughout the package: ENU, right-handed, x east, y north, z up
(geodetic height). Horizontal angles ``psi`` are mathematical angles from x (east)
toward y (north), as in the paper (``x_dot = v cos(psi)``, ``y_dot = v sin(psi)``).
Scenario files carry the aviation heading (from north, clockwise, degrees), which
is converted here at the seam. Geodetic conversions live in :mod:`pncag_fdm.core.geodesy`.
"""

from __future__ import annotations

import math

from .units import DEG

TWO_PI = 2.0 * math.pi


def wrap_pi(angle_rad):
    """Wrap an angle (a number or an array), rad, to the interval (-pi, pi].

    A number is wrapped exactly (:func:`math.remainder` rounds nothing); an array with numpy.
    """
    if isinstance(angle_rad, float | int):
        w = math.remainder(float(angle_rad), TWO_PI)  # in [-pi, pi]
        return math.pi if w <= -math.pi else w
    import numpy as np

    a = np.asarray(angle_rad, dtype=float)
    w = np.mod(a + np.pi, TWO_PI) - np.pi  # in [-pi, pi)
    w = np.where(w <= -np.pi, w + TWO_PI, w)
    return float(w) if np.ndim(w) == 0 else w


def heading_deg_to_psi(heading_deg: float) -> float:
    """Aviation heading (degrees from north, clockwise) to the frame angle psi (rad from east, CCW)."""
    return wrap_pi((90.0 - heading_deg) * DEG)


def psi_to_heading_deg(psi_rad: float) -> float:
    """Frame angle psi (rad from east, CCW) to aviation heading in [0, 360) degrees."""
    return (90.0 - psi_rad / DEG) % 360.0


def velocity_from_angles(speed_mps: float, psi_rad: float, gamma_rad: float) -> tuple[float, float, float]:
    """ENU velocity of a given speed, heading angle psi and flight-path angle gamma."""
    cg = math.cos(gamma_rad)
    return (speed_mps * cg * math.cos(psi_rad), speed_mps * cg * math.sin(psi_rad), speed_mps * math.sin(gamma_rad))


def angles_from_velocity(v: tuple[float, float, float]) -> tuple[float, float, float]:
    """Speed, heading angle psi and flight-path angle gamma of an ENU velocity."""
    vxy = math.hypot(v[0], v[1])
    return math.hypot(vxy, v[2]), math.atan2(v[1], v[0]), math.atan2(v[2], vxy)
