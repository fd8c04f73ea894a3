"""A guidance law evaluated continuously on the point-mass model, integrated with :func:`scipy.integrate.solve_ivp`.

The law is evaluated at every right-hand-side call (no zero-order hold) on the state
``(x, y, z, v, psi, gamma)`` of :func:`~pncag_fdm.dynamics.point_mass.rhs_continuous`.
The law's memory (mode, threat, side, plane) is constant over a segment; a segment
ends at an event where the memory would change (entering or leaving avoidance, a
new threat) or at the goal. This is the reference the fixed-step model with a
sampled law (:class:`~pncag_fdm.dynamics.point_mass.PointMass`) converges to as the
guidance rate and step grow finer.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

from ..core.errors import ScenarioError
from ..core.frames import velocity_from_angles
from ..core.state import AircraftState
from ..dynamics.point_mass import rhs_continuous
from ..guidance.protocol import GuidanceLaw
from ..scenarios.loader import Scenario
from .result import SimulationResult, build_result, command_row
from .seams import TruthSource


def _own(y) -> AircraftState:
    return AircraftState((float(y[0]), float(y[1]), float(y[2])), velocity_from_angles(y[3], y[4], y[5]))


def simulate_continuous(
    scenario: Scenario, law: GuidanceLaw, *, rtol: float = 1e-10, atol: float = 1e-8, max_step_s: float = 1.0
) -> SimulationResult:
    """Fly ``scenario`` with ``law`` evaluated continuously, on perfect information; samples every ``scenario.dt_s``.

    Raises
    ------
    ScenarioError
        For a scenario with wind: this model flies in still air only.
    """
    if any(scenario.wind_mps):
        raise ScenarioError(
            f"{scenario.path}: key 'environment.wind_mps': the point-mass-continuous model flies in still air "
            f"only, got {list(scenario.wind_mps)} (use the point-mass or jsbsim model)"
        )
    source = TruthSource(scenario.intruders)
    o = scenario.ownship

    def truth(t):
        return source(t, None)

    y = np.array([*o.position_m, o.speed_mps, o.psi_rad, o.gamma_rad], dtype=float)
    t = 0.0
    memory = law.step(_own(y), truth(0.0), law.initial_memory())[1]
    gx, gy, gz = o.goal_m
    grid_dt = scenario.dt_s
    rows: list[tuple] = []
    cmds: list[tuple] = []
    end_reason = "duration"
    next_k = 0
    while True:
        mem = memory

        def rhs(tt, yy, mem=mem):
            cmd, _ = law.step(_own(yy), truth(tt), mem)
            return rhs_continuous(yy, cmd.accel_enu())

        def switch(tt, yy, mem=mem):
            return 1.0 if law.step(_own(yy), truth(tt), mem)[1] == mem else -1.0

        def goal(tt, yy):
            return math.dist((yy[0], yy[1], yy[2]), (gx, gy, gz)) - scenario.goal_radius_m

        switch.terminal = True
        goal.terminal = True
        goal.direction = -1.0
        sol = solve_ivp(
            rhs,
            (t, scenario.duration_s),
            y,
            method="DOP853",
            rtol=rtol,
            atol=atol,
            max_step=max_step_s,
            events=[switch, goal],
            dense_output=True,
        )
        t_end = float(sol.t[-1])
        while next_k * grid_dt <= t_end + 1e-12:
            tk = min(next_k * grid_dt, t_end)
            yk = sol.sol(tk)
            own = _own(yk)
            rows.append((tk, *own.position_m, *own.velocity_mps))
            cmd, _ = law.step(own, truth(tk), mem)
            cmds.append(command_row(cmd, cmd.accel_enu()))
            next_k += 1
        if sol.status == 0:
            break
        if sol.status < 0:  # the integrator failed (not an event): stop rather than restart it
            raise RuntimeError(f"the continuous model's integrator failed at t = {t_end:.3f} s: {sol.message}")
        y = sol.y[:, -1].copy()
        t = t_end
        if len(sol.t_events[1]):
            end_reason = "goal"
            own = _own(y)
            rows.append((t, *own.position_m, *own.velocity_mps))
            cmds.append(cmds[-1])
            break
        new = law.step(_own(y), truth(t), mem)[1]
        if new == mem:
            # the root lies a rounding error before the switch: step across it with the old memory
            h = 1e-6
            y = y + h * np.asarray(rhs(t, y))
            t += h
            new = law.step(_own(y), truth(t), mem)[1]
        memory = new
    # one command row per sample: the law evaluated at the sample itself
    result = build_result(scenario, "point-mass-continuous", rows, np.asarray(cmds, dtype=float), end_reason)
    result.info["avoidance"] = law.name
    return result
