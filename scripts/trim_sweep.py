"""Trim every airframe on a fine grid inside its stated trim envelope and count the failures.

    python scripts/trim_sweep.py                         # f16, A4 and mq9, the default grid
    python scripts/trim_sweep.py f16 --speed-step 0.5 --altitude-step 500 --headings 8
    python scripts/trim_sweep.py mq9 --origins 37,127 13.5,2 --gamma 0,-0.0165

For each profile the grid spans its ``[trim_envelope]`` (speed_min..speed_max at
``--speed-step``, altitude_min..altitude_max at ``--altitude-step``, both ends included),
``--headings`` headings evenly spaced from east, every origin of ``--origins`` (lat,lon in
degrees: the latitude turns the Earth-rate terms of the trim) and every flight-path angle of
``--gamma`` (rad). Each point is trimmed as :meth:`JSBSimAircraft.reset` trims it: JSBSim's
trim, then the Newton trim where JSBSim's fails. The script prints, per profile, the points,
how many JSBSim's trim alone fails ("before") and how many fail both ("after"), with every
failing point; ``--csv FILE`` writes every point. Exit status 1 when a point fails after.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from pathlib import Path

from pncag_fdm.core.errors import ProfileError, TrimError
from pncag_fdm.core.geodesy import LocalFrame
from pncag_fdm.fdm.aircraft import JSBSimAircraft
from pncag_fdm.fdm.profile import load_profile


def grid(start: float, stop: float, step: float) -> list[float]:
    n = int(math.floor((stop - start) / step + 1e-9)) + 1
    values = [start + i * step for i in range(n)]
    if stop - values[-1] > 1e-9:
        values.append(stop)
    return values


def origin(text: str) -> tuple[float, float]:
    try:
        lat, lon = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected lat,lon in degrees, got {text!r}") from None
    if not (-90.0 < lat < 90.0 and -180.0 <= lon <= 180.0):
        raise argparse.ArgumentTypeError(f"expected latitude in (-90, 90), longitude in [-180, 180], got {text!r}")
    return lat, lon


def floats(text: str) -> list[float]:
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from None


def positive(text: str) -> float:
    value = float(text)
    if not value > 0.0:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return value


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("profiles", nargs="*", default=["f16", "A4", "mq9"], help="airframe profiles")
    parser.add_argument("--speed-step", type=positive, default=0.5, help="true airspeed step, m/s (default 0.5)")
    parser.add_argument("--altitude-step", type=positive, default=500.0, help="altitude step, m (default 500)")
    parser.add_argument("--headings", type=int, default=8, help="headings evenly spaced from east (default 8)")
    parser.add_argument("--origins", type=origin, nargs="+", default=[(37.0, 127.0), (13.5, 2.0)], help="lat,lon")
    parser.add_argument("--gamma", type=floats, default=[0.0], help="flight-path angles, rad (default 0)")
    parser.add_argument("--csv", type=Path, help="write every point to this CSV file")
    args = parser.parse_args(argv)
    if args.headings < 1:
        parser.error("--headings: expected a positive integer")

    rows = []
    failed_after = 0
    for name in args.profiles:
        try:
            profile = load_profile(name)
        except ProfileError as exc:
            print(f"trim_sweep.py: {exc}", file=sys.stderr)
            return 2
        env = profile.trim_envelope
        speeds = grid(env.speed_min_mps, env.speed_max_mps, args.speed_step)
        altitudes = grid(env.altitude_min_m, env.altitude_max_m, args.altitude_step)
        headings = [2.0 * math.pi * k / args.headings for k in range(args.headings)]
        t0 = time.perf_counter()
        n = before = after = 0
        failures = []
        for lat, lon in args.origins:
            ac = JSBSimAircraft(profile, frame=LocalFrame(lat, lon))
            for gamma in args.gamma:
                for h in altitudes:
                    for psi in headings:
                        for v in speeds:
                            n += 1
                            try:
                                ac.reset(position_m=(0.0, 0.0, h), speed_mps=v, psi_rad=psi, gamma_rad=gamma)
                                method, error = ac.trim_method, ""
                            except TrimError as exc:
                                method, error = "none", str(exc)
                            before += method != "jsbsim"
                            after += method == "none"
                            if method != "jsbsim":
                                failures.append((lat, lon, gamma, h, math.degrees(psi), v, method, ac.trim_residuals))
                            rows.append(
                                {
                                    "profile": name,
                                    "lat_deg": lat,
                                    "lon_deg": lon,
                                    "gamma_rad": gamma,
                                    "altitude_m": h,
                                    "psi_deg": round(math.degrees(psi), 6),
                                    "speed_mps": v,
                                    "trim": method,
                                    "error": error,
                                }
                            )
        failed_after += after
        print(
            f"{name}: {n} points ({len(speeds)} speeds {env.speed_min_mps:g}-{env.speed_max_mps:g} m/s x "
            f"{len(altitudes)} altitudes {env.altitude_min_m:g}-{env.altitude_max_m:g} m x {args.headings} headings x "
            f"{len(args.origins)} origins x {len(args.gamma)} flight paths), {time.perf_counter() - t0:.0f} s: "
            f"JSBSim's trim fails {before}, after the Newton fallback {after}"
        )
        for lat, lon, gamma, h, psi, v, method, res in failures:
            detail = "trims with the Newton trim" if method == "newton" else "FAILS"
            extra = f", residuals {', '.join(f'{r:.2g}' for r in res)}" if res else ""
            print(
                f"  {v:.1f} m/s, {h:.0f} m, heading {psi:.1f} deg from east, gamma {gamma:+.4f}, "
                f"origin {lat:g},{lon:g}: {detail}{extra}"
            )
    if args.csv:
        args.csv.parent.mkdir(parents=True, exist_ok=True)
        with args.csv.open("w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
    return 1 if failed_after else 0


if __name__ == "__main__":
    raise SystemExit(main())
