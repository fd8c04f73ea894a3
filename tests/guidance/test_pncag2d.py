"""The 2D law of Section 2: LOS rate, obstacle cone, side choice, properties."""

import math

import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from pncag_fdm.core.state import AircraftState
from pncag_fdm.guidance import pncag2d
from pncag_fdm.guidance.law import PNCAG, GuidanceMemory, PNCAGParams
from pncag_fdm.guidance.types import Mode, normal_accel_enu

R_P = 1000.0


def _state(x, y, vx, vy, z=5490.0):
    return AircraftState((x, y, z), (vx, vy, 0.0))


finite = st.floats(-5e4, 5e4, allow_nan=False, allow_infinity=False)
speed = st.floats(-300.0, 300.0, allow_nan=False, allow_infinity=False)


@given(x=finite, y=finite, vx=speed, vy=speed, xt=finite, yt=finite, vxt=speed, vyt=speed)
def test_singularity_free_rate_equals_eq2_where_defined(x, y, vx, vy, xt, yt, vxt, vyt):
    """theta_dot of Eq. (2) as printed equals phi_dot + lambda_dot wherever cos(phi) is away from zero."""
    own, intr = _state(x, y, vx, vy), _state(xt, yt, vxt, vyt)
    rng = math.hypot(xt - x, yt - y)
    assume(rng > 1.5 * R_P)
    g = pncag2d.geometry_2d(own, intr)
    assume(abs(math.cos(g.los_angle_rad)) > 1e-3)
    ours = pncag2d.avoidance_rate(g, R_P, side=+1)
    printed = pncag2d.theta_rate_eq2(g, R_P)
    # both are sums of terms of size v/R; the difference is rounding, amplified by 1/cos(phi) <= 1e3
    scale = (g.v_rel_mps / g.range_m) / abs(math.cos(g.los_angle_rad)) + 1e-300
    assert abs(ours - printed) <= 1e-9 * scale


def test_los_rate_finite_on_the_y_axis():
    """The paper's own geometry (LOS along y) makes Eq. (2) divide by zero; our rate is finite."""
    g = pncag2d.geometry_2d(_state(0, 0, 0, 150), _state(0, 16667, 0, -100))
    assert g.los_angle_rad == pytest.approx(math.pi / 2)
    assert g.los_rate_radps == 0.0
    assert math.isfinite(pncag2d.avoidance_rate(g, R_P, -1))


def test_cone_test_and_range_rate():
    head_on = pncag2d.geometry_2d(_state(0, 0, 0, 150), _state(0, 16667, 0, -100))
    assert head_on.range_rate_mps == pytest.approx(-250.0)
    assert pncag2d.in_obstacle_cone(head_on, R_P)
    # relative velocity 10 deg off the LOS at 10 km: the cone half-angle is asin(0.1) = 5.74 deg
    v = 200.0
    off = pncag2d.geometry_2d(
        _state(0, 0, v * math.cos(math.radians(80)), v * math.sin(math.radians(80))), _state(0, 10000, 0, 0)
    )
    assert not pncag2d.in_obstacle_cone(off, R_P)
    opening = pncag2d.geometry_2d(_state(0, 0, 0, -150), _state(0, 16667, 0, -100))
    assert not pncag2d.in_obstacle_cone(opening, R_P)


def test_side_rule_and_tie():
    """Section 6.5: psi_rel > phi goes left; a head-on tie within the tolerance turns right."""
    left = pncag2d.geometry_2d(_state(0, 0, -5, 150), _state(0, 10000, 0, 0))
    right = pncag2d.geometry_2d(_state(0, 0, 5, 150), _state(0, 10000, 0, 0))
    assert pncag2d.choose_side(left) == 1
    assert pncag2d.choose_side(right) == -1
    tie = pncag2d.geometry_2d(_state(0, 0, 1e-9, 150), _state(0, 10000, 0, 0))
    assert abs(tie.relative_bearing_rad) < pncag2d.DEFAULT_TIE_TOLERANCE_RAD
    assert pncag2d.choose_side(tie) == -1


def test_command_turns_to_the_chosen_side():
    """Right side: a < 0 turns v_rel clockwise, away from the LOS, at t = 0 of a head-on case."""
    g = pncag2d.geometry_2d(_state(0, 0, 0, 150), _state(0, 16667, 0, -100))
    a_right = pncag2d.avoidance_accel(g, 3.0, R_P, -1)
    a_left = pncag2d.avoidance_accel(g, 3.0, R_P, +1)
    assert a_right < 0 < a_left
    assert a_left == pytest.approx(-a_right)


