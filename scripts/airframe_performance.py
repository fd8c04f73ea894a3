"""Performance table of an airframe profile's JSBSim model, measured by trims and a short flight.

    python scripts/airframe_performance.py --airframe mq9 [--altitudes 100,3000,5490,9000]
        [--speeds 35:160:5] [--climb-altitudes 100,5000] [--turn-altitude 5490] [--turn-speed 102.7]

Everything is flown through :class:`pncag_fdm.fdm.aircraft.JSBSimAircraft`, so with the profile's
throttle range (no afterburner unless the profile allows it) and stall limit, at the model's own
weight, gear up, ISA, no wind. Per altitude of ``--altitudes``:

* level speeds: the lowest and highest speed of the grid that trims level (the contiguous band,
  as ``python -m pncag_fdm.fdm.envelope``), the highest refined by bisection to 0.5 m/s;
* best-range speed: the speed of the band with the least fuel per distance (total fuel flow over
  true airspeed, read after 2 s of level flight from the trim);

per altitude of ``--climb-altitudes``: the best steady climb rate, V sin(gamma) at the steepest
flight-path angle that still trims (bisection to 1e-4 rad) at each speed of the band; the absolute
ceiling: the highest altitude at which some speed of the grid trims level (bisection to 50 m); and
the turn rate at the bank limit at ``--turn-speed`` (default the best-range speed) at
``--turn-altitude``: 40 s of the
autopilot asked for more lateral acceleration than the bank limit allows, the heading rate, bank,
speed and altitude change measured over the last 20 s.

Prints a Markdown table, one row per quantity. ``sea level`` is flown at 100 m: a trim at 0 m
puts the aircraft on its gear.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence
from dataclasses import dataclass

from pncag_fdm.core.errors import EnvelopeExit, TrimError
from pncag_fdm.core.geodesy import LocalFrame
from pncag_fdm.core.units import G0
from pncag_fdm.fdm.aircraft import JSBSimAircraft
from pncag_fdm.fdm.envelope import float_list, speed_range, widest_band
from pncag_fdm.fdm.profile import load_profile

FRAME = LocalFrame(37.0, 127.0)
HEADING = math.pi / 2  # north


def _reset(ac: JSBSimAircraft, speed: float, altitude: float, gamma: float = 0.0) -> bool:
    try:
        ac.reset(position_m=(0.0, 0.0, altitude), speed_mps=speed, psi_rad=HEADING, gamma_rad=gamma)
    except TrimError:
        return False
    return True


def level_band(ac: JSBSimAircraft, altitude: float, speeds: Sequence[float]) -> tuple[float, float] | None:
    """Widest contiguous band of the speed grid that trims level; None if no speed does."""
    return widest_band(speeds, [_reset(ac, v, altitude) for v in speeds])


def refine_max(ac: JSBSimAircraft, altitude: float, trims_at: float, fails_at: float, tol: float = 0.5) -> float:
    lo, hi = trims_at, fails_at
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _reset(ac, mid, altitude) else (lo, mid)
    return lo


def fuel_per_metre(ac: JSBSimAircraft, speed: float, altitude: float) -> float | None:
    """Total fuel flow / true airspeed (lb/m) after 2 s of level flight from the trim, None if no trim."""
    if not _reset(ac, speed, altitude):
        return None
    ac.set_command()
    try:
        ac.run(int(round(2.0 / ac.dt_s)))
    except EnvelopeExit:
        return None
    tel = ac.telemetry()
    flow = sum(tel[f"propulsion/engine[{i}]/fuel-flow-rate-pps"] for i in range(ac.profile.throttle.engines))
    return flow / tel["airspeed_mps"]


def max_climb(ac: JSBSimAircraft, altitude: float, speeds: Sequence[float]) -> tuple[float, float] | None:
    """(best climb rate m/s, at speed m/s) over the speeds; None if none trims level."""
    best = None
    for v in speeds:
        if not _reset(ac, v, altitude):
            continue
        lo, hi = 0.0, 0.35
        while hi - lo > 1e-4:
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if _reset(ac, v, altitude, mid) else (lo, mid)
        roc = v * math.sin(lo)
        if best is None or roc > best[0]:
            best = (roc, v)
    return best


def ceiling(ac: JSBSimAircraft, speeds: Sequence[float], low: float, high: float) -> float:
    """Highest altitude (to 50 m) in [low, high] at which some speed of the grid trims level."""

    def any_trim(h: float) -> bool:
        return any(_reset(ac, v, h) for v in speeds)

    if not any_trim(low):
        return float("nan")
    if any_trim(high):
        return high
    while high - low > 50.0:
        mid = 0.5 * (low + high)
        low, high = (mid, high) if any_trim(mid) else (low, mid)
    return low


@dataclass(frozen=True)
class Turn:
    rate_deg_s: float
    radius_m: float
    bank_deg: float
    speed_change_mps: float
    altitude_change_m: float


def turn_at_bank_limit(ac: JSBSimAircraft, speed: float, altitude: float, seconds: float = 40.0) -> Turn | None:
    """A level right turn with the lateral command beyond the bank limit; None if it does not trim."""
    if not _reset(ac, speed, altitude):
        return None
    a_h = -1.5 * G0 * math.tan(ac.profile.limits.bank_max_rad)  # positive left: a right turn
    steps = int(round(0.05 / ac.dt_s))
    samples = []
    for _ in range(int(round(seconds / 0.05))):
        st = ac.state()
        vx, vy, _ = st.velocity_mps
        vh = math.hypot(vx, vy)
        ac.set_command(accel_enu_mps2=(-vy / vh * a_h, vx / vh * a_h, 0.0))
        ac.run(steps)
        tel = ac.telemetry()
        samples.append((tel["time_s"], math.atan2(vy, vx), tel["phi_rad"], tel["airspeed_mps"], st.position_m[2]))
    half = [s for s in samples if s[0] >= seconds / 2]
    t0, t1 = half[0][0], half[-1][0]
    unwrapped = 0.0
    for a, b in zip(half, half[1:], strict=False):
        unwrapped += (b[1] - a[1] + math.pi) % (2.0 * math.pi) - math.pi
    rate = abs(unwrapped) / (t1 - t0)
    v_mean = sum(s[3] for s in half) / len(half)
    return Turn(
        rate_deg_s=math.degrees(rate),
        radius_m=v_mean / rate,
        bank_deg=math.degrees(sum(s[2] for s in half) / len(half)),
        speed_change_mps=samples[-1][3] - speed,
        altitude_change_m=samples[-1][4] - altitude,
    )


def default_speeds(profile) -> tuple[float, ...]:
    """5 m/s steps from half the autothrottle band's bottom to 1.3 times its top."""
    lo = 5.0 * math.floor(0.5 * profile.limits.speed_ref_min_mps / 5.0)
    hi = 5.0 * math.ceil(1.3 * profile.limits.speed_ref_max_mps / 5.0)
    return speed_range(f"{lo}:{hi}:5")


