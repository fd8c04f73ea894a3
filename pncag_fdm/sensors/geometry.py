"""Sensor geometry: angle wrapping, ownship body axes, polar <-> ENU conversions.

Frames
------
Local frame ENU (x east, y north, z up), SI units, radians.

Measured radar angles are **local-level (stabilised) ENU angles** of the line of
sight ``d = p_intruder - p_ownship``:

* azimuth ``az = atan2(d_y, d_x)`` -- the mathematical angle from east (x)
  toward north (y), the same convention as the guidance law's ``psi``
  (``x_dot = v cos psi``); in (-pi, pi];
* elevation ``el = atan2(d_z, hypot(d_x, d_y))``, positive up, in [-pi/2, pi/2];
* range ``r = |d|`` and range rate ``r_dot = d . (v_intruder - v_ownship) / r``.

The radar is assumed stabilised with the ownship attitude known from its INS, so
the angles it reports are already in the local-level frame; the body axes are used
only for the field-of-regard test.

Body axes are forward-left-up (FLU), right-handed, built from a heading ``psi``
(mathematical angle from east, CCW), a pitch ``theta`` (nose up positive) and a roll
``phi`` (right wing down positive): ``C_body_to_enu = Rz(psi) Ry(-theta) Rx(phi)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from pncag_fdm.core.frames import wrap_pi

__all__ = [
    "Attitude",
    "wrap_pi",
    "body_to_enu",
    "enu_to_body",
    "in_field_of_regard",
    "attitude_from_velocity",
    "line_of_sight",
    "polar_to_enu",
    "polar_to_enu_jacobian",
]


@dataclass(frozen=True, slots=True)
class Attitude:
    """Ownship attitude (Euler angles), rad.

    Attributes
    ----------
    heading_rad:
        Heading of the body x axis, mathematical angle from east toward north, rad.
    pitch_rad:
        Pitch, nose up positive, rad, in [-pi/2, pi/2].
    roll_rad:
        Roll, right wing down positive, rad.
    """

    heading_rad: float
    pitch_rad: float = 0.0
    roll_rad: float = 0.0

    def __post_init__(self) -> None:
        for name in ("heading_rad", "pitch_rad", "roll_rad"):
            v = getattr(self, name)
            if not math.isfinite(v):
                raise ValueError(f"Attitude.{name} must be finite, got {v!r}")
        if abs(self.pitch_rad) > math.pi / 2:
            raise ValueError(f"Attitude.pitch_rad must lie in [-pi/2, pi/2], got {self.pitch_rad!r}")


def attitude_from_velocity(velocity_mps) -> Attitude:
    """Heading and flight-path angle from an ENU velocity, zero roll (a wings-level proxy).

    A zero velocity gives heading 0 (east) and pitch 0.
    """
    vx, vy, vz = (float(c) for c in velocity_mps)
    vh = math.hypot(vx, vy)
    if vh == 0.0 and vz == 0.0:
        return Attitude(0.0, 0.0, 0.0)
    heading = math.atan2(vy, vx) if vh > 0.0 else 0.0
    return Attitude(heading, math.atan2(vz, vh), 0.0)


def body_to_enu(att: Attitude) -> np.ndarray:
    """Direction cosine matrix taking FLU body vectors to ENU: ``Rz(psi) Ry(-theta) Rx(phi)``."""
    cp, sp = math.cos(att.heading_rad), math.sin(att.heading_rad)
    ct, st = math.cos(att.pitch_rad), math.sin(att.pitch_rad)
    cr, sr = math.cos(att.roll_rad), math.sin(att.roll_rad)
    rz = np.array([[cp, -sp, 0.0], [sp, cp, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[ct, 0.0, -st], [0.0, 1.0, 0.0], [st, 0.0, ct]])  # Ry(-theta)
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    return rz @ ry @ rx


@njit(cache=True)
def enu_to_body(heading, pitch, roll, dx, dy, dz):
    """The ENU vector ``(dx, dy, dz)`` in the FLU body axes: ``body_to_enu(att).T @ d``, as three rotations
    (``Rx(phi)' Ry(-theta)' Rz(psi)' d``) on plain floats, for the radar's field of regard (scalar and compiled)."""
    cp, sp = math.cos(heading), math.sin(heading)
    ct, st = math.cos(pitch), math.sin(pitch)
    cr, sr = math.cos(roll), math.sin(roll)
    u0, u1 = cp * dx + sp * dy, -sp * dx + cp * dy
    w0, w2 = ct * u0 + st * dz, -st * u0 + ct * dz
    return w0, cr * u1 + sr * w2, -sr * u1 + cr * w2


@njit(cache=True)
def in_field_of_regard(heading, pitch, roll, dx, dy, dz, azimuth_rad, elevation_rad):
    """Whether the line of sight ``d`` (ENU) lies within the body-axis field of regard of half-widths
    ``azimuth_rad`` and ``elevation_rad`` about the nose."""
    bx, by, bz = enu_to_body(heading, pitch, roll, dx, dy, dz)
    azb = math.atan2(by, bx)
    elb = math.atan2(bz, math.hypot(bx, by))
    return abs(azb) <= azimuth_rad and abs(elb) <= elevation_rad


def line_of_sight(d_m, dv_mps=None):
    """Range, local-level azimuth, elevation (and range rate) of a relative position.

    Parameters
    ----------
    d_m:
        Relative position intruder minus ownship, ENU, m.
    dv_mps:
        Relative velocity, ENU, m/s, or ``None``.

    Returns
    -------
    tuple
        ``(range_m, azimuth_rad, elevation_rad, range_rate_mps or None)``.
    """
    dx, dy, dz = (float(c) for c in d_m)
    rh = math.hypot(dx, dy)
    r = math.hypot(rh, dz)
    az = math.atan2(dy, dx)
    el = math.atan2(dz, rh)
    rr = None
    if dv_mps is not None:
        rr = (dx * dv_mps[0] + dy * dv_mps[1] + dz * dv_mps[2]) / r if r > 0 else 0.0
    return r, az, el, rr


def polar_to_enu(r: float, az: float, el: float) -> np.ndarray:
    """Relative ENU position of a (range, local-level azimuth, elevation) triple, m."""
    ce = math.cos(el)
    return np.array([r * ce * math.cos(az), r * ce * math.sin(az), r * math.sin(el)])


def polar_to_enu_jacobian(r: float, az: float, el: float) -> np.ndarray:
    """Jacobian d(east, north, up)/d(range, azimuth, elevation), 3x3."""
    ca, sa = math.cos(az), math.sin(az)
    ce, se = math.cos(el), math.sin(el)
    return np.array(
        [
            [ce * ca, -r * ce * sa, -r * se * ca],
            [ce * sa, r * ce * ca, -r * se * sa],
            [se, 0.0, r * ce],
        ]
    )