def test_inside_the_circle_escapes_outward():
    """Inside R_p the law turns v_rel toward phi + pi through the kept side."""
    # intruder 500 m north, v_rel pointing east (perpendicular): turn toward south (clockwise)
    g = pncag2d.geometry_2d(_state(0, 0, 100, -1), _state(0, 500, 0, 0))
    a = pncag2d.avoidance_accel(g, 3.0, R_P, side=+1)
    assert a < 0.0
    # pointing straight at the intruder: the kept side decides the direction
    g2 = pncag2d.geometry_2d(_state(0, 0, 0, 100), _state(0, 500, 0, 0))
    assert pncag2d.avoidance_accel(g2, 3.0, R_P, side=+1) > 0.0
    assert pncag2d.avoidance_accel(g2, 3.0, R_P, side=-1) < 0.0


law = PNCAG(PNCAGParams(law="2d", safety_radius_m=R_P), goal_m=(0.0, 20000.0, 5490.0))


@given(
    x=finite, y=finite, vx=speed, vy=speed, xt=finite, yt=finite, vxt=speed, vyt=speed, side=st.sampled_from([0, 1, -1])
)
def test_commands_finite_for_random_geometries(x, y, vx, vy, xt, yt, vxt, vyt, side):
    """The law never raises and its commands are finite for finite geometries (coincident
    positions excepted: no line of sight; the law then ignores that intruder)."""
    own, intr = _state(x, y, vx, vy), _state(xt, yt, vxt, vyt)
    assume(math.hypot(vx, vy) > 1.0)
    mem = GuidanceMemory(Mode.AVOIDANCE, 0, side) if side else GuidanceMemory()
    cmd, _ = law.step(own, [intr], mem)
    assert all(math.isfinite(c) for c in (cmd.a_h_mps2, cmd.a_v_mps2, *cmd.accel_enu()))


def _avoid_vector(own, intr, side):
    g = pncag2d.geometry_2d(own, intr)
    a = pncag2d.avoidance_accel(g, 3.0, R_P, side)
    u = tuple(o - i for o, i in zip(own.velocity_mps, intr.velocity_mps, strict=True))
    return a, normal_accel_enu(u, a, 0.0)


@given(
    x=finite,
    y=finite,
    vx=speed,
    vy=speed,
    xt=finite,
    yt=finite,
    vxt=speed,
    vyt=speed,
    dx=finite,
    dy=finite,
    rot=st.floats(-math.pi, math.pi),
)
def test_translation_and_rotation_invariance(x, y, vx, vy, xt, yt, vxt, vyt, dx, dy, rot):
    """The avoidance command depends only on the relative geometry: translating both aircraft
    horizontally leaves it unchanged, rotating both about the vertical rotates its ENU vector."""
    assume(math.hypot(xt - x, yt - y) > 1.2 * R_P and math.hypot(vx - vxt, vy - vyt) > 1.0)
    own, intr = _state(x, y, vx, vy), _state(xt, yt, vxt, vyt)
    g = pncag2d.geometry_2d(own, intr)
    # away from the tie at 0 and from +-pi (straight away from the intruder), where the side is a convention:
    # a rotation's rounding moves a bearing of exactly pi to -pi + 1 ulp and flips it
    assume(1e-3 < abs(g.relative_bearing_rad) < math.pi - 1e-3)
    side = pncag2d.choose_side(g)
    a, vec = _avoid_vector(own, intr, side)
    # the side chosen is itself invariant
    moved_own, moved_int = _state(x + dx, y + dy, vx, vy), _state(xt + dx, yt + dy, vxt, vyt)
    assert pncag2d.choose_side(pncag2d.geometry_2d(moved_own, moved_int)) == side
    a_moved, _ = _avoid_vector(moved_own, moved_int, side)
    # positions up to 1e5 m enter through differences: rounding of 1e5 * 2**-52 on a range >= 1.2 km
    assert a_moved == pytest.approx(a, rel=1e-8, abs=1e-12)
    c, s = math.cos(rot), math.sin(rot)

    def R(px, py):
        return c * px - s * py, s * px + c * py

    rot_own, rot_int = _state(*R(x, y), *R(vx, vy)), _state(*R(xt, yt), *R(vxt, vyt))
    assert pncag2d.choose_side(pncag2d.geometry_2d(rot_own, rot_int)) == side
    a_rot, vec_rot = _avoid_vector(rot_own, rot_int, side)
    ex, ey = R(vec[0], vec[1])
    tol = 1e-8 * abs(a) + 1e-12
    assert abs(vec_rot[0] - ex) <= tol and abs(vec_rot[1] - ey) <= tol and vec_rot[2] == 0.0
