"""Benchmark: bare JSBSim vs JSBSimAircraft with the pncag autopilot, same airframe and time.

    python scripts/bench_jsbsim.py [--profile f16] [--seconds 120] [--profile-hot]

(a) the wheel's model, trimmed at 150 m/s / 5490 m, stepped by ``FGFDMExec.run()``;
(b) :func:`run_closed_loop`: JSBSimAircraft with the autopilot active, a guidance command
updated at 20 Hz from a simple function of time (a weave and a gentle climb/descent).
When the simulation loop exists, ``run_closed_loop`` is the place to fly a full encounter.
The last line is ``closed-loop/bare ratio: R``.
"""

from __future__ import annotations

import argparse
import cProfile
import math
import pstats
import sys
import time

from pncag_fdm.fdm.aircraft import JSBSimAircraft, _jsbsim
from pncag_fdm.fdm.profile import load_profile
from pncag_fdm.geodesy import LocalFrame
from pncag_fdm.units import FT

DT_S = 1.0 / 120.0
SPEED_MPS = 150.0
ALT_M = 5490.0
GUIDANCE_STEPS = 6  # 20 Hz


def run_bare(model: str, seconds: float) -> float:
    """Wall time of bare ``run()`` steps for ``seconds`` of simulated time."""
    jsbsim = _jsbsim()
    fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())
    fdm.load_model(model)
    fdm.disable_output()
    fdm.set_dt(DT_S)
    fdm["ic/h-sl-ft"] = ALT_M / FT
    fdm["ic/vt-fps"] = SPEED_MPS / FT
    fdm.run_ic()
    fdm.get_propulsion().init_running(-1)
    fdm["gear/gear-cmd-norm"] = 0.0
    fdm.run_ic()
    fdm["simulation/do_simple_trim"] = 1
    run = fdm.run
    n = int(round(seconds / DT_S))
    t0 = time.perf_counter()
    for _ in range(n):
        run()
    return time.perf_counter() - t0


def command_of_time(t: float) -> tuple[float, float, float]:
    """A representative command, ENU m/s^2: a 1 m/s^2 weave and a 0.05 m/s^2 climb/descent."""
    return (1.0 * math.sin(2.0 * math.pi * t / 40.0), 0.0, 0.05 * math.sin(2.0 * math.pi * t / 60.0))


def run_closed_loop(aircraft: JSBSimAircraft, seconds: float) -> float:
    """Wall time of flying ``seconds`` with the 20 Hz command of :func:`command_of_time`.

    Each guidance update reads the state, sets the command and takes 6 ``step()`` calls,
    as the simulation loop will.
    """
    aircraft.reset(position_m=(0.0, 0.0, ALT_M), speed_mps=SPEED_MPS, psi_rad=math.pi / 2, gamma_rad=0.0)
    n_updates = int(round(seconds / (GUIDANCE_STEPS * aircraft.dt_s)))
    step = aircraft.step
    t0 = time.perf_counter()
    for k in range(n_updates):
        aircraft.state()
        aircraft.set_command(accel_enu_mps2=command_of_time(k * GUIDANCE_STEPS * aircraft.dt_s))
        for _ in range(GUIDANCE_STEPS):
            step()
    return time.perf_counter() - t0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--profile", default="f16")
    parser.add_argument("--seconds", type=float, default=120.0)
    parser.add_argument("--profile-hot", action="store_true", help="cProfile the closed loop")
    args = parser.parse_args(argv)
    profile = load_profile(args.profile)
    steps = int(round(args.seconds / DT_S))

    t_bare = run_bare(profile.jsbsim_model, args.seconds)
    aircraft = JSBSimAircraft(profile, frame=LocalFrame(37.0, 127.0), dt_s=DT_S)
    t_cl = run_closed_loop(aircraft, args.seconds)
    if args.profile_hot:
        prof = cProfile.Profile()
        prof.enable()
        run_closed_loop(aircraft, args.seconds)
        prof.disable()
        pstats.Stats(prof, stream=sys.stdout).sort_stats("tottime").print_stats(8)

    for label, t in (("bare JSBSim", t_bare), ("closed loop", t_cl)):
        print(f"{label:12s}: {steps / t:9.0f} steps/s, {args.seconds / t:7.0f} x real time ({profile.name})")
    print(f"closed-loop/bare ratio: {t_bare / t_cl:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
