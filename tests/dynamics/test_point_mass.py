"""The point-mass model (Eqs. 35-38 and 3D) and its two integrators."""

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from pncag_fdm.dynamics.point_mass import PointMass, rhs_continuous
from pncag_fdm.evaluation.metrics import summarize
from pncag_fdm.guidance.types import GuidanceCommand, Mode, normal_accel_enu
from pncag_fdm.sim.loop import run


def _fly_held(a_h, a_v, v_t, dt, t_end, gamma0=0.0):
    pm = PointMass(dt)
    pm.reset(position_m=(0.0, 0.0, 1000.0), speed_mps=150.0, psi_rad=0.3, gamma_rad=gamma0)
    v = pm.velocity()
    u = tuple(vi - ti for vi, ti in zip(v, v_t, strict=True))
    pm.set_command(GuidanceCommand(Mode.AVOIDANCE, 0, a_h, a_v, u))
    rows = pm.advance(round(t_end / dt))
    return np.asarray(rows)


def _reference(a_h, a_v, v_t, t_end, gamma0=0.0):
    """Eqs. (35)-(38) in 3D, the acceleration normal to the current v_rel, by solve_ivp."""

    def f(t, y):
        v = (y[3] * math.cos(y[5]) * math.cos(y[4]), y[3] * math.cos(y[5]) * math.sin(y[4]), y[3] * math.sin(y[5]))
        u = tuple(vi - ti for vi, ti in zip(v, v_t, strict=True))
        return rhs_continuous(y, normal_accel_enu(u, a_h, a_v))

    sol = solve_ivp(f, (0, t_end), [0.0, 0.0, 1000.0, 150.0, 0.3, gamma0], method="DOP853", rtol=1e-12, atol=1e-9)
    return sol.y[:, -1]


@pytest.mark.parametrize("a_h, a_v", [(0.8, 0.0), (0.0, 0.3), (0.5, -0.2)])
def test_fixed_step_matches_eqs_35_38(a_h, a_v):
    """A held command flown by the fixed-step model matches Eqs. (35)-(38) (1/v restored) integrated
    by solve_ivp: position within 1 mm after 60 s (RK4 at 0.01 s: error ~ h^4 * 60 s * |a|)."""
    v_t = (-40.0, 20.0, 0.0)
    rows = _fly_held(a_h, a_v, v_t, 0.01, 60.0)
    ref = _reference(a_h, a_v, v_t, 60.0)
    assert np.allclose(rows[-1, 1:4], ref[:3], atol=1e-3)
    speed = math.sqrt(sum(c * c for c in rows[-1, 4:7]))
    assert speed == pytest.approx(ref[3], rel=1e-9)


def test_speed_changes_as_eq_37_and_v_rel_is_constant():
    """Eq. (37): the ownship speed changes; with a normal to v_rel, |v_rel| is constant."""
    v_t = (-50.0, 0.0, 0.0)
    rows = _fly_held(0.6, 0.0, v_t, 0.01, 100.0)
    speed = np.linalg.norm(rows[:, 4:7], axis=1)
    vrel = np.linalg.norm(rows[:, 4:7] - np.array(v_t), axis=1)
    assert speed.max() - speed.min() > 1.0
    assert np.ptp(vrel) / vrel.mean() < 1e-12


def test_navigation_command_keeps_speed():
    """In navigation mode the reference is the ownship velocity: its speed stays constant."""
    pm = PointMass(0.01)
    s = pm.reset(position_m=(0.0, 0.0, 0.0), speed_mps=120.0, psi_rad=0.0, gamma_rad=0.0)
    pm.set_command(GuidanceCommand(Mode.NAVIGATION, None, 2.0, 0.5, s.velocity_mps))
    rows = np.asarray(pm.advance(3000))
    assert np.ptp(np.linalg.norm(rows[:, 4:7], axis=1)) < 1e-9


def test_fixed_step_agrees_with_continuous_law(paper_2d):
    """On every 2D paper case the fixed-step model with the law sampled at rate_hz and the
    continuous law (solve_ivp with events) agree within 1e-3 relative in minimum range and t_cpa."""
    for sc in paper_2d.values():
        a = summarize(run(sc, model="point-mass"))
        b = summarize(run(sc, model="point-mass-continuous"))
        assert a["min_range_m"] == pytest.approx(b["min_range_m"], rel=1e-3)
        assert a["t_cpa_s"] == pytest.approx(b["t_cpa_s"], rel=1e-3)
        assert a["mode_switches"] == b["mode_switches"]


def test_convergence_in_rate_and_step(paper_2d):
    """The sampled law converges to the continuous one as rate_hz grows, and the result does not
    depend on dt at a fixed rate (the exact-arc step): the error of the closest-approach range
    shrinks with the zero-order-hold period."""
    sc = paper_2d[3]
    ref = summarize(run(sc, model="point-mass-continuous"))["min_range_m"]
    errs = []
    for rate in (2.0, 5.0, 20.0):
        s = dataclasses.replace(sc, rate_hz=rate)
        errs.append(abs(summarize(run(s))["min_range_m"] - ref))
    assert errs[0] > errs[1] > errs[2]
    by_dt = [summarize(run(dataclasses.replace(sc, dt_s=dt)))["min_range_m"] for dt in (0.05, 0.01, 0.005)]
    # min range sampled every dt near a minimum of curvature v_rel^2 / R_p: sampling error < v^2 dt^2 / (8 R_p)
    vrel = 300.0
    for dt, m in zip((0.05, 0.01, 0.005), by_dt, strict=True):
        assert abs(m - by_dt[-1]) <= vrel**2 * dt**2 / (8 * 1000.0) + 1e-6


def test_continuous_model_stops_when_its_integrator_fails(monkeypatch):
    """A solve_ivp failure (status -1) is an error, not a mode switch to restart from."""
    import pncag_fdm.sim.continuous as cont
    from pncag_fdm.scenarios.loader import load_scenario

    def failing(fun, t_span, y0, **kw):
        sol = solve_ivp(fun, (t_span[0], t_span[0] + 1.0), y0, **kw)
        sol.status, sol.message = -1, "Required step size is less than spacing between numbers."
        return sol

    monkeypatch.setattr(cont, "solve_ivp", failing)
    with pytest.raises(RuntimeError, match="integrator failed at t = 1.000 s"):
        run(load_scenario("paper-2d-case1"), model="point-mass-continuous")