def performance(name: str, altitudes, speeds, climb_altitudes, turn_altitude, turn_speed=None) -> list[tuple[str, str]]:
    profile = load_profile(name)
    speeds = speeds or default_speeds(profile)
    extra = tuple(f"propulsion/engine[{i}]/fuel-flow-rate-pps" for i in range(profile.throttle.engines))
    ac = JSBSimAircraft(profile, frame=FRAME, extra_telemetry=extra)
    rows: list[tuple[str, str]] = []
    best_range: dict[float, float] = {}
    step = speeds[1] - speeds[0] if len(speeds) > 1 else 5.0
    for h in (*altitudes, *(a for a in (turn_altitude,) if a not in altitudes)):
        band = level_band(ac, h, speeds)
        where = "sea level (100 m)" if h == 100.0 else f"{h:.0f} m"
        if band is None:
            if h in altitudes:
                rows.append((f"level flight at {where}", "no trim"))
            continue
        at_top = band[1] >= speeds[-1]
        vmax = band[1] if at_top else refine_max(ac, h, band[1], band[1] + step)
        grid = [v for v in speeds if band[0] <= v <= band[1]]
        fuel = {v: f for v in grid if (f := fuel_per_metre(ac, v, h)) is not None}
        if fuel:
            best_range[h] = min(fuel, key=fuel.get)
        if h in altitudes:
            top = f"{vmax:g} or more (the grid's top)" if at_top else f"{vmax:.1f}"
            rows.append((f"level speeds at {where}, m/s", f"{band[0]:g} to {top}"))
            if h in best_range:
                rows.append((f"best-range speed at {where}, m/s", f"{best_range[h]:g}"))
    for h in climb_altitudes:
        band = level_band(ac, h, speeds)
        where = "sea level (100 m)" if h == 100.0 else f"{h:.0f} m"
        climb = max_climb(ac, h, [v for v in speeds if band and band[0] <= v <= band[1]]) if band else None
        value = f"{climb[0]:.1f} ({climb[0] / 0.3048 * 60:.0f} ft/min) at {climb[1]:g} m/s" if climb else "no trim"
        rows.append((f"best climb rate at {where}, m/s", value))
    top = ceiling(ac, speeds, max(altitudes), 20000.0)
    rows.append(("absolute ceiling (level trim), m", f"{top:.0f} ({top / 0.3048:.0f} ft)"))
    v_turn = turn_speed if turn_speed is not None else best_range.get(turn_altitude)
    turn = turn_at_bank_limit(ac, v_turn, turn_altitude) if v_turn is not None else None
    if turn is None:
        rows.append((f"turn at the bank limit at {turn_altitude:.0f} m", "no trim"))
    else:
        rows.append(
            (
                f"turn at the bank limit ({math.degrees(profile.limits.bank_max_rad):g} deg) at {v_turn:g} m/s, "
                f"{turn_altitude:.0f} m",
                f"{turn.rate_deg_s:.2f} deg/s, radius {turn.radius_m:.0f} m, bank {turn.bank_deg:.1f} deg, "
                f"speed {turn.speed_change_mps:+.1f} m/s and altitude {turn.altitude_change_m:+.1f} m after 40 s",
            )
        )
    return rows


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--airframe", required=True, action="append", help="profile name (repeatable)")
    parser.add_argument(
        "--altitudes", type=float_list, default=(100.0, 3000.0, 5490.0, 9000.0), help="m, comma-separated"
    )
    parser.add_argument(
        "--speeds",
        type=speed_range,
        default=None,
        help="start:stop:step m/s (default: 5 m/s steps around the profile's band)",
    )
    parser.add_argument("--climb-altitudes", type=float_list, default=(100.0, 5000.0), help="m, comma-separated")
    parser.add_argument("--turn-altitude", type=float, default=5490.0, help="m")
    parser.add_argument("--turn-speed", type=float, default=None, help="m/s (default: the best-range speed there)")
    args = parser.parse_args(argv)
    for name in args.airframe:
        rows = performance(name, args.altitudes, args.speeds, args.climb_altitudes, args.turn_altitude, args.turn_speed)
        print(f"| {name} | measured (JSBSim) |")
        print("|---|---|")
        for label, value in rows:
            print(f"| {label} | {value} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
