r"""The 3D PNCAG law of Section 6 (Eqs. 39-73, Table 4) as pure functions.

Geometry (Figs. 7-14), local ENU frame, SI units, radians:

* ``r = p_T - p`` from the ownship to the intruder, ``r_xy`` its horizontal part,
  ``R_Txy = |r_xy|``, ``phi = atan2(r_y, r_x)`` (the horizontal line of sight);
* ``v_rel = v - v_T``; in the intruder's frame the ownship moves along ``v_rel``;
  ``V_xy = |v_rel,xy|``, ``psi_rel = atan2(v_rel,y, v_rel,x)``;
* ``delta = wrap(psi_rel - phi)`` (Eqs. 45, 67), computed as the signed angle
  ``atan2((r_xy x v_rel,xy)_z, r_xy . v_rel,xy)`` from the line of sight to ``v_rel,xy``;
* the safety region is a cylinder of radius ``R_p`` and half height ``R_h`` about the
  intruder: ``|p_xy - p_T,xy| < R_p`` and ``|z - z_T| < R_h``.

The law (Eqs. 39-40) steers ``v_rel`` toward an *avoidance vector* through an edge of
the cylinder, with proportional navigation in one of two planes:

.. math::

    a_h = N\,|v_{rel,xy}|\,\dot\theta_h, \qquad a_v = N\,|v_{rel}|\,\dot\theta_v .

The paper writes ``v_rel`` in both. Here the components are those of
:class:`~pncag_fdm.guidance.types.GuidanceCommand` with reference velocity
``u = v_rel``: ``a_h`` acts along the horizontal normal of ``v_rel`` and turns
``psi_rel`` at ``a_h / |v_rel,xy|``, ``a_v`` acts along its vertical normal and turns
its elevation at ``a_v / |v_rel|``. With the factors above, each plane's direction of
``v_rel`` turns at ``N`` times the rate of its avoidance vector, which is what PN asks.

Printed discrepancies of Section 6 and how this module handles them
--------------------------------------------------------------------
1. Eqs. (65) and (66) print ``sqrt(R_p^2 - R_Txy^2 sin(delta))``; the root of the
   ray-circle equation (55)-(56) holds ``sin^2(delta)``. Implemented with ``sin^2``.
2. Eq. (67) writes ``delta = psi_rel - asin((y_T - y)/R_Txy)``: ``asin`` folds the line
   of sight into (-pi/2, pi/2] and gives the wrong ``phi`` for any intruder to the
   west. Implemented with the signed angle (atan2).
3. Eq. (69) assumes ``d Rbar/dt = -v_rel,xy``. Differentiating the ray-circle
   intersection (66) exactly (see :func:`edge_candidates`) gives

   .. math:: \dot{\bar R} = -V_{xy} - \sigma\,\frac{R_{Txy}\sin\delta\,\bar R}{S}\,\dot\psi_{rel},
             \qquad S = \sqrt{R_p^2 - R_{Txy}^2\sin^2\delta},

   with ``sigma = -1`` for the front and ``+1`` for the rear edge. The assumption is
   exact when ``psi_rel`` is constant (straight relative motion, and also during a
   vertical avoidance, whose command does not turn ``psi_rel``), and wrong when
   ``v_rel`` turns horizontally (a horizontal manoeuvre, a turning intruder, a
   navigation turn): the edge point then slides along the circle, by an amount that
   grows without bound as the ray becomes tangent (``S -> 0``). The module
   implements the exact derivative of (68); ``psi_rel_dot`` comes from the optional
   relative acceleration (default zero: straight relative motion, where it equals
   (69)). Each candidate also carries the printed (69) for comparison. Measured in
   ``tests/guidance/test_pncag3d.py`` (ownship in a 3 deg/s turn at 100 m/s, 7 km from the
   intruder): with the ray 24 m off the intruder's centre the printed (69) is off by
   5-20 % of the exact rate; with the ray 621 m off (``delta`` = 0.089 rad) by 66-260 %,
   with the wrong sign for the two front edges. In the paper's cases at t = 0 (on a
   collision course, ``sin(delta) ~ 0``, straight flight) the difference is nil.
4. Eq. (71) divides by ``R_Txy cos(phi)`` (singular for a line of sight along y, the
   paper's own geometry); implemented as ``phi_dot = (r x r_dot)_z / R_Txy^2``.
5. Eqs. (63)-(64): the scale "1000" is 1000 ft = 304.8 m (the captions of Figs. 16-19
   come out only in feet). See :func:`vertical_weights` for negative margins.
6. Table 4 says ``min[...]`` of two rates without saying of what; (73) compares
   magnitudes, so the candidate of smaller ``|theta_v_dot|`` is taken.
7. Eq. (73) picks the weight through an indicator vector built from exact float
   equalities ``sign(|theta_v| - |theta_vXX|) + 1`` (1 for the chosen edge, but also 2
   for an edge outside the altitude band's pair whose rate happens to be smaller),
   and gives ``A = B = 0`` (no command at all) when the two weighted rates are equal.
   Here: ``eta = eta_U`` if the chosen edge is an upper one, ``eta_D`` if lower;
   vertical iff ``|theta_h_dot| > eta |theta_v_dot|``, horizontal otherwise
   (equality included: the weights exist to favour horizontal manoeuvres).
8. Every formula assumes ``R_T > R_p``. A vertical avoidance passes over or under the
   cylinder with ``R_Txy < R_p``, where the horizontal tangent does not exist and the
   front edge is behind. See "Inside the circle" below.

The terminal phase of a vertical avoidance (not in the paper)
--------------------------------------------------------------
PN on an edge point is singular as the point is reached (``theta_v_dot ~ ZEM / t_go^2``), and
beyond the front edge the paper's formulas have no point to aim at. With ``h`` the ownship's
height beyond the chosen face (positive clear of the cylinder) and ``h_dot`` its rate relative
to the intruder, the vertical command has four phases (:class:`VerticalPhase`,
:func:`vertical_command`):

* ``REACH``, short of the face and horizontally outside the circle: the paper's PN on the
  face's front edge point, which brings the ownship to the face's height as it reaches the
  circle (no floor on the aim distance: a floor freezes the aim point ahead of the ownship, and
  PN on a point that moves with the ownship only nulls the vertical rate, short of the face);
* ``BLIND``, the same within ``blind_time_s`` of the edge: no command, where a sampled law would
  meet PN's singularity at its last update;
* ``EDGE``, beyond the face, outside the circle, closing on it: the paper's PN on the rear edge
  (Table 4's pair above or below the cylinder), bounded below by the barrier;
* ``HOLD``, inside the circle, or beyond the face and moving away from it: a level-off
  ``h_ddot = -h_dot / tau`` bounded below by the barrier ``h_ddot >= -2 (h_dot + h / tau) / tau``,
  which keeps ``h_dot >= -h / tau`` and pushes the ownship out of the cylinder when ``h < 0``;
* ``CLEAR``, where the horizontal ray misses the circle or the circle is behind: no command.

Inside the circle the plane is forced to vertical, except inside the cylinder itself during a
horizontal avoidance, where the 2D law's escape rule is flown. The law
(:class:`pncag_fdm.guidance.law.PNCAG`) keeps an avoidance until the threat is past
(horizontally outside the circle and opening), so the hold lasts over the whole cylinder.

Modules: :mod:`.params`, :mod:`.geometry` (relative geometry and the conflict test),
:mod:`.candidates` (weights, edge candidates, Table 4, the horizontal tangent, Eq. 73),
:mod:`.command` (the command and its terminal phases); this package exports their public names.
"""

