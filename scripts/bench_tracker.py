"""Per-update cost of the radar track filters (EKF, UKF) per intruder.

Prints the absolute time of one predict + update of one track (3D, range / azimuth / elevation /
range rate) for the EKF and the UKF, with and without bias states, its ratio to a linear filterpy
``KalmanFilter`` predict + update of the same 6-state track (a machine-independent baseline),
and the full tracker's cost per intruder per scan (gating, assignment, initiation included).
Targets: EKF <= 0.1 ms, UKF <= 0.5 ms per update.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np
from filterpy.kalman import KalmanFilter

from pncag_fdm.core.state import AircraftState
from pncag_fdm.sensors.config import RadarConfig
from pncag_fdm.sensors.radar import Radar
from pncag_fdm.sensors.truth import IntruderTruth
from pncag_fdm.tracking.config import TrackerConfig
from pncag_fdm.tracking.models import cv_process_noise, cv_transition, radar_h
from pncag_fdm.tracking.tracker import Tracker, _RadarFilter

TARGET_MS = {"ekf": 0.1, "ukf": 0.5}


def _best_of(fn, n: int, repeats: int = 3) -> float:
    """Best mean time per call over ``repeats`` batches of ``n`` calls, s (robust on a shared core)."""
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        best = min(best, (time.perf_counter() - t0) / n)
    return best


def _baseline(n: int) -> float:
    kf = KalmanFilter(dim_x=6, dim_z=6)
    kf.F = cv_transition(3, 1.0).copy()
    kf.Q = cv_process_noise(3, 1.0, 1.0).copy()
    kf.H = np.eye(6)
    kf.R = np.eye(6)
    kf.x = np.zeros(6)
    z = np.zeros(6)

    def step():
        kf.predict()
        kf.update(z)

    return _best_of(step, n)


def _filter_cost(kind: str, bias_states: bool, n: int) -> float:
    x = np.array([4000.0, 1500.0, 1100.0, 20.0, 5.0, 0.0])
    rows = (0, 1, 2, 3) if bias_states else ()
    x0 = np.concatenate([x, np.zeros(len(rows))])
    p0 = np.diag([50.0**2] * 3 + [5.0**2] * 3 + [0.01] * len(rows))
    f = _RadarFilter(kind, 3, 1.0, x0, p0, True, rows)
    own_p = np.array([0.0, 0.0, 1000.0])
    own_v = np.array([50.0, 0.0, 0.0])
    r = np.diag(np.array(RadarConfig().noise_sigma) ** 2)
    z = radar_h(x, own_p, own_v, 3, True)

    def step():
        f.predict(1.0)
        f.update(z, r, own_p, own_v, True)
        f.f.x[:] = x0  # keep the geometry fixed
        f.f.P[:] = p0

    def update_only():
        f.update(z, r, own_p, own_v, True)
        f.f.x[:] = x0
        f.f.P[:] = p0

    f.predict(1.0)
    t_update = _best_of(update_only, n)
    return _best_of(step, n), t_update


def _tracker_cost(kind: str, intruders: int, scans: int) -> float:
    rng = np.random.default_rng(1)
    radar = Radar(RadarConfig(detection_probability=1.0), rng)
    tracker = Tracker(TrackerConfig(filter=kind), dimension=3)
    own = AircraftState(position_m=(0.0, 0.0, 1000.0), velocity_mps=(0.0, 0.0, 0.0))
    p0 = [np.array([3000.0 + 800.0 * i, -2000.0 + 900.0 * i, 1000.0 + 50.0 * i]) for i in range(intruders)]
    v = np.array([-20.0, 10.0, 0.0])
    data = []
    for k in range(scans):
        truth = [IntruderTruth(i, AircraftState(tuple(p + v * k), tuple(v))) for i, p in enumerate(p0)]
        data.append(radar.scan(float(k), own, truth, force=True))
    t0 = time.perf_counter()
    for k, scan in enumerate(data):
        tracker.process(float(k), own, [scan])
        tracker.estimates(float(k))
    return (time.perf_counter() - t0) / (scans * intruders)


def main(argv: list[str] | None = None) -> int:
    """Print the benchmark; return 0 (the targets are reported, not enforced)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=2000, help="updates per timing batch (default 2000)")
    ap.add_argument("--intruders", type=int, default=5, help="intruders in the tracker benchmark (default 5)")
    args = ap.parse_args(argv)
    base = _baseline(args.n)
    print(f"baseline filterpy KalmanFilter 6-state predict+update: {base * 1e3:.4f} ms")
    for kind in ("ekf", "ukf"):
        for bias in (False, True):
            c, cu = _filter_cost(kind, bias, args.n)
            tag = "with 4 bias states" if bias else "no bias states"
            ok = "meets" if c * 1e3 <= TARGET_MS[kind] else "MISSES"
            print(
                f"{kind} predict+update per intruder ({tag}): {c * 1e3:.4f} ms = {c / base:.1f} x baseline "
                f"({ok} target {TARGET_MS[kind]} ms); update alone {cu * 1e3:.4f} ms"
            )
    for kind in ("ekf", "ukf"):
        c = _tracker_cost(kind, args.intruders, max(20, args.n // 50))
        print(f"full tracker ({kind}, {args.intruders} intruders) per intruder per scan: {c * 1e3:.4f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
