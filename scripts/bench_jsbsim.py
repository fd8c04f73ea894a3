"""Benchmark: bare JSBSim against the full closed-loop encounter, same airframe, same simulated time.

    python scripts/bench_jsbsim.py [--profile f16] [--scenario paper-2d-case2] [--profile-hot]

In one process:
(a) the wheel's model, trimmed at the scenario's speed and altitude, stepped by bare
    ``FGFDMExec.run()`` for the encounter's simulated time;
(b) the full closed-loop encounter (:func:`pncag_fdm.simulation.run`, model jsbsim: the
    PNCAG law at the guidance rate, the autopilot inside JSBSim, the recording), on a
    reused FDM, best of ``--repeat``;
(c) the autopilot alone flying a scripted 20 Hz command for the same time
    (:func:`run_autopilot_only`), which separates the autopilot's cost from the loop's;
(d) the encounter of (b) on tracks (``--sensor``, default radar, seed 0), for the cost of the
    sensors and the tracker.
It prints the rates, the wall time of one 3D paper case end to end, and last
``closed-loop/bare ratio: R`` (rate of (b) over rate of (a)).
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


def run_bare(model: str, seconds: float, speed_mps: float = SPEED_MPS, alt_m: float = ALT_M) -> float:
    """Wall time of bare ``run()`` steps for ``seconds`` of simulated time, trimmed at ``speed_mps``, ``alt_m``."""
    jsbsim = _jsbsim()
    fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())
    fdm.load_model(model)
    fdm.disable_output()
    fdm.set_dt(DT_S)
    fdm["ic/h-sl-ft"] = alt_m / FT
    fdm["ic/vt-fps"] = speed_mps / FT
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


def run_autopilot_only(aircraft: JSBSimAircraft, seconds: float) -> float:
    """Wall time of flying ``seconds`` with the 20 Hz command of :func:`command_of_time`.

    Each guidance update reads the state, sets the command and takes 6 ``step()`` calls,
    as the simulation loop does.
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


def run_encounter(aircraft: JSBSimAircraft, name: str, sensor: str | None = None) -> tuple[float, float]:
    """Wall time and simulated time of one full closed-loop encounter on ``aircraft``."""
    from pncag_fdm.scenarios.loader import load_scenario
    from pncag_fdm.simulation import run

    sc = load_scenario(name)
    t0 = time.perf_counter()
    result = run(sc, model="jsbsim", aircraft=aircraft, sensor=sensor, seed=0)
    return time.perf_counter() - t0, float(result.t[-1])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--profile", default="f16", help="airframe profile (default f16)")
    parser.add_argument("--scenario", default="paper-2d-case2", help="encounter of (b) (default paper-2d-case2)")
    parser.add_argument("--scenario-3d", default="paper-3d-case1-fig16", help="3D case timed end to end")
    parser.add_argument("--repeat", type=int, default=3, help="runs of (a) and (b), best taken (default 3)")
    parser.add_argument("--profile-hot", action="store_true", help="cProfile the closed-loop encounter")
    parser.add_argument("--sensor", default="radar", help="information source of the tracked run (d) (default radar)")
    args = parser.parse_args(argv)
    from pncag_fdm.scenarios.loader import load_scenario

    profile = load_profile(args.profile)
    sc = load_scenario(args.scenario)
    aircraft = JSBSimAircraft(profile, frame=LocalFrame(sc.origin_lat_deg, sc.origin_lon_deg), dt_s=DT_S)
    t_cl, sim_s = min(run_encounter(aircraft, args.scenario) for _ in range(args.repeat))
    steps = int(round(sim_s / DT_S))
    t_bare = min(
        run_bare(profile.jsbsim_model, sim_s, sc.ownship.speed_mps, sc.ownship.position_m[2])
        for _ in range(args.repeat)
    )
    t_ap = min(run_autopilot_only(aircraft, sim_s) for _ in range(args.repeat))
    t_tr, sim_tr = min(run_encounter(aircraft, args.scenario, args.sensor) for _ in range(args.repeat))
    if args.profile_hot:
        prof = cProfile.Profile()
        prof.enable()
        run_encounter(aircraft, args.scenario)
        prof.disable()
        pstats.Stats(prof, stream=sys.stdout).sort_stats("tottime").print_stats(12)
    t_3d, sim_3d = run_encounter(aircraft, args.scenario_3d)

    for label, t in (("(a) bare JSBSim", t_bare), ("(b) closed loop", t_cl), ("(c) autopilot only", t_ap)):
        print(
            f"{label:20s}: {steps / t:9.0f} steps/s, {sim_s / t:7.0f} x real time "
            f"({profile.name}, {args.scenario}, {sim_s:.1f} s simulated)"
        )
    label = f"(d) on {args.sensor} tracks"
    print(f"{label:20s}: {sim_tr / DT_S / t_tr:9.0f} steps/s, {sim_tr / t_tr:7.0f} x real time")
    print(f"autopilot-only/bare ratio: {t_bare / t_ap:.2f}")
    print(
        f"tracked/perfect-information closed loop: {(sim_tr / t_tr) / (sim_s / t_cl):.2f} "
        f"(closed-loop/bare on tracks: {(sim_tr / t_tr) / (sim_s / t_bare):.2f})"
    )
    print(f"3D case {args.scenario_3d} end to end: {t_3d:.2f} s wall for {sim_3d:.1f} s simulated")
    print(f"closed-loop/bare ratio: {t_bare / t_cl:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
