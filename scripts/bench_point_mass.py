"""Benchmark: simulated seconds per wall second of the point-mass model on the paper cases.

For each paper case (fixed step ``--dt``, the law sampled at the scenario's rate) the full run
and its baseline are timed in turns (full, baseline, full, baseline, ...), so that a change of
the machine's load cannot tilt their ratio. The baseline is the bare integrator replaying the
very commands the law gave in that case, update by update, through the same integrator paths
(exact arcs for one-plane commands, RK4 for two), without the law, the information source or the
recording. Each case prints its real-time factor (best of ``--repeat``), the baseline's, and the
ratio full/baseline as the median of the repeats with its spread ``[min, max]``. Then the
slowest 3D case, ``point-mass 3D real-time factor: Y``, and last the slowest 2D case,
``point-mass real-time factor: X``.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import sys
import time

from pncag_fdm.dynamics.point_mass import PointMass
from pncag_fdm.guidance.registry import build_law
from pncag_fdm.scenarios.loader import load_scenario, shipped_scenarios
from pncag_fdm.sim.loop import run, simulate


class _Recording:
    """A guidance law that records every command of the law it wraps."""

    def __init__(self, law):
        self.law, self.name, self.commands = law, law.name, []

    def initial_memory(self):
        return self.law.initial_memory()

    def step(self, own, intruders, memory, t_s=None):
        cmd, memory = self.law.step(own, intruders, memory, t_s)
        self.commands.append(cmd)
        return cmd, memory


def _replay(sc, commands, n_steps: int) -> None:
    """The bare integrator flying ``commands``, one per guidance update, for ``n_steps`` steps."""
    pm = PointMass(sc.dt_s, wind_enu_mps=sc.wind_mps)
    o = sc.ownship
    pm.reset(position_m=o.position_m, speed_mps=o.speed_mps, psi_rad=o.psi_rad, gamma_rad=o.gamma_rad)
    per_update = sc.steps_per_update
    done = 0
    for cmd in commands:
        if done >= n_steps:
            break
        pm.set_command(cmd)
        pm.advance(min(per_update, n_steps - done))
        done += per_update


def _timed(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="timed pairs per case (default 5)")
    ap.add_argument("--dt", type=float, default=0.01, help="integration step, s (default 0.01)")
    ap.add_argument("--cases", nargs="*", default=None, help="scenario names (default: every paper case)")
    args = ap.parse_args(argv)
    if args.repeat < 1 or not args.dt > 0.0:
        ap.error("--repeat must be at least 1 and --dt positive")
    names = args.cases or [n for n in shipped_scenarios() if n.startswith("paper-")]
    worst = {"2d": float("inf"), "3d": float("inf")}
    for name in names:
        sc = dataclasses.replace(load_scenario(name), dt_s=args.dt)
        recording = _Recording(build_law(sc))
        result = simulate(sc, PointMass(sc.dt_s, wind_enu_mps=sc.wind_mps), law=recording, model_name="point-mass")
        sim_s, steps, commands = float(result.t[-1]), len(result.t) - 1, recording.commands
        full, bare = [], []
        for _ in range(args.repeat):
            full.append(_timed(lambda sc=sc: run(sc, model="point-mass")))
            bare.append(_timed(lambda sc=sc, c=commands, n=steps: _replay(sc, c, n)))
        ratios = [b / f for f, b in zip(full, bare, strict=True)]
        rtf = sim_s / min(full)
        law = sc.guidance.law
        worst[law] = min(worst[law], rtf)
        print(
            f"{name:24s} simulated {sim_s:7.1f} s  wall {min(full) * 1e3:7.1f} ms  real-time factor {rtf:7.0f}  "
            f"bare integrator {sim_s / min(bare):7.0f}  full/bare {statistics.median(ratios):.3f} "
            f"[{min(ratios):.3f}, {max(ratios):.3f}]"
        )
    if worst["3d"] < float("inf"):
        print(f"point-mass 3D real-time factor: {worst['3d']:.0f}")
    if worst["2d"] < float("inf"):
        print(f"point-mass real-time factor: {worst['2d']:.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
