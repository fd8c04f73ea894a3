"""Measure where an airframe trims: the source of each profile's ``[trim_envelope]``.

``python -m pncag_fdm.fdm.envelope f16 A4`` trims the profile's JSBSim model (clean,
gear up, wings level, through :meth:`JSBSimAircraft.reset`, so with the profile's
throttle range and stall limit) on a grid of true airspeeds and altitudes and prints,
per altitude, the lowest and highest speed that trims with every speed between them
trimming too. Level flight, and the paper's descent (gamma -0.0165 rad) at 102.7 m/s.
``--altitudes 1000,5490,9000`` and ``--speeds 50:140:5`` (start:stop:step, m/s, stop
included) replace the default grid, e.g. for a slower airframe or a coarse look.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence

from pncag_fdm.core.errors import TrimError
from pncag_fdm.core.geodesy import LocalFrame
from pncag_fdm.fdm.aircraft import JSBSimAircraft
from pncag_fdm.fdm.profile import load_profile

ALTITUDES_M = (3000.0, 4310.0, 5490.0, 6000.0, 7000.0)  # profiles use 3000-5500 m
SPEEDS_MPS = tuple(float(v) for v in range(60, 321, 5))


def trims(aircraft: JSBSimAircraft, speed_mps: float, altitude_m: float, gamma_rad: float = 0.0) -> bool:
    """True when the aircraft trims at this condition within its profile's limits."""
    try:
        aircraft.reset(position_m=(0.0, 0.0, altitude_m), speed_mps=speed_mps, psi_rad=math.pi / 2, gamma_rad=gamma_rad)
    except TrimError:
        return False
    return True


def measure(name: str, altitudes_m: Sequence[float] = ALTITUDES_M, speeds_mps: Sequence[float] = SPEEDS_MPS):
    """``{altitude: (v_min, v_max)}`` of the widest contiguous trimming band (None if none)."""
    ac = JSBSimAircraft(load_profile(name), frame=LocalFrame(37.0, 127.0))
    result = {}
    for h in altitudes_m:
        result[h] = widest_band(speeds_mps, [trims(ac, v, h) for v in speeds_mps])
    return result, ac


def widest_band(speeds: Sequence[float], ok: Sequence[bool]) -> tuple[float, float] | None:
    """``(first, last)`` speed of the widest run of consecutive True in ``ok``; None if there is none."""
    best: tuple[float, float] | None = None
    start = None
    for i, good in enumerate([*ok, False]):
        if good and start is None:
            start = i
        elif not good and start is not None:
            band = (speeds[start], speeds[i - 1])
            if best is None or band[1] - band[0] > best[1] - best[0]:
                best = band
            start = None
    return best


def float_list(text: str) -> tuple[float, ...]:
    """``"1000,5490"`` -> (1000.0, 5490.0)."""
    return tuple(float(v) for v in text.split(",") if v.strip())


def speed_range(text: str) -> tuple[float, ...]:
    """``"50:140:5"`` -> (50.0, 55.0, ..., 140.0): start:stop:step, stop included."""
    start, stop, step = (float(v) for v in text.split(":"))
    if step <= 0.0 or stop < start:
        raise argparse.ArgumentTypeError(f"expected start:stop:step with step > 0 and stop >= start, got {text!r}")
    n = int(math.floor((stop - start) / step + 1e-9)) + 1
    return tuple(start + i * step for i in range(n))


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m pncag_fdm.fdm.envelope", description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", default=["f16", "A4"], help="airframe profiles (default: f16 A4)")
    parser.add_argument("--altitudes", type=float_list, default=ALTITUDES_M, help="comma-separated altitudes, m")
    parser.add_argument("--speeds", type=speed_range, default=SPEEDS_MPS, help="start:stop:step true airspeeds, m/s")
    args = parser.parse_args(argv)
    for name in args.names:
        result, ac = measure(name, args.altitudes, args.speeds)
        for h, band in result.items():
            print(f"{name}: h = {h:6.0f} m: trims from {band[0] if band else '-'} to {band[1] if band else '-'} m/s")
        descent = all(trims(ac, 102.7, h, -0.0165) for h in (5490.0, 4900.0, 4310.0))
        print(f"{name}: paper 3D descent (102.7 m/s, gamma -0.0165 rad, 5490/4900/4310 m) trims: {descent}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
