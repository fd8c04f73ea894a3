"""Tests of the 3D PNCAG law (Section 6 of Han, Bang, Yoo 2009), ``pncag_fdm.guidance.pncag3d``.

Golden values cite their source: the captions of Figs. 16-19 (paper) and the
reconstructed 3D cases and t = 0 rates of REFERENCE.md sections 1-2.
"""

from __future__ import annotations

import math

import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from pncag_fdm.core.state import AircraftState
from pncag_fdm.guidance import pncag3d as p3
from pncag_fdm.guidance.types import Plane, normal_accel_enu

FT = 0.3048
R_P = 1000.0  # REFERENCE.md section 2: R_p = 1 km
R_H = 304.8  # REFERENCE.md section 2: R_h = 1000 ft
N = 3.0


def params(alt_max_ft: float = math.inf, alt_min_ft: float = -math.inf, **kw) -> p3.PNCAG3DParams:
    return p3.PNCAG3DParams(
        navigation_constant=N,
        safety_radius_m=R_P,
        safety_half_height_m=R_H,
        altitude_min_m=alt_min_ft * FT,
        altitude_max_m=alt_max_ft * FT,
        **kw,
    )


def vel(speed: float, psi: float, gamma: float = 0.0) -> tuple[float, float, float]:
    c = math.cos(gamma)
    return (speed * c * math.cos(psi), speed * c * math.sin(psi), speed * math.sin(gamma))


# REFERENCE.md section 2: the reconstructed 3D cases.
OWN_3D = AircraftState((0.0, 0.0, 5490.0), vel(102.7, math.pi / 2, -0.0165))
INTRUDER_3D_I = AircraftState((37020.0, 37015.0, 4876.8), vel(102.7, math.pi))
INTRUDER_3D_II = AircraftState((0.0, 74030.0, 4876.8), vel(102.7, 1.5 * math.pi))
# Figure weights (REFERENCE.md section 1 table): (alt_max_ft, alt_min_ft)
FIG_LIMITS = {16: (20000.0, 10000.0), 17: (18000.0, 13000.0), 18: (20000.0, 10000.0), 19: (17000.0, 15000.0)}


# ---------------------------------------------------------------------------------------
# Weights (63)-(65)
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("figure", "eta_u_caption", "eta_d_caption"),
    [(16, "1.7966", "1.1078"), (17, "6.8861", "3.1654"), (18, "1.7966", "1.1078"), (19, "17.0", "17.0")],
)
def test_vertical_weights_reproduce_figure_captions(figure, eta_u_caption, eta_d_caption):
    """Captions of Figs. 16-19; alt_est = 16,000 ft, R_h = 1000 ft (REFERENCE.md section 1).

    Tolerance: half a unit of the caption's last printed digit (its own rounding).
    """
    alt_max_ft, alt_min_ft = FIG_LIMITS[figure]
    eta_u, eta_d = p3.vertical_weights(16000.0 * FT, alt_min_ft * FT, alt_max_ft * FT, 1000.0 * FT)
    for value, caption in ((eta_u, eta_u_caption), (eta_d, eta_d_caption)):
        decimals = len(caption.split(".")[1])
        assert abs(value - float(caption)) <= 0.5 * 10.0**-decimals


def test_vertical_weights_negative_margin_grows_and_stays_finite():
    base = p3.vertical_weights(5000.0, 4000.0, 6000.0, R_H)
    # margin of exactly zero gives 17 (Fig. 19)
    assert p3.vertical_weights(5000.0, 5000.0 - R_H, 5000.0 + R_H, R_H) == pytest.approx((17.0, 17.0), rel=1e-15)
    # one weight scale (1000 ft) of violation multiplies the exponential term by e
    eta_u, eta_d = p3.vertical_weights(5000.0, 5000.0 - R_H - 304.8, 5000.0 + R_H - 304.8, R_H)
    assert eta_u == pytest.approx(1.0 + 16.0 * math.e, rel=1e-12)
    assert eta_d == pytest.approx(1.0 + 16.0 / math.e, rel=1e-12)
    # absurd violation: clipped exponent, finite
    eta_u, _ = p3.vertical_weights(5000.0, 0.0, -1e7, R_H)
    assert math.isfinite(eta_u) and eta_u == pytest.approx(1.0 + 16.0 * math.exp(p3.MAX_WEIGHT_EXPONENT))
    # infinite limits: weight 1
    assert p3.vertical_weights(5000.0, -math.inf, math.inf, R_H) == (1.0, 1.0)
    assert base[0] > 1.0 and base[1] > 1.0


def test_altitude_estimate_is_intruder_height_at_front_entry():
    """Eq. (65) with sin^2 = z_T + v_Tz t_F, t_F the time the ray meets the circle (root found by brentq)."""
    own = AircraftState((0.0, 0.0, 3000.0), (20.0, 90.0, 0.0))
    intr = AircraftState((4300.0, 8700.0, 3100.0), (-30.0, -20.0, 4.0))
    geom = p3.geometry_3d(own, intr)
    assert abs(geom.range_xy_m * math.sin(geom.delta_rad)) < R_P  # the ray meets the circle
    ux, uy = geom.v_rel_mps[0], geom.v_rel_mps[1]

    def dist(t):
        return math.hypot(-geom.r_m[0] + ux * t, -geom.r_m[1] + uy * t) - R_P

    t_cpa = geom.range_xy_m * math.cos(geom.delta_rad) / geom.speed_xy_mps
    t_front = brentq(dist, 0.0, t_cpa, xtol=1e-12)
    est = p3.altitude_estimate(geom, 4.0, 3100.0, R_P)
    assert est == pytest.approx(3100.0 + 4.0 * t_front, abs=1e-6)
    # a level intruder: its own height
    assert p3.altitude_estimate(geom, 0.0, 3100.0, R_P) == 3100.0


