"""Benchmark: simulated seconds per wall second of the point-mass model on the paper cases.

For each paper case, the fixed-step model at dt = 0.01 s with the law sampled at the
scenario's rate is run (best of --repeat), and its real-time factor printed, together
with its ratio to a baseline measured in the same process: the bare integrator flying
a held command for the same number of steps, without guidance or recording overhead.
Then the slowest 3D case, ``point-mass 3D real-time factor: Y``, and last the slowest
2D case, ``point-mass real-time factor: X`` (the 2D cases are the figure the point-mass
speed target is set on; the 3D law costs more per update).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time

from pncag_fdm.dynamics.point_mass import PointMass
from pncag_fdm.guidance.types import GuidanceCommand, Mode
from pncag_fdm.scenarios.loader import load_scenario, shipped_scenarios
from pncag_fdm.simulation import run


def _best(fn, repeat):
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def _bare(n_steps, dt, per_update):
    pm = PointMass(dt)
    s = pm.reset(position_m=(0.0, 0.0, 5000.0), speed_mps=150.0, psi_rad=0.0, gamma_rad=0.0)
    cmd = GuidanceCommand(Mode.AVOIDANCE, 0, 0.5, 0.0, (s.velocity_mps[0] + 50.0, s.velocity_mps[1], 0.0))
    done = 0
    while done < n_steps:
        pm.set_command(cmd)
        pm.advance(min(per_update, n_steps - done))
        done += per_update


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="runs per case, best taken (default 3)")
    ap.add_argument("--dt", type=float, default=0.01, help="integration step, s (default 0.01)")
    ap.add_argument("--cases", nargs="*", default=None, help="scenario names (default: every paper case)")
    args = ap.parse_args(argv)
    names = args.cases or [n for n in shipped_scenarios() if n.startswith("paper-")]
    worst = {"2d": float("inf"), "3d": float("inf")}
    for name in names:
        sc = dataclasses.replace(load_scenario(name), dt_s=args.dt)
        wall, result = _best(lambda sc=sc: run(sc, model="point-mass"), args.repeat)
        sim_s = float(result.t[-1])
        steps = len(result.t) - 1
        base, _ = _best(lambda steps=steps, sc=sc: _bare(steps, args.dt, sc.steps_per_update), args.repeat)
        rtf = sim_s / wall
        law = sc.guidance.law
        worst[law] = min(worst[law], rtf)
        print(
            f"{name:24s} simulated {sim_s:8.1f} s  wall {wall * 1e3:8.1f} ms  real-time factor {rtf:8.0f}  "
            f"bare integrator {sim_s / base:8.0f}  full/bare {base / wall:5.2f}"
        )
    if worst["3d"] < float("inf"):
        print(f"point-mass 3D real-time factor: {worst['3d']:.0f}")
    if worst["2d"] < float("inf"):
        print(f"point-mass real-time factor: {worst['2d']:.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
