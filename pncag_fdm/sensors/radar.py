"""Air-to-air radar: range, local-level azimuth, elevation and range rate of each intruder.

Measurement definition (the tracker uses the same, see :mod:`pncag_fdm.sensors.geometry`):
with ``d = p_intruder - p_ownship`` at the scan time, ``range = |d|``,
``azimuth = atan2(d_y, d_x)`` (ENU, from east toward north, wrapped to (-pi, pi]),
``elevation = atan2(d_z, |d_xy|)`` and ``range_rate = d . (v_intruder - v_ownship) / |d|``.
The radar is stabilised: the ownship attitude (from its INS) is used only to decide whether
a line of sight lies inside the body-fixed field of regard.

Each reported channel is ``truth + bias + noise`` with ``noise ~ N(0, sigma^2)`` drawn per
detection and ``bias ~ N(0, bias_sigma^2)`` drawn once when the :class:`Radar` is built
(when ``config.biases`` is true).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from pncag_fdm.core.state import AircraftState, Vec3
from pncag_fdm.sensors.config import RadarConfig
from pncag_fdm.sensors.geometry import (
    Attitude,
    attitude_from_velocity,
    body_to_enu,
    in_field_of_regard,
    line_of_sight,
    wrap_pi,
)
from pncag_fdm.sensors.truth import IntruderTruth

__all__ = ["RadarDetection", "RadarScan", "Radar", "FALSE_ALARM_RANGE_RATE_MPS"]

#: false-alarm range rates are drawn uniformly in +- this value, m/s (an assumption)
FALSE_ALARM_RANGE_RATE_MPS = 300.0


@dataclass(frozen=True, slots=True)
class RadarDetection:
    """One radar detection (measured values, local-level angles).

    Attributes
    ----------
    range_m:
        Slant range, m.
    azimuth_rad:
        Local-level azimuth from east toward north, rad, in (-pi, pi].
    elevation_rad:
        Elevation above the local horizontal, rad.
    range_rate_mps:
        Range rate, m/s, or ``None`` when the radar does not report it.
    truth_id:
        Identity of the intruder that caused it, ``None`` for a false alarm (scoring only).
    """

    range_m: float
    azimuth_rad: float
    elevation_rad: float
    range_rate_mps: float | None = None
    truth_id: int | None = None


@dataclass(frozen=True, slots=True)
class RadarScan:
    """All detections of one scan, with the ownship state and the accuracy the radar advertises.

    Attributes
    ----------
    t_s:
        Scan time, s.
    ownship_position_m, ownship_velocity_mps:
        Ownship ENU position (m) and velocity (m/s) at the scan time; the tracker's
        measurement model is taken from here.
    detections:
        The detections, true ones and false alarms in random order.
    noise_sigma:
        (range m, azimuth rad, elevation rad, range rate m/s) noise sigmas.
    bias_sigma:
        The same channels' per-run bias sigmas (zeros when the radar has no bias).
    """

    t_s: float
    ownship_position_m: Vec3
    ownship_velocity_mps: Vec3
    detections: tuple[RadarDetection, ...]
    noise_sigma: tuple[float, float, float, float]
    bias_sigma: tuple[float, float, float, float]


class Radar:
    """A radar with its per-run biases and scan schedule.

    Parameters
    ----------
    config:
        Radar parameters.
    rng:
        The run's random generator; the biases are drawn from it here, the noise on each scan.
    """

    def __init__(self, config: RadarConfig, rng: np.random.Generator):
        self.config = config
        self._rng = rng
        if config.biases:
            self.bias = tuple(float(b) for b in rng.normal(0.0, 1.0, 4) * np.asarray(config.bias_sigma))
        else:
            self.bias = (0.0, 0.0, 0.0, 0.0)
        self._t0: float | None = None
        self._k = 0

    def due(self, t_s: float) -> bool:
        """Whether a scan is due at ``t_s`` (the first call starts the schedule)."""
        if not self.config.enabled:
            return False
        if self._t0 is None:
            return True
        return t_s >= self._t0 + self._k / self.config.update_rate_hz - 1e-9

    def scan(
        self,
        t_s: float,
        ownship: AircraftState,
        intruders: Sequence[IntruderTruth],
        attitude: Attitude | None = None,
        *,
        force: bool = False,
    ) -> RadarScan | None:
        """Scan at ``t_s`` if a scan is due (or ``force``), else return ``None``.

        Parameters
        ----------
        t_s:
            Time, s.
        ownship:
            Ownship ENU state at ``t_s``.
        intruders:
            True intruder states at ``t_s``.
        attitude:
            Ownship attitude; ``None`` derives heading and flight-path angle from the velocity.
        force:
            Scan even when not due (does not shift the schedule).
        """
        if not force:
            if not self.due(t_s):
                return None
            if self._t0 is None:
                self._t0 = t_s
            while self._t0 + self._k / self.config.update_rate_hz <= t_s + 1e-9:
                self._k += 1
        cfg = self.config
        rng = self._rng
        att = attitude if attitude is not None else attitude_from_velocity(ownship.velocity_mps)
        p_own = np.asarray(ownship.position_m, float)
        v_own = np.asarray(ownship.velocity_mps, float)
        sig = cfg.noise_sigma
        b = self.bias
        dets: list[RadarDetection] = []
        for intr in intruders:
            d = np.asarray(intr.state.position_m, float) - p_own
            dv = np.asarray(intr.state.velocity_mps, float) - v_own
            r, az, el, rr = line_of_sight(d, dv)
            if not (0.0 < r <= cfg.max_range_m) or not self._in_fov(att, d):
                continue
            if rng.random() >= cfg.detection_probability:
                continue
            n = rng.normal(0.0, 1.0, 4)
            dets.append(
                RadarDetection(
                    range_m=r + b[0] + sig[0] * n[0],
                    azimuth_rad=wrap_pi(az + b[1] + sig[1] * n[1]),
                    elevation_rad=el + b[2] + sig[2] * n[2],
                    range_rate_mps=(rr + b[3] + sig[3] * n[3]) if cfg.measure_range_rate else None,
                    truth_id=intr.truth_id,
                )
            )
        n_fa = int(rng.poisson(cfg.false_alarm_rate)) if cfg.false_alarm_rate > 0 else 0
        c_be = body_to_enu(att) if n_fa else None
        for _ in range(n_fa):
            azb = rng.uniform(-cfg.field_of_regard_azimuth_rad, cfg.field_of_regard_azimuth_rad)
            elb = rng.uniform(-cfg.field_of_regard_elevation_rad, cfg.field_of_regard_elevation_rad)
            u = c_be @ np.array([math.cos(elb) * math.cos(azb), math.cos(elb) * math.sin(azb), math.sin(elb)])
            _, az, el, _ = line_of_sight(u)
            rr = rng.uniform(-FALSE_ALARM_RANGE_RATE_MPS, FALSE_ALARM_RANGE_RATE_MPS)
            dets.append(
                RadarDetection(
                    range_m=float(rng.uniform(0.0, cfg.max_range_m)),
                    azimuth_rad=az,
                    elevation_rad=el,
                    range_rate_mps=float(rr) if cfg.measure_range_rate else None,
                    truth_id=None,
                )
            )
        if len(dets) > 1:
            dets = [dets[i] for i in rng.permutation(len(dets))]
        return RadarScan(
            t_s=float(t_s),
            ownship_position_m=tuple(float(c) for c in p_own),
            ownship_velocity_mps=tuple(float(c) for c in v_own),
            detections=tuple(dets),
            noise_sigma=sig,
            bias_sigma=cfg.bias_sigma,
        )

    def _in_fov(self, att: Attitude, d) -> bool:
        cfg = self.config
        return bool(in_field_of_regard(att.heading_rad, att.pitch_rad, att.roll_rad, float(d[0]), float(d[1]),
                                       float(d[2]), cfg.field_of_regard_azimuth_rad,
                                       cfg.field_of_regard_elevation_rad))  # fmt: skip