from ..types import DEFAULT_TIE_TOLERANCE_RAD
from .candidates import (
    EDGE_TABLE,
    MAX_WEIGHT_EXPONENT,
    TABLE4_PAIRS,
    WEIGHT_GAIN,
    WEIGHT_SCALE_M,
    Band,
    Edge,
    EdgeCandidate,
    altitude_band,
    altitude_estimate,
    choose_edge,
    choose_side,
    edge_candidates,
    horizontal_rate,
    phi_rate_eq71,
    select_plane,
    vertical_weights,
)
from .command import (
    AvoidanceRates3D,
    VerticalPhase,
    avoidance_command_3d,
    avoidance_command_3d_lean,
    avoidance_rates_3d,
    vertical_command,
)
from .geometry import CylinderConflict, Geometry3D, cylinder_conflict, geometry_3d, in_conflict_3d
from .params import PNCAG3DParams

__all__ = [
    "DEFAULT_TIE_TOLERANCE_RAD",
    "EDGE_TABLE",
    "MAX_WEIGHT_EXPONENT",
    "TABLE4_PAIRS",
    "WEIGHT_GAIN",
    "WEIGHT_SCALE_M",
    "AvoidanceRates3D",
    "Band",
    "CylinderConflict",
    "Edge",
    "EdgeCandidate",
    "Geometry3D",
    "PNCAG3DParams",
    "VerticalPhase",
    "altitude_band",
    "altitude_estimate",
    "avoidance_command_3d",
    "avoidance_command_3d_lean",
    "avoidance_rates_3d",
    "choose_edge",
    "choose_side",
    "cylinder_conflict",
    "edge_candidates",
    "geometry_3d",
    "horizontal_rate",
    "in_conflict_3d",
    "phi_rate_eq71",
    "select_plane",
    "vertical_command",
    "vertical_weights",
]
