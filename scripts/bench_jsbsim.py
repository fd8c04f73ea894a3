"""Benchmark: bare JSBSim against the full closed-loop encounter, same airframe, same simulated time.

    python scripts/bench_jsbsim.py [--profile f16] [--scenario paper-2d-case2] [--profile-hot]

In one process:
(a) the wheel's model, trimmed at the scenario's speed and altitude, stepped by bare
    ``FGFDMExec.run()`` for the encounter's simulated time;
(b) the full closed-loop encounter (:func:`pncag_fdm.sim.loop.run`, model jsbsim: the
    PNCAG law at the guidance rate, the autopilot inside JSBSim, the recording), on a
    reused FDM, best of ``--repeat``: on the scalar loop (the law in Python, ``pncag run``), on the
    JSBSim loop with the law's update compiled (``pncag run --compiled-update``: the same flight and
    result), and on that loop without the airframe's telemetry (a campaign's flight);
(c) the autopilot alone flying a scripted 20 Hz command for the same time
    (:func:`run_autopilot_only`), which separates the autopilot's cost from the loop's;
(d) the encounter of (b) on tracks (``--sensor``, default radar, seed 0), for the cost of the
    sensors and the tracker;
(e) the wrapped model with the autopilot engaged stepped by bare ``run()`` calls
    (:func:`run_system_only`): (e) - (a) is the autopilot system's cost inside JSBSim, and
    (b) - (e) over the guidance updates the Python side's (state read, law, recording).
The five are timed in turns, ``--repeat`` rounds of (a)-(e), so that a change of the
machine's load cannot tilt a ratio; each ratio is the median over the rounds with its spread
``[min, max]``. Then (b) again with its parts timed (:func:`python_parts`): the law, the information
source, the command, the state and record reads, the loop, the result, and JSBSim's frames. Then a
real ``pncag run`` of a 3D paper case in a new process, end to end (interpreter start, imports, model
load, trim, the flight and the writing of its folder). The last line is ``closed-loop/bare ratio: R``
(rate of (b) with the update compiled over rate of (a), the median); the lines before it give the scalar
loop's and the campaign flight's.
"""

from __future__ import annotations

import argparse
import cProfile
import math
import pstats
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from pncag_fdm.core.geodesy import LocalFrame
from pncag_fdm.core.units import FT
from pncag_fdm.fdm.aircraft import JSBSimAircraft
from pncag_fdm.fdm.model import jsbsim_module, model_file
from pncag_fdm.fdm.profile import load_profile

DT_S = 1.0 / 120.0
SPEED_MPS = 150.0
ALT_M = 5490.0
GUIDANCE_STEPS = 6  # 20 Hz


def run_bare(model: str, seconds: float, speed_mps: float = SPEED_MPS, alt_m: float = ALT_M) -> float:
    """Wall time of bare ``run()`` steps for ``seconds`` of simulated time, trimmed at ``speed_mps``, ``alt_m``."""
    jsbsim = jsbsim_module()
    root = Path(jsbsim.get_default_root_dir())
    fdm = jsbsim.FGFDMExec(str(root))
    fdm.set_debug_level(0)
    model_xml = model_file(model, root)  # the wheel's model or the project's own (aircraft/<model>/)
    fdm.set_aircraft_path(str(model_xml.parent.parent))
    fdm.set_engine_path(str(root / "engine"))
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


def run_autopilot_only(
    aircraft: JSBSimAircraft, seconds: float, speed_mps: float = SPEED_MPS, alt_m: float = ALT_M
) -> float:
    """Wall time of flying ``seconds`` with the 20 Hz command of :func:`command_of_time`.

    Each guidance update reads the state, sets the command and takes 6 ``step()`` calls,
    as the simulation loop does.
    """
    aircraft.reset(position_m=(0.0, 0.0, alt_m), speed_mps=speed_mps, psi_rad=math.pi / 2, gamma_rad=0.0)
    n_updates = int(round(seconds / (GUIDANCE_STEPS * aircraft.dt_s)))
    step = aircraft.step
    t0 = time.perf_counter()
    for k in range(n_updates):
        aircraft.state()
        aircraft.set_command(accel_enu_mps2=command_of_time(k * GUIDANCE_STEPS * aircraft.dt_s))
        for _ in range(GUIDANCE_STEPS):
            step()
    return time.perf_counter() - t0