# ---------------------------------------------------------------------------------------
# Conflict test
# ---------------------------------------------------------------------------------------


def test_cylinder_conflict_head_on_entry_and_exit_times():
    own = AircraftState((0.0, 0.0, 1000.0), (0.0, 100.0, 0.0))
    intr = AircraftState((0.0, 10000.0, 1100.0), (0.0, -100.0, 0.0))
    c = p3.cylinder_conflict(own, intr, params())
    assert c.conflict and c.closing and not c.inside
    assert c.entry_time_s == pytest.approx((10000.0 - R_P) / 200.0, rel=1e-12)
    assert c.exit_time_s == pytest.approx((10000.0 + R_P) / 200.0, rel=1e-12)
    assert p3.in_conflict_3d(own, intr, params())


@pytest.mark.parametrize(
    ("own", "intr", "expected"),
    [
        # passes 1 m above the top: no conflict
        (
            AircraftState((0.0, 0.0, 1000.0 + R_H + 1.0), (0.0, 100.0, 0.0)),
            AircraftState((0.0, 1e4, 1000.0), (0.0, 0.0, 0.0)),
            False,
        ),
        # horizontal miss by 1 m beyond R_p
        (
            AircraftState((R_P + 1.0, 0.0, 1000.0), (0.0, 100.0, 0.0)),
            AircraftState((0.0, 1e4, 1000.0), (0.0, 0.0, 0.0)),
            False,
        ),
        # exactly grazing the side: touching is not entering
        (
            AircraftState((R_P, 0.0, 1000.0), (0.0, 100.0, 0.0)),
            AircraftState((0.0, 1e4, 1000.0), (0.0, 0.0, 0.0)),
            False,
        ),
        # receding
        (
            AircraftState((0.0, 0.0, 1000.0), (0.0, -100.0, 0.0)),
            AircraftState((0.0, 1e4, 1000.0), (0.0, 0.0, 0.0)),
            False,
        ),
        # no relative motion, outside
        (AircraftState((0.0, 0.0, 1000.0), (5.0, 5.0, 0.0)), AircraftState((0.0, 1e4, 1000.0), (5.0, 5.0, 0.0)), False),
        # no relative motion, inside
        (AircraftState((0.0, 0.0, 1000.0), (5.0, 5.0, 0.0)), AircraftState((0.0, 10.0, 1000.0), (5.0, 5.0, 0.0)), True),
        # descending onto the top from above
        (
            AircraftState((0.0, 0.0, 2000.0), (0.0, 0.0, -10.0)),
            AircraftState((0.0, 100.0, 1000.0), (0.0, 0.0, 0.0)),
            True,
        ),
    ],
)
def test_cylinder_conflict_cases(own, intr, expected):
    assert p3.in_conflict_3d(own, intr, params()) is expected


