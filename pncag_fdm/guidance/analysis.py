r"""Linear analysis of the PNCAG law: final time, linear solution and stability.

Closed forms of Sections 3 and 4 and Appendix B of Han, Bang and Yoo, "Proportional
Navigation-Based Collision Avoidance for UAVs", IJCAS 7(4), 2009 (``paper/pncag_paper.txt``),
each derived again from its defining equation; the tests in ``tests/guidance/test_analysis.py``
re-derive every one (sympy, quadrature, ODE integration).

Pure functions of scalars or numpy arrays; SI units and radians throughout.

Notation (paper, Figs. 1-3)
---------------------------
``R_T``
    range from the ownship to the intruder, m.
``R_p``
    radius of the intruder's safety circle, m.
``R``
    range from the ownship to the tangent point of the safety circle,
    :math:`R = \sqrt{R_T^2 - R_p^2}` (Eq. 15), m.
``theta``
    direction of the collision avoidance vector, :math:`\theta = \phi + \lambda`.
``gamma``
    angle from the relative velocity to the avoidance vector,
    :math:`\gamma = \theta - \psi_{rel}` (Eq. 34). It is positive inside the obstacle cone for the
    paper's (left-tangent) avoidance; for a mirrored (right-tangent) avoidance pass the mirrored,
    positive angle.
``N``
    navigation constant of Eq. (1), :math:`a = N v_{rel} \dot\theta`.

Since :math:`\dot\psi_{rel} = a / v_{rel} = N\dot\theta`,
:math:`\dot\gamma = (1 - N)\dot\theta`, i.e. :math:`R_p\dot\theta = -R_p\dot\gamma/(N-1)`: the sign of
the :math:`R_p` term of Eq. (31).

Derived average approach-speed factor (Eqs. 28-33)
--------------------------------------------------
With the cubic of Eq. (28) meeting the boundary conditions of Section 4.2,
:math:`d_0 = 0,\ d_1 = \gamma_0,\ d_2 = -(2\gamma_0 + \gamma_f)/R,\ d_3 = (\gamma_0 + \gamma_f)/R^2`,
and :math:`\dot\gamma = v_{rel}\, d\gamma/dz`, the average of Eq. (32) with the cosine series (33) is

.. math::

    \Gamma = 1 - \frac{\gamma_0^2 + \gamma_f^2}{15} + \frac{\gamma_0\gamma_f}{30}
             + \frac{\gamma_0^4 + \gamma_f^4}{420}
             - \frac{\gamma_0\gamma_f(\gamma_0^2 - \gamma_0\gamma_f + \gamma_f^2)}{840}
             + \frac{R_p}{R(N - 1)}(\gamma_0 - \gamma_f),

using :math:`\overline{\gamma^2} = (2\gamma_0^2 - \gamma_0\gamma_f + 2\gamma_f^2)/15` and
:math:`\overline{\gamma^4} = (\gamma_0^2 + \gamma_0\gamma_f + \gamma_f^2)
(2\gamma_0^2 - 3\gamma_0\gamma_f + 2\gamma_f^2)/35` over :math:`z \in [0, R]`.

Printed discrepancies
---------------------
Numbers below are for the reference geometry of the tests: ``R_T = 11 km``, ``R_p = 1 km``
(``R = 10.954 km``), ``N = 3``, ``gamma_0 = asin(R_p/R_T) = 0.09103 rad`` (relative velocity pointing
at the intruder), ``gamma_f = gamma_0/(1 - N) = -0.04552 rad``; there the derived ``Gamma = 1.0054042``.

1. **Section 4.2, cubic coefficient d2.** Printed: ``d_1 = -(2 gamma_f + gamma_0)/R`` (the label
   ``d_1`` repeated, and gamma_0, gamma_f swapped). Correct: ``d_2 = -(2 gamma_0 + gamma_f)/R``.
   With the printed value, ``x(R) = R (gamma_0 - gamma_f) != 0`` and
   ``gamma(R) = 2 gamma_0 - gamma_f != gamma_f``; averaging (32) over that cubic gives a Gamma 0.02177
   lower (-2.2 %) in the reference geometry, mostly because the R_p term changes sign. Eq. (6), and so
   c1 and c2 of (7), follow from the *correct* d2 (the printed one would give ``4 gamma_0 + 2 gamma_f``
   in place of ``2 gamma_0 + 4 gamma_f``). Checked: sympy ``solve`` of the four boundary conditions
   and the sympy derivation of (6) in ``tests/guidance/test_analysis.py``.
2. **Eq. (5), quartic cross term.** Printed:
   ``- gamma_0 gamma_f (gamma_0^4 + gamma_f^4 - gamma_0 gamma_f)/840`` (not homogeneous: degrees 6 and 4).
   Correct: ``- gamma_0 gamma_f (gamma_0^2 - gamma_0 gamma_f + gamma_f^2)/840``. Printed minus correct:
   ``-gamma_0 gamma_f (gamma_0^4 - gamma_0^2 + gamma_f^4 - gamma_f^2)/840``; -5.07e-8 (relative -5.0e-8)
   in the reference geometry, -3.66e-5 at gamma_0 = 0.5 rad. Checked: sympy integration of (32)-(33)
   and scipy quadrature of (32) with the exact cosine.
3. **Eq. (34), the same term.** Printed: ``- gamma_0 gamma_f (gamma_0^2 + gamma_f^2 - gamma_0 gamma_f)/80``.
   Correct denominator: 840. Printed minus correct: ``-19 gamma_0 gamma_f (gamma_0^2 - gamma_0 gamma_f
   + gamma_f^2)/1680``; +6.80e-7 (relative 6.8e-7) in the reference geometry, +6.18e-4 at
   gamma_0 = 0.5 rad. Checked as item 2. The inverse of Gamma in (34) is the same Gamma as (5)
   (``t_f = t + R / (v_rel Gamma)``); only this term differs between (5) and (34).
   Both printed errors are far below the model error of (34) itself (against the nonlinear
   engagement: 0.03-0.49 % early for N = 2.5-4, see the tests), so no simulated crossing time
   can tell them apart.
4. **Eq. (24), cross-range rate.** Printed: ``x_dot = -N C/(N-1) [(1 - t/t_f)^(N-1) - 1] + C``.
   Correct (d/dt of (22)): ``x_dot = +N C/(N-1) [(1 - t/t_f)^(N-1) - 1] + C
   = C [N (1 - t/t_f)^(N-1) - 1]/(N-1)``. The printed form agrees at ``t = 0`` (both ``C``) but its
   derivative is ``+a`` instead of ``-a`` (contradicting (16), (23)), it does not satisfy (20), and at
   ``t = t_f`` it gives ``C (2N-1)/(N-1)`` (2.5 C for N = 3) instead of ``-C/(N-1)`` (-0.5 C). The
   paper's own ``gamma_f = gamma_0/(1 - N)`` (after (34)) is ``x_dot(t_f)/v_rel`` of the correct form.
   Checked: sympy differentiation and ``solve_ivp`` integration of (20).
5. **Appendix B** is consistent with (7): substituting ``gamma_f = gamma_0/(1-N)`` into c2 gives (B1),
   and with ``t_f = R_0/(v_rel Gamma)`` ``c1 + c2/t_f`` gives (B2) exactly (sympy, in the tests).
   Its sign claims ("c2 > 0 if N <= 3", "(B2) > 0 if N > 1.5") assume ``gamma_0 > 0`` (the paper's
   convention inside the obstacle cone) and are sufficient, not necessary.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "StabilityVerdict",
    "appendix_b1_c2",
    "appendix_b2_gain_at_final_time",
    "approach_speed_factor",
    "characteristic_coefficients",
    "cubic_coefficients",
    "cubic_path",
    "final_gamma",
    "final_time",
    "linear_solution",
    "pd_command",
    "stability_check",
    "stability_coefficients",
    "tangent_range",
]


def _check_n(navigation_constant: float) -> float:
    n = float(navigation_constant)
    if not math.isfinite(n) or n == 1.0:
        raise ValueError(f"navigation constant must be finite and != 1 (got {navigation_constant!r})")
    return n


def _check_positive(name: str, value: float) -> float:
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise ValueError(f"{name} must be finite and > 0 (got {value!r})")
    return v


def tangent_range(range_to_intruder_m: float, safety_radius_m: float) -> float:
    r"""Range from the ownship to the tangent point of the safety circle, Eq. (15).

    .. math:: R = \sqrt{R_T^2 - R_p^2}

    Parameters
    ----------
    range_to_intruder_m : float
        ``R_T``, m; must exceed ``R_p``.
    safety_radius_m : float
        ``R_p``, m.

    Returns
    -------
    float
        ``R``, m.
    """
    rt = float(range_to_intruder_m)
    rp = float(safety_radius_m)
    if not (rt > rp >= 0.0):
        raise ValueError(f"need R_T > R_p >= 0 (got R_T={rt!r}, R_p={rp!r})")
    return math.sqrt(rt * rt - rp * rp)


def final_gamma(gamma0_rad: float, navigation_constant: float) -> float:
    r"""Final angle ``gamma_f`` of the linear engagement, as stated after Eq. (34).

    .. math:: \gamma_f = \frac{\gamma_0}{1 - N}

    It is :math:`\dot x(t_f)/v_{rel}` of the linear solution (22) with :math:`C = v_{rel}\gamma_0`
    (the corrected Eq. 24, see :func:`linear_solution`).

    Parameters
    ----------
    gamma0_rad : float
        ``gamma_0 = theta_0 - psi_rel,0``, rad.
    navigation_constant : float
        ``N`` (not 1).

    Returns
    -------
    float
        ``gamma_f``, rad.
    """
    n = _check_n(navigation_constant)
    return float(gamma0_rad) / (1.0 - n)


def cubic_coefficients(gamma0: float, gammaf: float, range_m: float) -> tuple[float, float, float, float]:
    r"""Coefficients of the cubic path of Eq. (28), derived from the boundary conditions.

    :math:`x(z) = d_3 z^3 + d_2 z^2 + d_1 z + d_0` with :math:`\gamma = dx/dz` (Eq. 30) and
    :math:`x(0) = 0,\ \gamma(0) = \gamma_0,\ x(R) = 0,\ \gamma(R) = \gamma_f` (Section 4.2):

    .. math::

        d_0 = 0,\quad d_1 = \gamma_0,\quad d_2 = -\frac{2\gamma_0 + \gamma_f}{R},\quad
        d_3 = \frac{\gamma_0 + \gamma_f}{R^2}.

    The paper prints :math:`-(2\gamma_f + \gamma_0)/R` for ``d2`` (discrepancy 1 of the module).

    Parameters
    ----------
    gamma0, gammaf : float
        Initial and final ``gamma``, rad.
    range_m : float
        ``R``, the range to the tangent point (Eq. 15), m.

    Returns
    -------
    tuple of float
        ``(d0 [m], d1 [-], d2 [1/m], d3 [1/m^2])``.
    """
    r = _check_positive("range_m", range_m)
    g0 = float(gamma0)
    gf = float(gammaf)
    return 0.0, g0, -(2.0 * g0 + gf) / r, (g0 + gf) / (r * r)


def cubic_path(
    z_m: ArrayLike, gamma0: float, gammaf: float, range_m: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    r"""Cross range ``x(z)`` of Eq. (28) and ``gamma(z)`` of Eq. (30) on the derived cubic.

    .. math::

        x(z) = d_3 z^3 + d_2 z^2 + d_1 z + d_0,\qquad \gamma(z) = 3 d_3 z^2 + 2 d_2 z + d_1

    Parameters
    ----------
    z_m : array_like
        Down-range distance, m (``0 <= z <= R``).
    gamma0, gammaf : float
        Boundary angles, rad.
    range_m : float
        ``R``, m.

    Returns
    -------
    x_m, gamma_rad : ndarray
        Cross range, m, and path angle, rad.
    """
    d0, d1, d2, d3 = cubic_coefficients(gamma0, gammaf, range_m)
    z = np.asarray(z_m, dtype=float)
    return ((d3 * z + d2) * z + d1) * z + d0, (3.0 * d3 * z + 2.0 * d2) * z + d1


def approach_speed_factor(
    gamma0_rad: float,
    gammaf_rad: float,
    range_m: float,
    safety_radius_m: float,
    navigation_constant: float,
) -> float:
    r"""Average approach speed over ``v_rel``, the ``Gamma`` of Eqs. (5) and (34), derived.

    Eq. (31), :math:`v_c = v_{rel}\cos\gamma - \frac{R_p}{N-1}\dot\gamma` with
    :math:`\dot\gamma = v_{rel}\,d\gamma/dz` (:math:`\dot z = v_{rel}`, Eq. 30), averaged over
    :math:`z \in [0, R]` (Eq. 32) on the cubic of Eq. (28) with the cosine series (33):

    .. math::

        \Gamma = \frac{\bar v_c}{v_{rel}}
        = 1 - \frac{\gamma_0^2 + \gamma_f^2}{15} + \frac{\gamma_0\gamma_f}{30}
          + \frac{\gamma_0^4 + \gamma_f^4}{420}
          - \frac{\gamma_0\gamma_f(\gamma_0^2 - \gamma_0\gamma_f + \gamma_f^2)}{840}
          + \frac{R_p}{R(N-1)}(\gamma_0 - \gamma_f).

    The :math:`R_p` term is exact for any path: :math:`\frac1R\int_0^R d\gamma/dz\,dz =
    (\gamma_f - \gamma_0)/R`. The printed forms in (5) and (34) differ from this in the quartic
    cross term (module docstring, discrepancies 2 and 3).

    Parameters
    ----------
    gamma0_rad, gammaf_rad : float
        Initial and final ``gamma``, rad.
    range_m : float
        ``R``, the range to the tangent point (Eq. 15), m.
    safety_radius_m : float
        ``R_p``, m.
    navigation_constant : float
        ``N`` (not 1).

    Returns
    -------
    float
        ``Gamma`` (dimensionless).
    """
    n = _check_n(navigation_constant)
    r = _check_positive("range_m", range_m)
    g0 = float(gamma0_rad)
    gf = float(gammaf_rad)
    rp = float(safety_radius_m)
    return (
        1.0
        - (g0 * g0 + gf * gf) / 15.0
        + g0 * gf / 30.0
        + (g0**4 + gf**4) / 420.0
        - g0 * gf * (g0 * g0 - g0 * gf + gf * gf) / 840.0
        + rp * (g0 - gf) / (r * (n - 1.0))
    )


def final_time(
    t_s: float,
    range_m: float,
    v_rel_mps: float,
    gamma0_rad: float,
    navigation_constant: float,
    safety_radius_m: float,
) -> float:
    r"""Estimated time of reaching the safety circle's tangent point, Eq. (34).

    .. math::

        t_f = t + \frac{R}{v_{rel}\,\Gamma(\gamma_0, \gamma_f)},\qquad
        \gamma_f = \frac{\gamma_0}{1 - N}

    with the derived ``Gamma`` of :func:`approach_speed_factor`.

    Parameters
    ----------
    t_s : float
        Current time ``t``, s.
    range_m : float
        ``R``, the range to the tangent point (Eq. 15), m.
    v_rel_mps : float
        Relative speed ``|v - v_T|``, m/s.
    gamma0_rad : float
        ``gamma_0 = theta_0 - psi_rel,0``, rad.
    navigation_constant : float
        ``N`` (not 1).
    safety_radius_m : float
        ``R_p``, m.

    Returns
    -------
    float
        ``t_f``, s.
    """
    v = _check_positive("v_rel_mps", v_rel_mps)
    gf = final_gamma(gamma0_rad, navigation_constant)
    gamma = approach_speed_factor(gamma0_rad, gf, range_m, safety_radius_m, navigation_constant)
    if not gamma > 0.0:
        raise ValueError(f"approach speed factor Gamma = {gamma!r} is not positive: no crossing")
    return float(t_s) + float(range_m) / (v * gamma)


def linear_solution(
    t_s: ArrayLike, t_f_s: float, C: float, navigation_constant: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    r"""Closed-form linear engagement, Eqs. (22)-(24), with ``x(0) = 0``.

    Solution of Eq. (20), :math:`\dot x + N x/(t_f - t) = C`, with :math:`s = 1 - t/t_f`:

    .. math::

        x &= \frac{C t_f}{N - 1}\left[s - s^N\right] &\text{(22)}\\
        \dot x &= \frac{C}{N - 1}\left[N s^{N-1} - 1\right]
               = \frac{N C}{N - 1}\left[s^{N-1} - 1\right] + C &\text{(24), corrected}\\
        a &= -\ddot x = \frac{N C}{t_f} s^{N-2} &\text{(23)}

    The printed (24) has the opposite sign on its first term (module docstring, discrepancy 4).
    ``C = x_dot(0) = v_rel (theta_0 - psi_rel,0) = v_rel gamma_0`` (Section 4.1).

    Parameters
    ----------
    t_s : array_like
        Time(s), s, in ``[0, t_f]``.
    t_f_s : float
        Final time ``t_f``, s.
    C : float
        Constant of Eq. (20), m/s.
    navigation_constant : float
        ``N`` (not 1).

    Returns
    -------
    x_m, x_dot_mps, a_mps2 : ndarray
        Cross range (m), its rate (m/s) and the command (m/s^2); 0-d arrays for scalar input.
        For ``N < 2`` the command is infinite at ``t = t_f``.
    """
    n = _check_n(navigation_constant)
    tf = _check_positive("t_f_s", t_f_s)
    t = np.asarray(t_s, dtype=float)
    if np.any(~np.isfinite(t)) or np.any(t < 0.0) or np.any(t > tf):
        raise ValueError("linear_solution needs 0 <= t <= t_f")
    c = float(C)
    s = 1.0 - t / tf
    with np.errstate(divide="ignore"):
        x = c * tf / (n - 1.0) * (s - s**n)
        x_dot = c / (n - 1.0) * (n * s ** (n - 1.0) - 1.0)
        a = n * c / tf * s ** (n - 2.0)
    return x, x_dot, a


def pd_command(
    x_m: ArrayLike, x_dot_mps: ArrayLike, t_s: ArrayLike, t_f_s: float, navigation_constant: float
) -> NDArray[np.float64]:
    r"""PD form of the linear command, Eq. (27).

    From :math:`\theta = \theta_0 + x/R` with :math:`R = v_{rel} t_{go}` (Section 4.1),
    :math:`\dot\theta = \dot x/(v_{rel} t_{go}) + x/(v_{rel} t_{go}^2)` and Eq. (1):

    .. math:: a = N\left[\frac{\dot x}{t_f - t} + \frac{x}{(t_f - t)^2}\right]

    Parameters
    ----------
    x_m, x_dot_mps : array_like
        Cross range (m) and its rate (m/s).
    t_s : array_like
        Time(s), s, strictly before ``t_f``.
    t_f_s : float
        Final time, s.
    navigation_constant : float
        ``N``.

    Returns
    -------
    ndarray
        Commanded acceleration, m/s^2.
    """
    t_go = float(t_f_s) - np.asarray(t_s, dtype=float)
    if np.any(~(t_go > 0.0)):
        raise ValueError("pd_command needs t < t_f")
    x = np.asarray(x_m, dtype=float)
    xd = np.asarray(x_dot_mps, dtype=float)
    return float(navigation_constant) * (xd / t_go + x / (t_go * t_go))


def stability_coefficients(
    v_rel: float, range0: float, safety_radius: float, gamma0: float, gammaf: float, N: float
) -> tuple[float, float, float]:
    r"""Coefficients ``c1``, ``c2`` of the time-varying gain of Eq. (7), with the derived Gamma.

    Eq. (6) (the small-angle approach speed, linear in :math:`t_{go}`), put into Eq. (3), gives
    :math:`\ddot\theta = [c_1 + c_2/t_{go}][2 - N g(t)]\dot\theta` (Eq. 7) with

    .. math::

        c_1 = \frac{6 v_{rel} R_p (\gamma_0 + \gamma_f)}{R_0^2 (N - 1)},\qquad
        c_2 = \frac{1}{\Gamma}\left[1 - \frac{R_p (2\gamma_0 + 4\gamma_f)}{R_0 (N - 1)}\right].

    With :math:`\gamma_f = \gamma_0/(1-N)`, ``c2`` equals (B1) and ``c1 + c2/t_f`` with
    :math:`t_f = R_0/(v_{rel}\Gamma)` equals (B2) (see :func:`appendix_b1_c2`,
    :func:`appendix_b2_gain_at_final_time`).

    Parameters
    ----------
    v_rel : float
        Relative speed, m/s.
    range0 : float
        ``R_0``, the initial range to the tangent point (Eq. 15), m.
    safety_radius : float
        ``R_p``, m.
    gamma0, gammaf : float
        Initial and final ``gamma``, rad.
    N : float
        Navigation constant (not 1).

    Returns
    -------
    c1 : float
        1/s.
    c2 : float
        Dimensionless.
    Gamma : float
        The derived approach speed factor of Eq. (5).
    """
    n = _check_n(N)
    r0 = _check_positive("range0", range0)
    rp = float(safety_radius)
    g0 = float(gamma0)
    gf = float(gammaf)
    gamma = approach_speed_factor(g0, gf, r0, rp, n)
    c1 = 6.0 * float(v_rel) * rp * (g0 + gf) / (r0 * r0 * (n - 1.0))
    c2 = (1.0 - rp * (2.0 * g0 + 4.0 * gf) / (r0 * (n - 1.0))) / gamma
    return c1, c2, gamma


def appendix_b1_c2(range0: float, safety_radius: float, gamma0: float, N: float, Gamma: float) -> float:
    r"""``c2`` as printed in Appendix B, Eq. (B1) (``gamma_f = gamma_0/(1-N)`` substituted).

    .. math:: c_2 = \frac{1}{\Gamma}\left[1 - \frac{2 R_p\gamma_0}{R_0}\frac{N - 3}{(N - 1)^2}\right]

    Parameters
    ----------
    range0, safety_radius : float
        ``R_0`` and ``R_p``, m.
    gamma0 : float
        rad.
    N : float
        Navigation constant (not 1).
    Gamma : float
        Approach speed factor.

    Returns
    -------
    float
        ``c2``.
    """
    n = _check_n(N)
    return (1.0 - 2.0 * safety_radius * gamma0 / range0 * (n - 3.0) / (n - 1.0) ** 2) / Gamma


def appendix_b2_gain_at_final_time(v_rel: float, range0: float, safety_radius: float, gamma0: float, N: float) -> float:
    r"""``c1 + c2/t_f`` as printed in Appendix B, Eq. (B2).

    .. math::

        c_1 + \frac{c_2}{t_f} = \frac{v_{rel}}{R_0}
        \left[1 + \frac{2 R_p \gamma_0}{R_0}\frac{2N - 3}{(N - 1)^2}\right]

    Positive for ``N > 1.5`` when ``gamma_0 >= 0`` (sufficient, not necessary).

    Parameters
    ----------
    v_rel : float
        m/s.
    range0, safety_radius : float
        ``R_0`` and ``R_p``, m.
    gamma0 : float
        rad.
    N : float
        Navigation constant (not 1).

    Returns
    -------
    float
        1/s.
    """
    n = _check_n(N)
    return v_rel / range0 * (1.0 + 2.0 * safety_radius * gamma0 / range0 * (2.0 * n - 3.0) / (n - 1.0) ** 2)


def characteristic_coefficients(
    navigation_constant: float, tau_s: float, c1: float, c2: float, t_go_s: float
) -> tuple[float, float, float]:
    r"""Coefficients of the closed-loop characteristic polynomial, Eq. (12).

    Eq. (11), :math:`s + k[N G(s) - 2] = 0` with :math:`G(s) = 1/(\tau s + 1)` and
    :math:`k = c_1 + c_2/t_{go}`, multiplied by :math:`(\tau s + 1) t_{go}`:

    .. math::

        \tau t_{go} s^2 + [(1 - 2 c_1\tau) t_{go} - 2 c_2\tau] s + (N - 2)(c_1 t_{go} + c_2) = 0

    Parameters
    ----------
    navigation_constant : float
        ``N``.
    tau_s : float
        Time constant of the acceleration loop ``G(s)``, s.
    c1, c2 : float
        Gain coefficients of Eq. (7) (1/s, dimensionless).
    t_go_s : float
        Time to go, s.

    Returns
    -------
    tuple of float
        ``(p2, p1, p0)``, highest power first (``numpy.roots`` order).
    """
    tau = float(tau_s)
    tg = float(t_go_s)
    return (
        tau * tg,
        (1.0 - 2.0 * c1 * tau) * tg - 2.0 * c2 * tau,
        (float(navigation_constant) - 2.0) * (c1 * tg + c2),
    )


@dataclass(frozen=True, slots=True)
class StabilityVerdict:
    """Outcome of the stability conditions of Section 3 and Appendix B.

    Attributes
    ----------
    stable : bool
        All conditions below hold.
    n_condition : bool
        ``N > 2``, Eq. (13).
    gain_positive : bool
        The circle-criterion gain ``k = c1 + c2/t_go`` is positive where it was checked:
        ``c2 > 0`` (Appendix B, Proof 1), ``c1 + c2/t_f > 0`` if ``t_f`` was given (Proof 2) and
        ``c1 + c2/t_go > 0`` if ``t_go`` was given. Appendix B shows it for ``N > 1.5``.
    t_go_condition : bool
        ``t_go > t_go_min`` if ``t_go`` was given, else ``t_go_min`` is finite (some ``t_go`` works).
    t_go_min_s : float
        ``2 c2 tau / (1 - 2 c1 tau)`` of Eq. (13), s; ``inf`` if ``1 - 2 c1 tau <= 0``.
    t_go_s : float or None
        The time to go checked, s.
    reasons : tuple of str
        One sentence per failed condition (empty when stable).
    """

    stable: bool
    n_condition: bool
    gain_positive: bool
    t_go_condition: bool
    t_go_min_s: float
    t_go_s: float | None
    reasons: tuple[str, ...]

    def explain(self) -> str:
        """One human-readable sentence on the verdict."""
        where = f"at t_go = {self.t_go_s:.4g} s" if self.t_go_s is not None else "for t_go > t_go_min"
        bound = f"t_go_min = {self.t_go_min_s:.4g} s" if math.isfinite(self.t_go_min_s) else "no t_go_min"
        if self.stable:
            return f"Stable {where} (Eq. 13): N > 2, positive gain, {bound}."
        return f"Not shown stable {where} (Eq. 13, {bound}): " + "; ".join(self.reasons) + "."


def stability_check(
    navigation_constant: float,
    tau_s: float,
    c1: float,
    c2: float,
    t_go_s: float | None = None,
    t_f_s: float | None = None,
) -> StabilityVerdict:
    r"""Sufficient stability conditions of Eq. (13) and the gain positivity of Appendix B.

    With :math:`k = c_1 + c_2/t_{go} > 0` (Appendix B), the quadratic (12) has both roots in the left
    half-plane iff its coefficients are positive (Routh-Hurwitz), i.e.

    .. math:: N > 2,\qquad t_{go} > t_{go}^{*} = \frac{2 c_2\tau}{1 - 2 c_1\tau}\quad (1 - 2c_1\tau > 0).

    If :math:`1 - 2c_1\tau \le 0` (and :math:`c_2 > 0`) no :math:`t_{go}` satisfies the second
    condition: ``t_go_min_s`` is ``inf``.

    Parameters
    ----------
    navigation_constant : float
        ``N``.
    tau_s : float
        Time constant of ``G(s) = 1/(tau s + 1)``, s (>= 0).
    c1, c2 : float
        Coefficients of Eq. (7), see :func:`stability_coefficients`.
    t_go_s : float, optional
        Time to go at which to check, s (> 0). Without it, the verdict says whether any ``t_go``
        satisfies Eq. (13).
    t_f_s : float, optional
        Final time, s; with it, ``c1 + c2/t_f > 0`` (Proof 2 of Appendix B) is checked.

    Returns
    -------
    StabilityVerdict
    """
    n = float(navigation_constant)
    tau = float(tau_s)
    if not (math.isfinite(tau) and tau >= 0.0):
        raise ValueError(f"tau_s must be finite and >= 0 (got {tau_s!r})")
    if t_go_s is not None and not float(t_go_s) > 0.0:
        raise ValueError(f"t_go_s must be > 0 (got {t_go_s!r})")
    reasons: list[str] = []
    n_ok = n > 2.0
    if not n_ok:
        reasons.append(f"N = {n:.4g} is not above 2")
    gain_ok = c2 > 0.0
    if not gain_ok:
        reasons.append(f"c2 = {c2:.4g} is not positive (Appendix B, Proof 1)")
    if t_f_s is not None and not c1 + c2 / float(t_f_s) > 0.0:
        gain_ok = False
        gain_tf = c1 + c2 / float(t_f_s)
        reasons.append(f"c1 + c2/t_f = {gain_tf:.4g} 1/s is not positive (Appendix B, Proof 2)")
    if t_go_s is not None and not c1 + c2 / float(t_go_s) > 0.0:
        gain_ok = False
        reasons.append(f"c1 + c2/t_go = {c1 + c2 / float(t_go_s):.4g} 1/s is not positive")
    den = 1.0 - 2.0 * c1 * tau
    t_go_min = 2.0 * c2 * tau / den if den > 0.0 else math.inf
    if t_go_s is None:
        t_go_ok = math.isfinite(t_go_min)
        if not t_go_ok:
            reasons.append(f"1 - 2 c1 tau = {den:.4g} is not positive, so no t_go meets Eq. (13)")
    else:
        t_go_ok = float(t_go_s) > t_go_min
        if not t_go_ok:
            reasons.append(f"t_go = {float(t_go_s):.4g} s is not above t_go_min = {t_go_min:.4g} s")
    return StabilityVerdict(
        stable=n_ok and gain_ok and t_go_ok,
        n_condition=n_ok,
        gain_positive=gain_ok,
        t_go_condition=t_go_ok,
        t_go_min_s=t_go_min,
        t_go_s=None if t_go_s is None else float(t_go_s),
        reasons=tuple(reasons),
    )