def run_system_only(
    aircraft: JSBSimAircraft, seconds: float, speed_mps: float = SPEED_MPS, alt_m: float = ALT_M
) -> float:
    """Wall time of ``seconds`` of bare ``run()`` steps of the wrapped model, autopilot engaged.

    No Python per step but the call: a held 1 m/s^2 turn command, so that every channel of
    the autopilot system works. Against (a) it is the cost of the system inside JSBSim.
    """
    aircraft.reset(position_m=(0.0, 0.0, alt_m), speed_mps=speed_mps, psi_rad=math.pi / 2, gamma_rad=0.0)
    aircraft.set_command(accel_enu_mps2=(0.0, 1.0, 0.0))
    run = aircraft._fdm.run
    n = int(round(seconds / aircraft.dt_s))
    t0 = time.perf_counter()
    for _ in range(n):
        run()
    return time.perf_counter() - t0


def run_encounter(
    aircraft: JSBSimAircraft, name: str, sensor: str | None = None, compiled: bool = False, telemetry: bool = True
) -> tuple[float, float]:
    """Wall time and simulated time of one full closed-loop encounter on ``aircraft``: the scalar loop with the law
    in Python, or (``compiled``) the JSBSim loop with the law's update compiled
    (:func:`pncag_fdm.studies.compiled.jsbsim_loop.simulate_jsbsim`, ``pncag run --compiled-update``), with or
    without the airframe's telemetry (a campaign flight records none)."""
    from pncag_fdm.scenarios.loader import load_scenario
    from pncag_fdm.sim.loop import run
    from pncag_fdm.studies.compiled.jsbsim_loop import simulate_jsbsim
    from pncag_fdm.studies.compiled.steps import compiled_law

    sc = load_scenario(name)
    how = {"law": compiled_law(sc), "flight": simulate_jsbsim} if compiled else {}
    t0 = time.perf_counter()
    result = run(sc, model="jsbsim", aircraft=aircraft, sensor=sensor, seed=0, telemetry=telemetry, **how)
    return time.perf_counter() - t0, float(result.t[-1])


class _Proxy:
    """``obj`` with some of its methods replaced by ``methods`` (``__call__`` among them, for a callable)."""

    def __init__(self, obj, **methods) -> None:
        self._obj = obj
        self._methods = methods

    def __call__(self, *args, **kwargs):
        return self._methods["__call__"](*args, **kwargs)

    def __getattr__(self, name):
        return self._methods[name] if name in self._methods else getattr(self._obj, name)


class _Parts:
    """Exclusive wall time of selected functions (time in a part less the parts it calls)."""

    def __init__(self) -> None:
        self.total: dict[str, float] = {}
        self._stack: list[float] = []

    def wrap(self, part: str, fn):
        def timed(*args, **kwargs):
            t0 = time.perf_counter()
            self._stack.append(0.0)
            try:
                return fn(*args, **kwargs)
            finally:
                dt = time.perf_counter() - t0
                inner = self._stack.pop()
                self.total[part] = self.total.get(part, 0.0) + dt - inner
                if self._stack:
                    self._stack[-1] += dt

        return timed