def test_entering_the_top_while_the_range_opens_is_a_conflict():
    """A flat cylinder is entered through its top while |r| grows: the range rate is not the test."""
    own = AircraftState((900.0, 0.0, 400.0), (1.0, 0.0, -1.5))
    intr = AircraftState((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    c = p3.cylinder_conflict(own, intr, params())
    assert c.range_rate_mps > 0.0
    assert c.conflict and c.closing
    assert c.entry_time_s == pytest.approx((400.0 - R_H) / 1.5, rel=1e-12)
    assert c.exit_time_s == pytest.approx(100.0, rel=1e-12)  # leaves through the side at x = R_p


# ---------------------------------------------------------------------------------------
# Vertical candidates (66)-(69)
# ---------------------------------------------------------------------------------------


def test_rbar_eq66_with_sin_squared_is_the_ray_circle_intersection():
    """Eq. (66) with sin^2 against roots of |d + e s| = R_p found by brentq."""
    own = AircraftState((0.0, 0.0, 5000.0), (30.0, 100.0, 0.0))
    intr = AircraftState((1900.0, 8100.0, 5000.0), (0.0, 0.0, 0.0))
    geom = p3.geometry_3d(own, intr)
    c = p3.edge_candidates(own, intr, params())
    ex, ey = geom.v_rel_mps[0] / geom.speed_xy_mps, geom.v_rel_mps[1] / geom.speed_xy_mps

    def dist(s):
        return math.hypot(-geom.r_m[0] + ex * s, -geom.r_m[1] + ey * s) - R_P

    s_mid = geom.range_xy_m * math.cos(geom.delta_rad)
    front = brentq(dist, 0.0, s_mid, xtol=1e-10)
    rear = brentq(dist, s_mid, 2.0 * s_mid, xtol=1e-10)
    assert c[p3.Edge.UF].horizontal_distance_m == pytest.approx(front, abs=1e-6)
    assert c[p3.Edge.DR].horizontal_distance_m == pytest.approx(rear, abs=1e-6)
    # the printed sin(delta) (not squared) has no real root here although the ray meets the circle
    assert R_P**2 - geom.range_xy_m**2 * abs(math.sin(geom.delta_rad)) < 0.0


TURN_V = 100.0
TURN_PSI0 = math.radians(60.0)
TURN_RATE = math.radians(3.0)  # standard-rate turn
TURN_VZ = 2.0


def turning_own(t: float) -> tuple[AircraftState, tuple[float, float, float]]:
    """Ownship in a steady climbing turn: state and acceleration at time t (analytic)."""
    psi = TURN_PSI0 + TURN_RATE * t
    k = TURN_V / TURN_RATE
    p = (k * (math.sin(psi) - math.sin(TURN_PSI0)), -k * (math.cos(psi) - math.cos(TURN_PSI0)), 5000.0 + TURN_VZ * t)
    v = (TURN_V * math.cos(psi), TURN_V * math.sin(psi), TURN_VZ)
    a = (-TURN_V * TURN_RATE * math.sin(psi), TURN_V * TURN_RATE * math.cos(psi), 0.0)
    return AircraftState(p, v), a


def straight_intruder(x0: float, t: float) -> AircraftState:
    return AircraftState((x0 + 60.0 * t, 7000.0 - 10.0 * t, 4950.0), (60.0, -10.0, 0.0))


def straight_own(t: float) -> AircraftState:
    return AircraftState((50.0 * t, 100.0 * t, 5000.0 + 3.0 * t), (50.0, 100.0, 3.0))


H_FD = 1e-3  # s; central difference: truncation ~1e-8 relative here, round-off ~1e-9 (measured)


def fd_theta_v(own_at, intr_at, edge, t=0.0):
    cp = p3.edge_candidates(own_at(t + H_FD), intr_at(t + H_FD), params())[edge]
    cm = p3.edge_candidates(own_at(t - H_FD), intr_at(t - H_FD), params())[edge]
    return (cp.theta_v_rad - cm.theta_v_rad) / (2.0 * H_FD)


@pytest.mark.parametrize("edge", list(p3.Edge))
def test_eq69_matches_derivative_of_eq68_on_straight_relative_motion(edge):
    """Straight relative motion: psi_rel constant, d Rbar/dt = -V_xy exactly, so (69) is exact."""

    def intr_at(t):
        return straight_intruder(-900.0, t)

    c = p3.edge_candidates(straight_own(0.0), intr_at(0.0), params())[edge]
    assert c.horizontal_distance_m > 0.0  # the edge ahead
    fd = fd_theta_v(straight_own, intr_at, edge)
    assert c.theta_v_dot_rad_s == pytest.approx(fd, rel=1e-6)
    assert c.theta_v_dot_eq69_rad_s == pytest.approx(fd, rel=1e-6)


@pytest.mark.parametrize(("x0", "min_error", "max_error"), [(-700.0, 0.05, 0.21), (-100.0, 0.6, 2.7)])
def test_exact_theta_v_rate_on_a_turning_trajectory_and_size_of_eq69_error(x0, min_error, max_error):
    """Ownship in a 3 deg/s turn: the exact rate matches d/dt of (68); (69) does not.

    x0 = -700 m puts the ray 24 m off the intruder's centre, x0 = -100 m 621 m off. The
    measured relative error of the printed (69) (5-20 % and 66-260 %, quoted in the
    module docstring) is asserted to lie in the band given.
    """

    def own_at(t):
        return turning_own(t)[0]

    def intr_at(t):
        return straight_intruder(x0, t)

    own, acc = turning_own(0.0)
    cands = p3.edge_candidates(own, intr_at(0.0), params(), relative_accel_mps2=acc)
    errors = []
    for edge, c in cands.items():
        assert c.horizontal_distance_m > 0.0  # the edge ahead
        fd = fd_theta_v(own_at, intr_at, edge)
        assert c.theta_v_dot_rad_s == pytest.approx(fd, rel=1e-6)
        errors.append(abs(c.theta_v_dot_eq69_rad_s - fd) / abs(fd))
    assert min_error < min(errors) and max(errors) < max_error


def test_exact_rate_where_the_ray_misses_the_circle():
    """Ray 2.3 km off the centre: Rbar clamps to the closest approach and the rate is still d/dt of (68)."""

    def own_at(t):
        return turning_own(t)[0]

    def intr_at(t):
        return straight_intruder(-3000.0, t)

    own, acc = turning_own(0.0)
    g = p3.geometry_3d(own, intr_at(0.0))
    assert abs(g.range_xy_m * math.sin(g.delta_rad)) > R_P
    c = p3.edge_candidates(own, intr_at(0.0), params(), relative_accel_mps2=acc)[p3.Edge.UF]
    assert c.theta_v_dot_rad_s == pytest.approx(fd_theta_v(own_at, intr_at, p3.Edge.UF), rel=1e-6)


# ---------------------------------------------------------------------------------------
# Horizontal candidate (70)-(72)
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("side", [-1, 1])
def test_theta_h_rate_matches_numerical_derivative_on_a_turning_trajectory(side):
    def theta_h(t):
        g = p3.geometry_3d(turning_own(t)[0], straight_intruder(-700.0, t))
        return p3.horizontal_rate(g, R_P, side)

    th0, thd0 = theta_h(0.0)
    fd = (theta_h(H_FD)[0] - theta_h(-H_FD)[0]) / (2.0 * H_FD)
    assert thd0 == pytest.approx(fd, rel=1e-6)


def test_phi_rate_equals_eq71_where_defined():
    own = AircraftState((0.0, 0.0, 5000.0), (40.0, 90.0, 0.0))
    intr = AircraftState((3000.0, 6000.0, 5000.0), (-20.0, 5.0, 0.0))
    g = p3.geometry_3d(own, intr)
    assert g.phi_dot_rad_s == pytest.approx(p3.phi_rate_eq71(g), rel=1e-12)


def test_horizontal_rate_undefined_inside_circle():
    own = AircraftState((0.0, 0.0, 5000.0), (0.0, 100.0, 0.0))
    intr = AircraftState((0.0, 500.0, 4000.0), (0.0, 0.0, 0.0))
    assert p3.horizontal_rate(p3.geometry_3d(own, intr), R_P, 1) is None


@pytest.mark.parametrize(
    ("delta", "expected"), [(1e-3, 1), (-1e-3, -1), (0.0, -1), (1.7e-6, -1), (-1.7e-6, -1), (1.8e-6, 1)]
)
def test_side_rule_left_if_ccw_ties_right(delta, expected):
    """Section 6.5 side rule; |delta| <= 1e-4 deg (1.745e-6 rad, the scenario default) is a head-on tie,
    turned right (14 CFR 91.113(e))."""
    assert p3.choose_side(delta) == expected


def test_kept_side_is_used_and_returned():
    _, _, _, side, rates = p3.avoidance_command_3d(OWN_3D, INTRUDER_3D_II, params(), side=1)
    assert side == 1 and rates.side == 1
    assert rates.theta_h_rad == pytest.approx(math.pi / 2 + math.asin(R_P / 74030.0), rel=1e-12)


# ---------------------------------------------------------------------------------------
# Selection (73), Table 4, command (39)-(40)
# ---------------------------------------------------------------------------------------


def test_select_plane_ties_go_horizontal():
    assert p3.select_plane(2.0e-5, 1.0e-5, 2.0) == Plane.HORIZONTAL  # exact equality
    assert p3.select_plane(2.0e-5 * (1 + 1e-15), 1.0e-5, 2.0) == Plane.VERTICAL
    assert p3.select_plane(-2.0e-5, 1.0e-5, 1.0) == Plane.VERTICAL  # magnitudes
    assert p3.select_plane(0.0, 0.0, 17.0) == Plane.HORIZONTAL
    assert p3.select_plane(None, 1.0, 1.0) == Plane.VERTICAL  # no horizontal tangent


def test_table4_pairs_and_direction_latch():
    cands = p3.edge_candidates(OWN_3D, INTRUDER_3D_I, params())
    # above band: UR vs DF; |UR| < |DF| at t = 0 of 3D I
    assert p3.choose_edge(cands, p3.Band.ABOVE, False, True) == p3.Edge.UR
    assert p3.choose_edge(cands, p3.Band.ABOVE, False, True, vertical_direction=-1) == p3.Edge.DF
    assert p3.choose_edge(cands, p3.Band.BELOW, False, False, vertical_direction=-1) == p3.Edge.DR
    assert p3.choose_edge(cands, p3.Band.MIDDLE, False, True, vertical_direction=1) == p3.Edge.UF
    # inside the circle: rear edge of the face the ownship is beyond, whatever the latch
    assert p3.choose_edge(cands, p3.Band.ABOVE, True, True, vertical_direction=-1) == p3.Edge.UR
    assert p3.choose_edge(cands, p3.Band.BELOW, True, False, vertical_direction=1) == p3.Edge.DR
    assert p3.choose_edge(cands, p3.Band.MIDDLE, True, False) == p3.Edge.DR


def test_only_the_chosen_plane_commands_and_mapping_of_39_40():
    p_v = params(*FIG_LIMITS[16])
    a_h, a_v, plane, _, r = p3.avoidance_command_3d(OWN_3D, INTRUDER_3D_I, p_v)
    assert plane == Plane.VERTICAL and a_h == 0.0
    assert a_v == pytest.approx(N * r.geometry.speed_mps * r.theta_v_dot_rad_s, rel=1e-15)
    p_h = params(*FIG_LIMITS[17])
    a_h, a_v, plane, _, r = p3.avoidance_command_3d(OWN_3D, INTRUDER_3D_I, p_h)
    assert plane == Plane.HORIZONTAL and a_v == 0.0
    assert a_h == pytest.approx(N * r.geometry.speed_xy_mps * r.theta_h_dot_rad_s, rel=1e-15)


def test_plane_latch_parameter():
    p_h = params(*FIG_LIMITS[17])  # (73) says horizontal
    assert p3.avoidance_command_3d(OWN_3D, INTRUDER_3D_I, p_h, plane=Plane.VERTICAL)[2] == Plane.VERTICAL
    p_h_free = params(*FIG_LIMITS[17], latch_plane=False)
    assert p3.avoidance_command_3d(OWN_3D, INTRUDER_3D_I, p_h_free, plane=Plane.VERTICAL)[2] == Plane.HORIZONTAL
    assert p3.avoidance_command_3d(OWN_3D, INTRUDER_3D_I, p_h, plane=Plane.NONE)[2] == Plane.HORIZONTAL


def test_inside_circle_forces_vertical_and_holds_the_face():
    """Over the cylinder (R_Txy < R_p) a kept horizontal plane becomes vertical, on the upper face, in the hold."""
    own = AircraftState((0.0, 0.0, 1000.0 + R_H + 5.0), (0.0, 100.0, -1.0))
    intr = AircraftState((0.0, 200.0, 1000.0), (0.0, 0.0, 0.0))
    a_h, a_v, plane, _, r = p3.avoidance_command_3d(own, intr, params(), plane=Plane.HORIZONTAL, vertical_direction=-1)
    assert plane == Plane.VERTICAL and r.plane_forced and r.inside_circle
    assert r.chosen_edge == p3.Edge.UR
    assert r.vertical_phase is p3.VerticalPhase.HOLD
    assert a_h == 0.0 and a_v > 0.0  # sinking toward the face: pull up
    # the straight ray clears the top (no conflict), yet the law keeps the vertical avoidance until past
    from pncag_fdm.guidance.law import PNCAG, GuidanceMemory, PNCAGParams
    from pncag_fdm.guidance.types import Mode

    level = AircraftState(own.position_m, (0.0, 100.0, 0.0))
    assert not p3.in_conflict_3d(level, intr, params())
    law = PNCAG(PNCAGParams(law="3d", safety_radius_m=R_P, safety_half_height_m=R_H), (0.0, 1e5, 1000.0))
    memory = GuidanceMemory(Mode.AVOIDANCE, 0, -1, Plane.VERTICAL, 1)
    cmd, after = law.step(level, [intr], memory)
    assert cmd.mode == Mode.AVOIDANCE and after.plane == Plane.VERTICAL  # closing, inside the circle: kept
    past = AircraftState((0.0, 200.0 + R_P + 10.0, level.position_m[2]), level.velocity_mps)
    assert law.step(past, [intr], after)[0].mode == Mode.NAVIGATION  # horizontally clear and opening


TAU = 2.0  # the default vertical_hold_time_s


def _phase_case(z_own: float, vz_own: float, y_own: float, y_int: float = 0.0, x_int: float = 0.0):
    """Ownship flying north at 100 m/s toward a still intruder at height 1000 m."""
    own = AircraftState((0.0, y_own, z_own), (0.0, 100.0, vz_own))
    intr = AircraftState((x_int, y_int, 1000.0), (0.0, 0.0, 0.0))
    return p3.avoidance_command_3d(own, intr, params(), plane=Plane.VERTICAL, vertical_direction=1)


def test_reach_is_the_papers_pn_on_the_front_edge_without_a_floor():
    """Short of the face and outside the circle: a_v = N |v_rel| theta_v_dot of the front edge (Eqs. 40, 68).

    The case of the fault this replaces: 280 m before the edge, 19 m short of its height and on the
    straight line to it. PN on the edge point asks for nothing (the line of sight does not turn); the old
    floor of the aim distance (R_h) froze the aim point there and arrested the climb 19 m short.
    """
    rbar = 280.0
    climb = 100.0 * 19.0 / rbar  # on the straight line to the edge
    _, a_v, _, _, r = _phase_case(1000.0 + R_H - 19.0, climb, -(R_P + rbar))
    assert r.vertical_phase is p3.VerticalPhase.REACH
    uf = r.candidates[p3.Edge.UF]
    assert uf.horizontal_distance_m == pytest.approx(rbar, abs=1e-9)
    assert a_v == pytest.approx(N * r.geometry.speed_mps * uf.theta_v_dot_rad_s, abs=1e-15)
    assert abs(a_v) < 1e-9  # on the line of sight to the edge: no command
    # a little below that line: climb harder, toward the edge
    _, a_v_low, _, _, _ = _phase_case(1000.0 + R_H - 19.0, climb - 1.0, -(R_P + rbar))
    assert a_v_low > 0.0


def test_hold_levels_off_beyond_the_face():
    """Beyond the face and moving away from it: h_ddot = -h_dot / tau, a_v = that / cos(elevation of v_rel)."""
    _, a_v, _, _, r = _phase_case(1000.0 + R_H + 10.0, 5.0, -(R_P + 500.0))
    assert r.vertical_phase is p3.VerticalPhase.HOLD
    assert r.clearance_m == pytest.approx(10.0, abs=1e-9) and r.clearance_rate_mps == 5.0
    cos_el = 100.0 / math.hypot(100.0, 5.0)
    assert a_v == pytest.approx(-5.0 / TAU / cos_el, rel=1e-12)


def test_edge_phase_is_the_papers_pn_on_the_rear_edge_until_the_barrier():
    """Beyond the face, closing on it, outside the circle: PN on the rear edge (Table 4) while it is the larger.

    Far above and sinking slowly the PN term is kept to the bit; near the face and sinking fast the barrier
    b = -2 (h_dot + h / tau) / tau takes over.
    """
    _, a_v, _, _, r = _phase_case(1000.0 + R_H + 200.0, -1.0, -(R_P + 20000.0))
    assert r.vertical_phase is p3.VerticalPhase.EDGE and r.chosen_edge == p3.Edge.UR
    assert a_v == N * r.geometry.speed_mps * r.candidates[p3.Edge.UR].theta_v_dot_rad_s
    _, a_v, _, _, r = _phase_case(1000.0 + R_H + 2.0, -10.0, -(R_P + 3000.0))
    assert r.vertical_phase is p3.VerticalPhase.EDGE
    barrier = -2.0 * (-10.0 + 2.0 / TAU) / TAU
    assert a_v == pytest.approx(barrier / (100.0 / math.hypot(100.0, 10.0)), rel=1e-12)


def test_no_vertical_command_where_the_ray_misses_the_circle():
    """The horizontal ray passes 1.5 R_p from the centre: no face to clear, no vertical command."""
    _, a_v, _, _, r = _phase_case(1000.0, 0.0, -5000.0, x_int=1.5 * R_P)
    assert r.vertical_phase is p3.VerticalPhase.CLEAR and a_v == 0.0


# ---------------------------------------------------------------------------------------
# Paper cases at t = 0 (REFERENCE.md section 2)
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("intruder", "figure", "plane", "theta_h_quoted", "weighted_v_quoted"),
    [
        (INTRUDER_3D_I, 16, Plane.VERTICAL, 5.3e-5, 2.9e-5),
        (INTRUDER_3D_I, 17, Plane.HORIZONTAL, 5.3e-5, 1.1e-4),
        (INTRUDER_3D_II, 18, Plane.VERTICAL, 3.7e-5, 2.0e-5),
        (INTRUDER_3D_II, 19, Plane.HORIZONTAL, 3.7e-5, 1.9e-4),
    ],
)
def test_paper_cases_choice_at_t0(intruder, figure, plane, theta_h_quoted, weighted_v_quoted):
    """Plane each caption's text describes, and the t = 0 rates REFERENCE.md section 1 quotes.

    The quoted rates have two significant digits: tolerance half a unit of the last one.
    """
    p = params(*FIG_LIMITS[figure])
    assert p3.in_conflict_3d(OWN_3D, intruder, p)
    a_h, a_v, chosen, side, r = p3.avoidance_command_3d(OWN_3D, intruder, p)
    assert chosen == plane
    assert r.chosen_edge == p3.Edge.UR  # ownship above the cylinder: Table 4's UR vs DF
    assert side == -1  # head-on tie (3D II, delta ~ 3e-17) and 3D I (delta = -5.3e-7): right
    assert abs(abs(r.theta_h_dot_rad_s) - theta_h_quoted) <= 0.05 * 10 ** math.floor(math.log10(theta_h_quoted))
    weighted = r.eta * abs(r.theta_v_dot_rad_s)
    assert abs(weighted - weighted_v_quoted) <= 0.05 * 10 ** math.floor(math.log10(weighted_v_quoted))
    assert r.alt_est_m == pytest.approx(16000.0 * FT, abs=1e-9)  # level intruder at 16,000 ft


def simulate(intruder0: AircraftState, figure: int, dt: float = 0.5, t_end: float = 380.0):
    """The PNCAG law itself (mode logic included) on Euler-stepped point-mass kinematics at 2 Hz."""
    from pncag_fdm.guidance.law import PNCAG, PNCAGParams

    hi, lo = FIG_LIMITS[figure]  # (max, min), feet
    law = PNCAG(
        PNCAGParams(
            law="3d", safety_radius_m=R_P, safety_half_height_m=R_H, altitude_min_m=lo * FT, altitude_max_m=hi * FT
        ),
        (0.0, 74030.0, 4310.0),
    )
    po, vo = list(OWN_3D.position_m), list(OWN_3D.velocity_mps)
    pt, vt = list(intruder0.position_m), intruder0.velocity_mps
    memory, sep, planes = law.initial_memory(), math.inf, set()
    for k in range(int(t_end / dt)):
        own, intr = AircraftState(tuple(po), tuple(vo)), AircraftState(tuple(pt), vt)
        cmd, memory = law.step(own, [intr], memory, t_s=k * dt)
        if cmd.plane != Plane.NONE:
            planes.add(cmd.plane)
        acc = cmd.accel_enu()
        for i in range(3):
            po[i] += vo[i] * dt + 0.5 * acc[i] * dt * dt
            vo[i] += acc[i] * dt
            pt[i] += vt[i] * dt
        dh = math.hypot(po[0] - pt[0], po[1] - pt[1])
        sep = min(sep, max(dh / R_P, abs(po[2] - pt[2]) / R_H))
    return sep, planes


@pytest.mark.parametrize(
    ("intruder", "figure", "plane"),
    [
        (INTRUDER_3D_I, 16, Plane.VERTICAL),
        (INTRUDER_3D_I, 17, Plane.HORIZONTAL),
        (INTRUDER_3D_II, 18, Plane.VERTICAL),
        (INTRUDER_3D_II, 19, Plane.HORIZONTAL),
    ],
)
def test_paper_cases_closed_loop_keep_the_cylinder_clear(intruder, figure, plane):
    """Whole encounter: separation figure min max(d_h/R_p, |dz|/R_h) (REFERENCE.md section 3) >= 0.99.

    PN grazes the cylinder by design; 1 % (3 m of R_h) allows for the 0.5 s Euler steps.
    """
    sep, planes = simulate(intruder, figure)
    assert planes == {plane}
    assert sep >= 0.99


# ---------------------------------------------------------------------------------------
# Properties
# ---------------------------------------------------------------------------------------

coord = st.floats(-1e5, 1e5, allow_nan=False)
height = st.floats(0.0, 15000.0, allow_nan=False)
speed = st.floats(-300.0, 300.0, allow_nan=False)
accel = st.floats(-20.0, 20.0, allow_nan=False)
states = st.builds(
    lambda x, y, z, u, v, w: AircraftState((x, y, z), (u, v, w)), coord, coord, height, speed, speed, speed
)
#: every input of the 3D law's command: two states, a kept side, plane and face, a relative acceleration
LAW_INPUTS = {
    "own": states,
    "intr": states,
    "side": st.sampled_from([-1, 0, 1]),
    "plane": st.sampled_from([None, Plane.HORIZONTAL, Plane.VERTICAL]),
    "vdir": st.sampled_from([-1, 0, 1]),
    "acc": st.tuples(accel, accel, accel),
}


@settings(max_examples=300, deadline=None, database=None)
@given(**LAW_INPUTS)
def test_commands_finite_for_finite_geometries(own, intr, side, plane, vdir, acc):
    """Finite for every finite geometry, zero range and zero relative velocity included."""
    p = params(20000.0, 10000.0)
    a_h, a_v, chosen, s, r = p3.avoidance_command_3d(own, intr, p, side, plane, vdir, acc)
    assert math.isfinite(a_h) and math.isfinite(a_v)
    assert chosen in (Plane.HORIZONTAL, Plane.VERTICAL) and s in (-1, 1)
    assert (a_h == 0.0) or (a_v == 0.0)
    assert all(math.isfinite(c.theta_v_dot_rad_s) for c in r.candidates.values())
    # types.normal_accel_enu divides by |u| |u_xy|, which underflows for |u| below ~1e-154 m/s:
    # the ENU vector is checked for relative speeds a guidance update can meet.
    if r.geometry.speed_mps > 1e-100:
        assert all(math.isfinite(x) for x in normal_accel_enu(r.geometry.v_rel_mps, a_h, a_v))


def test_degenerate_geometries_are_defined():
    """Intruder straight above (r_xy = 0) with no horizontal relative motion: vertical, finite, upward escape."""
    own = AircraftState((10.0, 20.0, 1000.0), (0.0, 0.0, 5.0))
    intr = AircraftState((10.0, 20.0, 2000.0), (0.0, 0.0, 0.0))
    a_h, a_v, plane, side, r = p3.avoidance_command_3d(own, intr, params())
    assert plane == Plane.VERTICAL and r.inside_circle and r.chosen_edge == p3.Edge.DR
    assert a_h == 0.0 and math.isfinite(a_v) and a_v < 0.0  # climbing toward the bottom face: push away
    assert side == -1  # delta defined as 0: tie -> right


icoord = st.integers(-100_000, 100_000).map(float)
iheight = st.integers(0, 15_000).map(float)
istates = st.builds(
    lambda x, y, z, u, v, w: AircraftState((x, y, z), (u, v, w)), icoord, icoord, iheight, speed, speed, speed
)


@settings(max_examples=200, deadline=None, database=None)
@given(own=istates, intr=istates, dx=st.integers(-(10**6), 10**6), dy=st.integers(-(10**6), 10**6))
def test_horizontal_translation_changes_nothing(own, intr, dx, dy):
    """Integer positions and shifts keep r exact in floating point, so the outputs must be identical."""
    p = params(20000.0, 10000.0)

    def shift(s):
        return AircraftState((s.position_m[0] + dx, s.position_m[1] + dy, s.position_m[2]), s.velocity_mps)

    a = p3.avoidance_command_3d(own, intr, p)
    b = p3.avoidance_command_3d(shift(own), shift(intr), p)
    assert a[:4] == b[:4]
    assert a[4].candidates[a[4].chosen_edge].theta_v_dot_rad_s == b[4].candidates[b[4].chosen_edge].theta_v_dot_rad_s


@settings(max_examples=200, deadline=None, database=None)
@given(own=states, intr=states, angle=st.floats(-math.pi, math.pi, allow_nan=False))
def test_rotation_about_vertical_rotates_a_h_and_keeps_a_v(own, intr, angle):
    """Kept side/plane/face are passed to the rotated run so only continuous maps are compared."""
    p = params(20000.0, 10000.0)
    g = p3.geometry_3d(own, intr)
    assume(abs(g.range_xy_m - R_P) > 10.0 and g.speed_xy_mps > 1.0)
    ca, sa = math.cos(angle), math.sin(angle)

    def rot(s):
        (x, y, z), (u, v, w) = s.position_m, s.velocity_mps
        return AircraftState((ca * x - sa * y, sa * x + ca * y, z), (ca * u - sa * v, sa * u + ca * v, w))

    a_h, a_v, plane, side, r = p3.avoidance_command_3d(own, intr, p)
    b_h, b_v, plane_b, side_b, rb = p3.avoidance_command_3d(
        rot(own), rot(intr), p, side=side, plane=plane, vertical_direction=r.vertical_direction
    )
    assert (plane_b, side_b) == (plane, side)
    scale = 1e-9 + 1e-7 * (abs(a_h) + abs(a_v))
    assert abs(b_h - a_h) <= scale and abs(b_v - a_v) <= scale
    e_a = normal_accel_enu(r.geometry.v_rel_mps, a_h, a_v)
    e_b = normal_accel_enu(rb.geometry.v_rel_mps, b_h, b_v)
    expected = (ca * e_a[0] - sa * e_a[1], sa * e_a[0] + ca * e_a[1], e_a[2])
    assert all(abs(x - y) <= scale for x, y in zip(e_b, expected, strict=True))


def test_side_choice_survives_rotation_of_a_clear_geometry():
    own = AircraftState((0.0, 0.0, 5000.0), (0.0, 100.0, 0.0))
    intr = AircraftState((-300.0, 9000.0, 5000.0), (0.0, 0.0, 0.0))  # intruder slightly left: v_rel CW of LOS
    sides = set()
    for k in range(8):
        ang = k * math.pi / 4
        ca, sa = math.cos(ang), math.sin(ang)

        def rot(s, ca=ca, sa=sa):
            (x, y, z), (u, v, w) = s.position_m, s.velocity_mps
            return AircraftState((ca * x - sa * y, sa * x + ca * y, z), (ca * u - sa * v, sa * u + ca * v, w))

        sides.add(p3.avoidance_command_3d(rot(own), rot(intr), params())[3])
    assert sides == {-1}


# ---------------------------------------------------------------------------------------
# Parameters
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"navigation_constant": 0.0}, "navigation_constant"),
        ({"safety_radius_m": -1.0}, "safety_radius_m"),
        ({"safety_half_height_m": math.nan}, "safety_half_height_m"),
        ({"altitude_min_m": 5000.0, "altitude_max_m": 4000.0}, "altitude_min_m"),
        ({"tie_tolerance_rad": -1e-6}, "tie_tolerance_rad"),
        ({"vertical_hold_time_s": 0.0}, "vertical_hold_time_s"),
        ({"latch_plane": 1}, "latch_plane"),
    ],
)
def test_params_validation(kw, match):
    base = {"navigation_constant": N, "safety_radius_m": R_P, "safety_half_height_m": R_H}
    base.update(kw)
    with pytest.raises(ValueError, match=match):
        p3.PNCAG3DParams(**base)


