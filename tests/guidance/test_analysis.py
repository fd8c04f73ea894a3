"""Tests of pncag_fdm.guidance.analysis: every closed form checked against its defining equation.

Equation numbers refer to Han, Bang, Yoo, IJCAS 7(4), 2009 (paper/pncag_paper.txt).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad, solve_ivp

from pncag_fdm.guidance import analysis as an

# Reference geometry (module docstring): R_T = 11 km, R_p = 1 km, N = 3, v_rel at the intruder.
RP = 1000.0
RT0 = 11000.0
R0 = math.sqrt(RT0**2 - RP**2)
G0 = math.asin(RP / RT0)


# --------------------------------------------------------------------------- sympy helpers
def _sym_cubic():
    """Solve Eq. (28) with the boundary conditions of Section 4.2 symbolically."""
    g0, gf, R, z = sp.symbols("gamma0 gammaf R z", real=True)
    d = sp.symbols("d0:4")
    x = d[3] * z**3 + d[2] * z**2 + d[1] * z + d[0]
    gam = sp.diff(x, z)  # Eq. (30)
    sol = sp.solve([x.subs(z, 0), gam.subs(z, 0) - g0, x.subs(z, R), gam.subs(z, R) - gf], d, dict=True)[0]
    return (g0, gf, R, z), sol, x.subs(sol), gam.subs(sol)


def _sym_gamma():
    """Derive Gamma of (32)-(33): average over z of cos-series minus the R_p term, over v_rel."""
    (g0, gf, R, z), _, _, gam = _sym_cubic()
    rp, n, v = sp.symbols("R_p N v_rel", positive=True)
    gamma_dot = v * sp.diff(gam, z)  # d gamma/dt = v_rel d gamma/dz (z_dot = v_rel)
    vc = v * (1 - gam**2 / 2 + gam**4 / 24) - rp / (n - 1) * gamma_dot  # (31) with (33)
    vbar = sp.integrate(sp.expand(vc), (z, 0, R)) / R  # (32)
    return (g0, gf, R, rp, n), sp.simplify(vbar / v)


def _printed_gamma(eq: str, g0, gf, R, rp, n):
    """Gamma exactly as printed: in Eq. (5), or inside the brackets of Eq. (34)."""
    common = 1 - (g0**2 + gf**2) / 15 + g0 * gf / 30 + (g0**4 + gf**4) / 420 + rp / (R * (n - 1)) * (g0 - gf)
    if eq == "5":
        return common - g0 * gf * (g0**4 + gf**4 - g0 * gf) / 840
    return common - g0 * gf * (g0**2 + gf**2 - g0 * gf) / 80


# --------------------------------------------------------------------------- Section 4.2 cubic
def test_cubic_coefficients_from_boundary_conditions():
    (g0, gf, R, _), sol, _, _ = _sym_cubic()
    d = sp.symbols("d0:4")
    vals = {g0: 0.11, gf: -0.04, R: 9000.0}
    got = an.cubic_coefficients(0.11, -0.04, 9000.0)
    for k in range(4):
        # exact rational expressions evaluated in double precision: agree to rounding
        assert got[k] == pytest.approx(float(sol[d[k]].subs(vals)), rel=1e-14, abs=1e-18)
    # the printed d2 = -(2 gamma_f + gamma_0)/R (Section 4.2) is not the solution
    assert sp.simplify(sol[d[2]] - (-(2 * gf + g0) / R)) != 0
    x, gam = an.cubic_path([0.0, 9000.0], 0.11, -0.04, 9000.0)
    np.testing.assert_allclose(x, [0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(gam, [0.11, -0.04], rtol=1e-14)


def test_printed_d2_violates_boundary_conditions_and_changes_gamma():
    """Discrepancy 1: the printed d2 gives x(R) = R(g0 - gf) and gamma(R) = 2 g0 - gf."""
    g0, gf = G0, an.final_gamma(G0, 3.0)
    d0, d1, _, d3 = an.cubic_coefficients(g0, gf, R0)
    d2p = -(2 * gf + g0) / R0  # as printed
    assert d3 * R0**3 + d2p * R0**2 + d1 * R0 + d0 == pytest.approx(R0 * (g0 - gf), rel=1e-12)
    assert 3 * d3 * R0**2 + 2 * d2p * R0 + d1 == pytest.approx(2 * g0 - gf, rel=1e-12)

    # Average (32)-(33) over the printed cubic, by quadrature: Gamma drops by 0.02177 (module doc).
    def vc_printed(u):
        gam = g0 + 2 * d2p * R0 * u + 3 * d3 * R0**2 * u**2
        dgam_du = 2 * d2p * R0 + 6 * d3 * R0**2 * u
        return 1 - gam**2 / 2 + gam**4 / 24 - RP / (3.0 - 1) * dgam_du / R0

    gamma_printed = quad(vc_printed, 0.0, 1.0, epsabs=1e-12, epsrel=1e-12)[0]
    gamma = an.approach_speed_factor(g0, gf, R0, RP, 3.0)
    assert gamma == pytest.approx(1.0054042373850, abs=1e-12)  # value quoted in the module docstring
    assert gamma_printed - gamma == pytest.approx(-0.0217655, abs=1e-7)  # quoted in the docstring


# --------------------------------------------------------------------------- Gamma, Eqs. (5), (32)-(34)
def test_gamma_closed_form_matches_sympy_derivation():
    (g0, gf, R, rp, n), gam_sym = _sym_gamma()
    f = sp.lambdify((g0, gf, R, rp, n), gam_sym, "math")
    for args in [(G0, -G0 / 2, R0, RP, 3.0), (0.3, -0.1, 5000.0, 800.0, 4.0), (-0.2, 0.35, 2e4, 1500.0, 2.5)]:
        # same polynomial, evaluated two ways: agreement to a few ulps
        assert an.approach_speed_factor(*args) == pytest.approx(f(*args), rel=1e-14)
    # the derived form, written out, is identically the sympy result
    derived = (
        1
        - (g0**2 + gf**2) / 15
        + g0 * gf / 30
        + (g0**4 + gf**4) / 420
        - g0 * gf * (g0**2 - g0 * gf + gf**2) / 840
        + rp / (R * (n - 1)) * (g0 - gf)
    )
    assert sp.simplify(gam_sym - derived) == 0
    # discrepancies 2 and 3 of the module docstring, exactly
    d5 = sp.factor(sp.expand(_printed_gamma("5", g0, gf, R, rp, n) - gam_sym))
    d34 = sp.factor(sp.expand(_printed_gamma("34", g0, gf, R, rp, n) - gam_sym))
    assert sp.simplify(d5 + g0 * gf * (g0**4 - g0**2 + gf**4 - gf**2) / 840) == 0
    assert sp.simplify(d34 + sp.Rational(19, 1680) * g0 * gf * (g0**2 - g0 * gf + gf**2)) == 0


@pytest.mark.parametrize(
    ("gamma0", "d5_expected", "d34_expected"),
    # values quoted in the module docstring (discrepancies 2 and 3), N = 3, gamma_f = gamma_0/(1-N)
    [(G0, -5.0741e-8, 6.7964e-7), (0.5, -3.6621e-5, 6.1849e-4)],
)
def test_printed_gamma_versions_disagree_by_documented_amounts(gamma0, d5_expected, d34_expected):
    gf = an.final_gamma(gamma0, 3.0)
    gamma = an.approach_speed_factor(gamma0, gf, R0, RP, 3.0)
    d5 = _printed_gamma("5", gamma0, gf, R0, RP, 3.0) - gamma
    d34 = _printed_gamma("34", gamma0, gf, R0, RP, 3.0) - gamma
    # 5 significant figures as quoted
    assert d5 == pytest.approx(d5_expected, rel=1e-4)
    assert d34 == pytest.approx(d34_expected, rel=1e-4)


# the quadratures below are asked for 1e-13, at rounding: quad may warn that round-off stops it short of
# that; the assertions check what it reached
@pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")
@settings(max_examples=25, deadline=None)
@given(
    g0=st.floats(-0.6, 0.6),
    gf=st.floats(-0.6, 0.6),
    r=st.floats(2e3, 5e4),
    rp=st.floats(100.0, 2000.0),
    n=st.floats(1.2, 6.0),
)
def test_gamma_matches_quadrature_of_eq32(g0, gf, r, rp, n):
    """Gamma against scipy quadrature of (32) on the cubic, with the series (33) and with cos."""
    d0, d1, d2, d3 = an.cubic_coefficients(g0, gf, r)

    def gam(z):
        return 3 * d3 * z**2 + 2 * d2 * z + d1

    def gam_dot_over_v(z):  # d gamma/dt / v_rel = d gamma/dz
        return 6 * d3 * z + 2 * d2

    def vc_series(z):  # (31)/v_rel with (33)
        return 1 - gam(z) ** 2 / 2 + gam(z) ** 4 / 24 - rp / (n - 1) * gam_dot_over_v(z)

    def vc_exact(z):  # (31)/v_rel with the true cosine
        return math.cos(gam(z)) - rp / (n - 1) * gam_dot_over_v(z)

    q_series = quad(vc_series, 0.0, r, epsabs=1e-13 * r, epsrel=1e-13)[0] / r
    q_exact = quad(vc_exact, 0.0, r, epsabs=1e-13 * r, epsrel=1e-13)[0] / r
    gamma = an.approach_speed_factor(g0, gf, r, rp, n)
    # quadrature of a polynomial: exact to rounding
    assert gamma == pytest.approx(q_series, abs=1e-12)
    # the series (33) drops gamma^6/720 and beyond: |error| <= max|gamma|^6/720 on the path
    zz = np.linspace(0.0, r, 2001)
    gmax = float(np.max(np.abs(gam(zz)))) * 1.001  # sampled max, 0.1 % margin for the sampling
    assert abs(gamma - q_exact) <= gmax**6 / 720 + 1e-12


def test_final_gamma_and_final_time():
    # gamma_f = gamma_0/(1 - N), stated after Eq. (34)
    assert an.final_gamma(0.09, 3.0) == pytest.approx(-0.045, rel=1e-15)
    gf = an.final_gamma(G0, 3.0)
    gamma = an.approach_speed_factor(G0, gf, R0, RP, 3.0)
    # Eq. (34): t_f = t + R/(v_rel Gamma)
    assert an.final_time(0.0, R0, 100.0, G0, 3.0, RP) == pytest.approx(R0 / (100.0 * gamma), rel=1e-15)
    expected = 12.5 + R0 / (100.0 * gamma)
    assert an.final_time(12.5, R0, 100.0, G0, 3.0, RP) == pytest.approx(expected, rel=1e-15)
    with pytest.raises(ValueError):
        an.final_gamma(0.1, 1.0)
    with pytest.raises(ValueError):
        an.final_time(0.0, R0, 0.0, G0, 3.0, RP)
    assert an.tangent_range(RT0, RP) == pytest.approx(R0, rel=1e-15)  # Eq. (15)


# --------------------------------------------------------------------------- Section 4.1 linear solution
def test_linear_solution_symbolic_and_printed_eq24():
    t, tf, c, n = sp.symbols("t t_f C N", positive=True)
    s = 1 - t / tf
    x = c * tf / (n - 1) * (s - s**n)  # (22)
    a23 = n * c / tf * s ** (n - 2)  # (23)
    xdot_printed = -n * c / (n - 1) * (s ** (n - 1) - 1) + c  # (24) as printed
    xdot_true = sp.diff(x, t)
    assert sp.simplify(-sp.diff(x, t, 2) - a23) == 0  # (22) and (23) agree
    assert sp.simplify(xdot_true + n * x / (tf - t) - c) == 0  # (22) solves (20)
    assert sp.simplify(x.subs(t, 0)) == 0
    # (24) as printed: equal at t = 0, but its derivative is +a (not -a) and it does not solve (20)
    assert sp.simplify((xdot_printed - xdot_true).subs(t, 0)) == 0
    assert sp.simplify(sp.diff(xdot_printed, t) - a23) == 0
    assert sp.simplify(xdot_printed + n * x / (tf - t) - c) != 0
    # discrepancy 4 numbers, N = 3, at t = t_f: printed 2.5 C, correct -0.5 C
    assert float(xdot_printed.subs({n: 3, t: tf}) / c) == pytest.approx(2.5, rel=1e-15)
    assert float(xdot_true.subs({n: 3}).subs(t, tf) / c) == pytest.approx(-0.5, rel=1e-15)
    # the implementation against the symbolic forms
    vals = {t: 37.0, tf: 90.0, c: 8.0, n: 3.3}
    xs, xds, acs = an.linear_solution(37.0, 90.0, 8.0, 3.3)
    assert float(xs) == pytest.approx(float(x.subs(vals)), rel=1e-13)
    assert float(xds) == pytest.approx(float(xdot_true.subs(vals)), rel=1e-13)
    assert float(acs) == pytest.approx(float(a23.subs(vals)), rel=1e-13)


@pytest.mark.parametrize("n", [1.5, 2.0, 3.0, 4.5])
def test_linear_solution_against_ode20(n):
    """Closed forms (22)-(24) against solve_ivp of Eq. (20), x(0) = 0."""
    tf, c = 100.0, 9.1  # C = v_rel gamma_0 for 100 m/s and 0.091 rad (2D case I scale)

    def rhs(t, y):
        return [c - n * y[0] / (tf - t)]  # Eq. (20)

    t_eval = np.linspace(0.0, 0.9 * tf, 19)
    sol = solve_ivp(
        rhs, (0.0, 0.9 * tf), [0.0], method="DOP853", rtol=1e-12, atol=1e-12, t_eval=t_eval, dense_output=True
    )
    x, xd, a = an.linear_solution(sol.t, tf, c, n)
    # rtol 1e-12 integration: agreement to 1e-9 relative (error accumulated over ~1e2 steps)
    np.testing.assert_allclose(sol.y[0], x, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(c - n * sol.y[0] / (tf - sol.t), xd, rtol=1e-9, atol=1e-9)
    # a = -x_ddot (Eq. 23) by a central difference of the integrated x_dot, h = 1e-3 s:
    # truncation h^2 x'''' / 6 ~ 1e-6 * (h / t_go)^2 relative, rounding 1e-12 * C / h ~ 1e-8
    h = 1e-3
    tm = t_eval[1:-1]

    def xdot_num(tt):
        return c - n * sol.sol(tt)[0] / (tf - tt)

    a_num = -(xdot_num(tm + h) - xdot_num(tm - h)) / (2 * h)
    np.testing.assert_allclose(a_num, a[1:-1], rtol=1e-6)


def test_linear_solution_arrays_and_domain():
    t = np.array([[0.0, 10.0], [50.0, 100.0]])
    x, xd, a = an.linear_solution(t, 100.0, 5.0, 3.0)
    assert x.shape == xd.shape == a.shape == (2, 2)
    assert x[0, 0] == 0.0 and xd[0, 0] == 5.0  # x(0) = 0, x_dot(0) = C (Section 4.1)
    assert a[0, 0] == pytest.approx(3 * 5.0 / 100.0)  # (23) at t = 0: N C / t_f
    assert xd[1, 1] == pytest.approx(-5.0 / 2.0)  # x_dot(t_f) = -C/(N-1)
    assert x[1, 1] == 0.0 and a[1, 1] == 0.0  # N > 2: x(t_f) = 0 and a(t_f) = 0
    assert math.isinf(float(an.linear_solution(100.0, 100.0, 5.0, 1.5)[2]))  # N < 2: a -> inf
    with pytest.raises(ValueError):
        an.linear_solution(101.0, 100.0, 5.0, 3.0)


def test_pd_command_equals_eq23_along_linear_solution():
    t = np.linspace(0.0, 99.0, 50)
    for n in (1.5, 2.5, 3.0, 5.0):
        x, xd, a = an.linear_solution(t, 100.0, 7.0, n)
        t_go = 100.0 - t
        # (27) = (23) identically; near t_f the two PD terms nearly cancel, so the rounding bound is
        # a few ulps of the terms themselves, not of their (much smaller) sum
        scale = n * (np.abs(xd / t_go) + np.abs(x / t_go**2))
        err = np.abs(an.pd_command(x, xd, t, 100.0, n) - a)
        assert np.all(err <= 16 * np.finfo(float).eps * scale + 1e-15 * np.abs(a))
    with pytest.raises(ValueError):
        an.pd_command(0.0, 0.0, 100.0, 100.0, 3.0)


def test_cubic_is_the_linear_solution_for_n3():
    """For N = 3, (22) with z = v_rel t, t_f = R/v_rel is the cubic (28) with gamma_f = gamma_0/(1-N)."""
    v, g0 = 100.0, G0
    tf = R0 / v
    t = np.linspace(0.0, tf, 41)
    x22, xd22, _ = an.linear_solution(t, tf, v * g0, 3.0)
    x28, gam30 = an.cubic_path(v * t, g0, an.final_gamma(g0, 3.0), R0)
    np.testing.assert_allclose(x28, x22, rtol=1e-12, atol=1e-9)  # same cubic, rounding only
    np.testing.assert_allclose(gam30, xd22 / v, rtol=1e-12, atol=1e-15)


# --------------------------------------------------------------------------- Section 3, Appendix B
def test_eq6_follows_from_eq31_with_the_derived_cubic():
    """v_c of (31) with cos ~ 1, z = R_0 - vbar t_go on the derived cubic gives (6) as printed."""
    (g0, gf, R, z), _, _, gam = _sym_cubic()
    rp, n, v, vbar, tgo = sp.symbols("R_p N v_rel vbar t_go", positive=True)
    vc = v - rp / (n - 1) * v * sp.diff(gam, z)
    vc = vc.subs(z, R - vbar * tgo)
    eq6 = v * (1 - rp * (2 * g0 + 4 * gf) / (R * (n - 1))) + 6 * v * rp * (g0 + gf) / (R**2 * (n - 1)) * vbar * tgo
    assert sp.simplify(vc - eq6) == 0


def test_stability_coefficients_and_appendix_b():
    """c2 of (7) equals (B1), and c1 + c2/t_f equals (B2), with gamma_f = gamma_0/(1-N)."""
    g0, rp, r0, n, v, gam = sp.symbols("gamma0 R_p R_0 N v_rel Gamma", positive=True)
    gf = g0 / (1 - n)
    c1 = 6 * v * rp * (g0 + gf) / (r0**2 * (n - 1))  # (7)
    c2 = (1 - rp * (2 * g0 + 4 * gf) / (r0 * (n - 1))) / gam  # (7)
    b1 = (1 - 2 * rp * g0 / r0 * (n - 3) / (n - 1) ** 2) / gam
    b2 = v / r0 * (1 + 2 * rp * g0 / r0 * (2 * n - 3) / (n - 1) ** 2)
    assert sp.simplify(c2 - b1) == 0
    assert sp.simplify(c1 + c2 / (r0 / (v * gam)) - b2) == 0  # t_f = R_0/(v_rel Gamma), Eq. (34)
    # numerically, through the implementation
    for nn in (1.6, 2.5, 3.0, 4.0):
        gff = an.final_gamma(G0, nn)
        k1, k2, gamma = an.stability_coefficients(200.0, R0, RP, G0, gff, nn)
        assert gamma == an.approach_speed_factor(G0, gff, R0, RP, nn)
        assert k2 == pytest.approx(an.appendix_b1_c2(R0, RP, G0, nn, gamma), rel=1e-13)
        tf = an.final_time(0.0, R0, 200.0, G0, nn, RP)
        b2_value = an.appendix_b2_gain_at_final_time(200.0, R0, RP, G0, nn)
        assert k1 + k2 / tf == pytest.approx(b2_value, rel=1e-13)
        # N > 1.5 with gamma_0 > 0: positive gain over (0, t_f] (Appendix B)
        assert k2 > 0 and k1 + k2 / tf > 0


def test_characteristic_polynomial_eq12_from_eq11():
    s, k, n, tau, c1, c2, tgo = sp.symbols("s k N tau c1 c2 t_go")
    g = 1 / (tau * s + 1)
    eq11 = s + k * (n * g - 2)
    poly = sp.expand(sp.cancel(eq11 * (tau * s + 1) * tgo).subs(k, c1 + c2 / tgo))
    eq12 = tau * tgo * s**2 + ((1 - 2 * c1 * tau) * tgo - 2 * c2 * tau) * s + (n - 2) * (c1 * tgo + c2)
    assert sp.simplify(poly - sp.expand(eq12)) == 0
    p = an.characteristic_coefficients(3.0, 0.5, 0.01, 1.1, 20.0)
    assert p == pytest.approx((10.0, 0.99 * 20.0 - 1.1, 1.0 * (0.2 + 1.1)), rel=1e-15)


def test_routh_hurwitz_matches_roots_and_eq13():
    """Roots of (12) in the open left half-plane exactly when conditions (13) hold (k > 0)."""
    rng = np.random.default_rng(20090407)
    checked = 0
    for _ in range(400):
        n = rng.uniform(0.5, 5.0)
        tau = rng.uniform(0.05, 3.0)
        c1 = rng.uniform(-0.05, 0.6)
        c2 = rng.uniform(0.2, 2.0)
        tgo = rng.uniform(0.1, 60.0)
        if c1 + c2 / tgo <= 0:  # (13) is derived for a positive gain (Appendix B)
            continue
        coeffs = an.characteristic_coefficients(n, tau, c1, c2, tgo)
        if min(abs(x) for x in coeffs) < 1e-9:  # a root on the axis: measure-zero boundary
            continue
        roots_stable = bool(np.all(np.roots(coeffs).real < 0))
        same_sign = all(x > 0 for x in coeffs) or all(x < 0 for x in coeffs)
        verdict = an.stability_check(n, tau, c1, c2, t_go_s=tgo)
        assert roots_stable == same_sign
        assert verdict.stable == roots_stable, verdict.explain()
        checked += 1
    assert checked > 300


def test_stability_check_verdicts():
    ok = an.stability_check(3.0, 0.2, 0.01, 1.0, t_go_s=5.0, t_f_s=50.0)
    assert ok.stable and ok.n_condition and ok.gain_positive and ok.t_go_condition and ok.reasons == ()
    assert ok.t_go_min_s == pytest.approx(2 * 1.0 * 0.2 / (1 - 2 * 0.01 * 0.2))  # Eq. (13)
    assert ok.explain().startswith("Stable")
    low_n = an.stability_check(1.8, 0.2, 0.01, 1.0)
    assert not low_n.stable and not low_n.n_condition and low_n.t_go_condition
    assert "N = 1.8" in low_n.explain()
    near = an.stability_check(3.0, 0.2, 0.01, 1.0, t_go_s=0.1)
    assert not near.stable and not near.t_go_condition and "t_go_min" in near.reasons[0]
    slow = an.stability_check(3.0, 10.0, 0.1, 1.0)  # 1 - 2 c1 tau = -1: no t_go works
    assert math.isinf(slow.t_go_min_s) and not slow.stable
    neg = an.stability_check(3.0, 0.2, 0.01, -0.5, t_f_s=10.0)
    assert not neg.gain_positive and len(neg.reasons) == 2
    with pytest.raises(ValueError):
        an.stability_check(3.0, -1.0, 0.0, 1.0)


# --------------------------------------------------------------------------- simulations
@pytest.mark.parametrize("n", [1.5, 1.8, 2.5, 3.0, 4.0])
def test_command_bounded_only_for_n_above_2(n):
    """Closed-loop linear engagement x_ddot = -a with a from the PD law (27) of the simulated state.

    Eq. (23) predicts |a| proportional to (t_go/t_f)^(N-2): bounded as t -> t_f iff N >= 2.
    """
    tf, c = 100.0, 9.1  # 2D case I scale: v_rel ~ 100 m/s, gamma_0 ~ 0.09 rad
    t_go_frac = np.array([1e-1, 1e-2, 1e-3])

    def rhs(t, y):
        a = an.pd_command(y[0], y[1], t, tf, n)
        return [y[1], -a]

    sol = solve_ivp(
        rhs, (0.0, tf * (1 - 1e-3)), [0.0, c], method="DOP853", rtol=1e-13, atol=1e-12, t_eval=tf * (1 - t_go_frac)
    )
    assert sol.success
    a = np.abs(an.pd_command(sol.y[0], sol.y[1], sol.t, tf, n))
    ratio = a[2] / a[0]  # |a| at t_go = 1e-3 t_f over |a| at t_go = 1e-1 t_f
    # Eq. (23): ratio = (1e-2)^(N-2); the integration resolves it to 1e-3 relative (the command is
    # the small difference x_dot t_go + x; error ~ rtol / (t_go/t_f)^(N-1) = 1e-13 / 1e-9 at N = 4)
    assert ratio == pytest.approx(1e-2 ** (n - 2), rel=1e-3)
    if n > 2:
        assert ratio < 0.2 and a[2] < a[1] < a[0]  # decays toward t_f
    else:
        assert ratio > 2.0 and a[2] > a[1] > a[0]  # grows without bound toward t_f


def _simulate_crossing(r0, v_rel0, n):
    """Nonlinear 2D relative engagement of the law; returns (crossing time, R_T, R_T_dot at end).

    Intruder at rest at the origin of the relative frame; ownship at -r0 (r = target - ownship),
    moving with the relative velocity of constant magnitude; theta = phi + lambda (left tangent).
    """
    v = math.hypot(*v_rel0)
    y0 = [-r0[0], -r0[1], math.atan2(v_rel0[1], v_rel0[0])]

    def geometry(y):
        px, py, psi = y
        rx, ry = -px, -py
        vx, vy = v * math.cos(psi), v * math.sin(psi)
        rt = math.hypot(rx, ry)
        rt_dot = -(rx * vx + ry * vy) / rt  # r_dot = -v_rel
        phi_dot = (rx * -vy - ry * -vx) / rt**2  # (r x r_dot)_z / |r|^2
        lam = math.asin(min(1.0, RP / rt))
        lam_dot = -(rt_dot / rt) * math.tan(lam)  # (A7)
        return vx, vy, phi_dot + lam_dot, rt, rt_dot

    def rhs(t, y):
        vx, vy, theta_dot, _, _ = geometry(y)
        return [vx, vy, n * theta_dot]  # a = N v theta_dot turns v_rel at a/v (Eq. 1)

    def on_circle(t, y):  # R_T = R_p (stop 1e-9 R_p outside: tan(lambda) is singular on it)
        return geometry(y)[3] - RP * (1 + 1e-9)

    def closest(t, y):  # R_T_dot = 0
        return geometry(y)[4]

    on_circle.terminal = True
    closest.terminal = True
    closest.direction = 1.0
    rt0 = math.hypot(*r0)
    sol = solve_ivp(rhs, (0.0, 5 * rt0 / v), y0, method="DOP853", rtol=1e-10, atol=1e-8, events=[on_circle, closest])
    assert sol.status == 1  # an event ended it
    _, _, _, rt, rt_dot = geometry(sol.y[:, -1])
    return sol.t[-1], rt, rt_dot


def _cases():
    rt = RP + 10_000.0  # 10 km from the safety circle
    out = []
    for v in (100.0, 250.0):
        for delta in (0.0, 0.03, -0.03, 0.06):  # v_rel off the line of sight by delta (inside the cone)
            psi = math.pi / 2 + delta
            out.append((f"10km v{v:.0f} d{delta:+.2f}", (0.0, rt), (v * math.cos(psi), v * math.sin(psi))))
    # REFERENCE.md section 2 reconstructions: relative position and relative velocity at t = 0
    out.append(("2D I", (5000.0, 10000.0), (50.0, 100.0)))
    out.append(("2D II", (0.0, 16667.0), (0.0, 250.0)))
    s2 = math.sqrt(0.5) * 100.0
    out.append(("2D III", (-3536.0, 13536.0), (-s2, 200.0 + s2)))
    return out


@pytest.mark.parametrize("n", [2.5, 3.0, 4.0])
def test_final_time_against_nonlinear_engagement(n):
    """Eq. (34) against the crossing time of the nonlinear law (tangent point reached).

    Tolerance: with eps = max(gamma_0, R_p/R_0), the corrections that Gamma keeps (the gamma^2/15
    terms and R_p(gamma_0 - gamma_f)/(R(N-1))) are O(eps^2); the theory drops terms of the same order
    (z_dot = v_rel cos(gamma), not v_rel; theta - theta_0 small in (15)-(17); a fixed tangent point;
    a z-average for a time-average). So |t_f error| <= eps^2 (0.8-1.5 % here) is what the
    approximations promise; measured: 0.03-0.49 %, always early.
    """
    errors = []
    for name, r0, vr in _cases():
        rt0 = math.hypot(*r0)
        v = math.hypot(*vr)
        phi0 = math.atan2(r0[1], r0[0])
        lam0 = math.asin(RP / rt0)
        delta = math.remainder(math.atan2(vr[1], vr[0]) - phi0, math.tau)
        g0 = lam0 - delta  # gamma_0 = theta_0 - psi_rel,0 (Eq. 34)
        r_tan = an.tangent_range(rt0, RP)
        tf = an.final_time(0.0, r_tan, v, g0, n, RP)
        t_cross, rt_end, rt_dot_end = _simulate_crossing(r0, vr, n)
        # the engagement ends at the tangent point: on the circle with v_rel tangent to it
        assert rt_end == pytest.approx(RP, rel=1e-8)
        assert abs(rt_dot_end) / v < 1e-3
        eps = max(abs(g0), RP / r_tan)
        err = (tf - t_cross) / t_cross
        errors.append(err)
        assert abs(err) <= eps**2, f"{name}: t_f {tf:.3f} s vs crossing {t_cross:.3f} s ({err:+.2%})"
        # Gamma's R_p term (sign: d gamma/dt = v_rel d gamma/dz, Eq. 31) must beat the naive
        # R/v_rel (Gamma = 1), which is late by 0.09-0.56 % here; with the R_p term's sign flipped
        # the estimate would be late by about three times that (+1.05 % for N = 3, 10 km, on axis)
        naive = (r_tan / v - t_cross) / t_cross
        assert abs(err) < abs(naive), f"{name}: {err:+.3%} vs naive {naive:+.3%}"
    # measured (not a theory bound): early in every case, by at most 0.5 % (N = 2.5, gamma_0 = 0.121)
    assert all(e < 0 for e in errors)
    assert max(abs(e) for e in errors) < 0.006