def python_parts(
    aircraft: JSBSimAircraft, name: str, sensor: str | None = None, compiled: bool = False
) -> tuple[dict[str, float], int]:
    """Where one closed-loop encounter's time goes: each part's exclusive wall time (s) and the guidance updates.

    The parts: ``frames`` (JSBSim's steps with the envelope check, :meth:`JSBSimAircraft.run`), ``law`` (the
    law's step; with ``compiled``, its compiled update with the command's bound and projection), ``source`` (the
    information source), ``command`` (the command bounded, projected and written; with ``compiled``, written),
    ``state and record`` (the state and the per-update sample read from JSBSim), ``result`` (the arrays and columns
    built after the flight) and ``loop`` (the rest of :func:`pncag_fdm.sim.loop.simulate`, or of
    :func:`~pncag_fdm.studies.compiled.jsbsim_loop.simulate_jsbsim`). Each timed call adds the timer's own cost
    (about a microsecond) to its part.
    """
    from unittest import mock

    import pncag_fdm.sim.loop as loop
    import pncag_fdm.studies.compiled.jsbsim_loop as lean
    from pncag_fdm.core.randomness import RunSeeds
    from pncag_fdm.fdm.ownship import JSBSimOwnship
    from pncag_fdm.guidance.registry import build_law
    from pncag_fdm.scenarios.loader import load_scenario
    from pncag_fdm.sim.sources import information_source
    from pncag_fdm.studies.compiled.steps import compiled_law, update_into

    sc = load_scenario(name)
    parts = _Parts()
    source = information_source(sc, sensor, RunSeeds(0, ())) or loop.truth_source(sc)
    source = _Proxy(source, __call__=parts.wrap("source", source))
    own = JSBSimOwnship(aircraft.profile, frame=aircraft.frame, along_track=sc.along_track, aircraft=aircraft)
    patches = [
        mock.patch.object(JSBSimAircraft, "run", parts.wrap("frames", JSBSimAircraft.run)),
        mock.patch.object(JSBSimAircraft, "sample", parts.wrap("state and record", JSBSimAircraft.sample)),
        mock.patch.object(JSBSimAircraft, "state", parts.wrap("state and record", JSBSimAircraft.state)),
        mock.patch.object(JSBSimAircraft, "set_command", parts.wrap("command", JSBSimAircraft.set_command)),
        mock.patch.object(JSBSimOwnship, "set_command", parts.wrap("command", JSBSimOwnship.set_command)),
        mock.patch.object(JSBSimOwnship, "write_command", parts.wrap("command", JSBSimOwnship.write_command)),
        mock.patch.object(loop, "build_result", parts.wrap("result", loop.build_result)),
        mock.patch.object(lean, "update_into", lambda law: parts.wrap("law", update_into(law))),
    ]
    for p in patches:
        p.start()
    try:
        if compiled:
            simulate = parts.wrap("loop", lean.simulate_jsbsim)
            result = simulate(sc, own, law=compiled_law(sc), model_name="jsbsim", intruder_source=source)
        else:
            law = build_law(sc, None)
            law = _Proxy(law, step=parts.wrap("law", law.step))
            simulate = parts.wrap("loop", loop.simulate)
            result = simulate(sc, own, law=law, model_name="jsbsim", intruder_source=source)
    finally:
        for p in reversed(patches):
            p.stop()
    return parts.total, len(result.columns["t_s"]) - 1  # one row per guidance update, and the initial one


def _ratio(num: list[float], den: list[float]) -> str:
    """Median and spread over the rounds of the rate ratio whose wall times are ``den`` / ``num``."""
    r = [d / n for n, d in zip(num, den, strict=True)]
    return f"{statistics.median(r):.2f} [{min(r):.2f}, {max(r):.2f}]"