def test_bad_side_and_direction_raise():
    with pytest.raises(ValueError, match="side"):
        p3.avoidance_command_3d(OWN_3D, INTRUDER_3D_I, params(), side=2)
    with pytest.raises(ValueError, match="vertical_direction"):
        p3.avoidance_command_3d(OWN_3D, INTRUDER_3D_I, params(), vertical_direction=5)


def test_blind_phase_just_before_the_front_edge():
    """Within blind_time_s V_xy of the front edge and still short of the face: no command.

    The sampled law's last update before the edge met PN's ZEM / t_go^2 singularity: 2400 m/s^2 measured
    on a random conflict (scripts/random_conflicts.py --seed 0 --only 269 with blind_time_s = 0).
    """
    rbar = 0.25 * 100.0 * 0.5  # half the blind distance at 100 m/s
    _, a_v, _, _, r = _phase_case(1000.0 + R_H - 0.01, 0.0, -(R_P + rbar))
    assert r.vertical_phase is p3.VerticalPhase.BLIND and a_v == 0.0
    pn = N * r.geometry.speed_mps * r.candidates[p3.Edge.UF].theta_v_dot_rad_s
    assert pn > 1.0  # what PN would have asked for, 1 cm short at 12.5 m: far above any other command here
    no_blind = p3.PNCAG3DParams(N, R_P, R_H, blind_time_s=0.0)
    own = AircraftState((0.0, -(R_P + rbar), 1000.0 + R_H - 0.01), (0.0, 100.0, 0.0))
    intr = AircraftState((0.0, 0.0, 1000.0), (0.0, 0.0, 0.0))
    _, a_v0, _, _, r0 = p3.avoidance_command_3d(own, intr, no_blind, plane=Plane.VERTICAL, vertical_direction=1)
    assert r0.vertical_phase is p3.VerticalPhase.REACH and a_v0 == pytest.approx(pn, rel=1e-12)


@settings(max_examples=400, deadline=None, database=None)
@given(**LAW_INPUTS)
def test_the_flown_command_equals_the_diagnostic_one_to_the_bit(own, intr, side, plane, vdir, acc):
    """The guidance loop's path (avoidance_command_3d_lean) and the diagnostic one (avoidance_rates_3d)
    are the same function with and without the intermediates: their commands agree exactly."""
    lean = p3.avoidance_command_3d_lean(own, intr, params(5000.0, 1000.0), side, plane, vdir, acc)
    a_h, a_v, pl, s, r = p3.avoidance_command_3d(own, intr, params(5000.0, 1000.0), side, plane, vdir, acc)
    assert lean == (a_h, a_v, pl, s, r.vertical_direction)