def run_cli_end_to_end(name: str) -> float:
    """Wall time of ``pncag run NAME --out DIR`` in a new Python process."""
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "pncag_fdm", "run", name, "--out", str(Path(tmp) / "run")],
            check=True,
            capture_output=True,
        )
        return time.perf_counter() - t0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--profile", default="f16", help="airframe profile (default f16)")
    parser.add_argument("--scenario", default="paper-2d-case2", help="encounter of (b) (default paper-2d-case2)")
    parser.add_argument("--scenario-3d", default="paper-3d-case1-fig16", help="3D case run end to end")
    parser.add_argument("--repeat", type=int, default=3, help="rounds of (a)-(e) (default 3)")
    parser.add_argument("--profile-hot", action="store_true", help="cProfile the closed-loop encounter")
    parser.add_argument("--sensor", default="radar", help="information source of the tracked run (d) (default radar)")
    args = parser.parse_args(argv)
    if args.repeat < 1:
        parser.error("--repeat must be at least 1")
    from pncag_fdm.scenarios.loader import load_scenario

    profile = load_profile(args.profile)
    sc = load_scenario(args.scenario)
    aircraft = JSBSimAircraft(profile, frame=LocalFrame(sc.origin_lat_deg, sc.origin_lon_deg), dt_s=DT_S)
    _, sim_s = run_encounter(aircraft, args.scenario)  # warm-up, and the simulated time
    run_encounter(aircraft, args.scenario, compiled=True)  # compiled, or loaded from numba's cache
    steps = int(round(sim_s / DT_S))
    t_bare, t_cl, t_ap, t_tr, t_sys, t_cu, t_cf = [], [], [], [], [], [], []
    v0, h0 = sc.ownship.speed_mps, sc.ownship.position_m[2]
    for _ in range(args.repeat):
        t_bare.append(run_bare(profile.jsbsim_model, sim_s, v0, h0))
        t_cl.append(run_encounter(aircraft, args.scenario)[0])
        t_cu.append(run_encounter(aircraft, args.scenario, compiled=True)[0])
        t_cf.append(run_encounter(aircraft, args.scenario, compiled=True, telemetry=False)[0])
        t_ap.append(run_autopilot_only(aircraft, sim_s, v0, h0))
        wall, sim_tr = run_encounter(aircraft, args.scenario, args.sensor)
        t_tr.append(wall)
        t_sys.append(run_system_only(aircraft, sim_s, v0, h0))
    if args.profile_hot:
        prof = cProfile.Profile()
        prof.enable()
        run_encounter(aircraft, args.scenario)
        prof.disable()
        pstats.Stats(prof, stream=sys.stdout).sort_stats("tottime").print_stats(12)
    t_e2e = run_cli_end_to_end(args.scenario_3d)
    sim_3d = load_scenario(args.scenario_3d)
    for label, t in (("(a) bare JSBSim", t_bare), ("(b) closed loop", t_cl), ("(c) autopilot only", t_ap)):
        print(
            f"{label:20s}: {steps / min(t):9.0f} steps/s, {sim_s / min(t):7.0f} x real time "
            f"({profile.name}, {args.scenario}, {sim_s:.1f} s simulated, best of {args.repeat})"
        )
    label = f"(d) on {args.sensor} tracks"
    print(f"{label:20s}: {sim_tr / DT_S / min(t_tr):9.0f} steps/s, {sim_tr / min(t_tr):7.0f} x real time")
    print(f"autopilot-only/bare ratio: {_ratio(t_ap, t_bare)}")
    per_step = 1e6 / steps
    sys_us = [(s - b) * per_step for s, b in zip(t_sys, t_bare, strict=True)]
    n_updates = steps / GUIDANCE_STEPS
    py_us = [(c - s) * 1e6 / n_updates for c, s in zip(t_cl, t_sys, strict=True)]
    print(
        f"bare step {statistics.median(t_bare) * per_step:.1f} us; the autopilot system adds "
        f"{statistics.median(sys_us):.1f} us per step [{min(sys_us):.1f}, {max(sys_us):.1f}] "
        f"(system-only/bare ratio {_ratio(t_sys, t_bare)}); the Python side of the loop "
        f"{statistics.median(py_us):.1f} us per guidance update [{min(py_us):.1f}, {max(py_us):.1f}]"
    )
    print(f"tracked/perfect-information closed loop: {_ratio(t_tr, t_cl)}")
    names = ("law", "source", "command", "state and record", "loop", "result", "frames")
    for compiled in (False, True):
        runs = [python_parts(aircraft, args.scenario, compiled=compiled) for _ in range(args.repeat)]
        best = {k: min(total.get(k, 0.0) / n for total, n in runs) * 1e6 for k in names}
        which = "the update compiled" if compiled else "the scalar loop"
        print(
            f"by part, {which}, us per guidance update (the least of the rounds; each timed call adds about 1 us): "
            + ", ".join(f"{k} {best[k]:.1f}" for k in names[:-1])
            + f"; JSBSim's {GUIDANCE_STEPS} frames with the envelope check {best['frames']:.1f}"
        )
    print(f"autopilot loops: every {aircraft.autopilot_execrate} frames ({aircraft.autopilot_rate_hz:.0f} Hz)")
    print(
        f"pncag run {args.scenario_3d} --out DIR, end to end in a new process: {t_e2e:.2f} s wall "
        f"(up to {sim_3d.duration_s:.0f} s simulated)"
    )
    print(f"closed-loop/bare ratio, the scalar loop (the law in Python, pncag run): {_ratio(t_cl, t_bare)}")
    print(
        f"closed-loop/bare ratio, the update compiled without telemetry (a campaign's flight): {_ratio(t_cf, t_bare)}"
    )
    r = _ratio(t_cu, t_bare)
    print(f"closed-loop/bare ratio: {r.split()[0]} (spread {r.split(' ', 1)[1]}; the update compiled, the same flight "
          "and result as the scalar loop's: pncag run --compiled-update)")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
