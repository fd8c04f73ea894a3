"""Parameters of the 3D PNCAG law (Section 6)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..types import DEFAULT_TIE_TOLERANCE_RAD


def _check_finite_positive(name: str, value: float) -> None:
    if not (isinstance(value, int | float) and math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")


@dataclass(frozen=True, slots=True)
class PNCAG3DParams:
    """Parameters of the 3D law.

    Attributes
    ----------
    navigation_constant:
        ``N`` of Eqs. (39)-(40), > 0.
    safety_radius_m:
        ``R_p``, cylinder radius, m, > 0.
    safety_half_height_m:
        ``R_h``, cylinder half height, m, > 0.
    altitude_min_m, altitude_max_m:
        Operating band of the weights (63)-(64), m; may be infinite (then the
        corresponding weight is 1); ``altitude_min_m < altitude_max_m``.
    tie_tolerance_rad:
        ``|delta|`` at or below this is a head-on tie, broken to the right, rad, >= 0.
    latch_plane:
        When True, a plane passed to :func:`avoidance_command_3d` is kept (the plane of
        (73) is latched for one avoidance); when False the plane is re-chosen by (73)
        at every call, as the paper does. Latching stops the chattering of (73) when
        ``|theta_h_dot|`` and ``eta |theta_v_dot|`` are close, where the plane flips every
        update and neither PN loop converges, and it stops a vertical avoidance from
        being abandoned for a horizontal one after the ownship has committed to it.
    vertical_hold_time_s:
        Time constant ``tau`` of the vertical hold (the terminal phase of a vertical
        avoidance, not in the paper), s, > 0. See "Terminal phase" in the module docstring.
    blind_time_s:
        Within this time of the front edge (``Rbar < blind_time_s V_xy``) the vertical PN is
        switched off (no command), s, >= 0: PN's command grows as ``ZEM / t_go^2`` there and
        a sampled law meets that singularity at its last update before the edge.
    horizon_s:
        ``T``, s, >= 0; 0 (the paper's law) leaves Eqs. (39)-(40) as they are. With ``T > 0`` (DO-365's
        well-clear region, see "The well-clear region" in :mod:`.command`) the vertical PN aims at the
        front edge of the cylinder swept ``T`` of relative motion toward the ownship, and the horizontal
        command is multiplied by :func:`~pncag_fdm.guidance.pncag2d.well_clear_gain`.
    """

    navigation_constant: float
    safety_radius_m: float
    safety_half_height_m: float
    altitude_min_m: float = -math.inf
    altitude_max_m: float = math.inf
    tie_tolerance_rad: float = DEFAULT_TIE_TOLERANCE_RAD
    latch_plane: bool = True
    vertical_hold_time_s: float = 2.0
    blind_time_s: float = 0.25
    horizon_s: float = 0.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.horizon_s) and self.horizon_s >= 0.0):
            raise ValueError(f"horizon_s must be a non-negative finite number, got {self.horizon_s!r}")
        _check_finite_positive("navigation_constant", self.navigation_constant)
        _check_finite_positive("safety_radius_m", self.safety_radius_m)
        _check_finite_positive("safety_half_height_m", self.safety_half_height_m)
        if math.isnan(self.altitude_min_m) or math.isnan(self.altitude_max_m):
            raise ValueError("altitude_min_m and altitude_max_m must not be NaN")
        if not self.altitude_min_m < self.altitude_max_m:
            raise ValueError(
                f"altitude_min_m ({self.altitude_min_m!r}) must be below altitude_max_m ({self.altitude_max_m!r})"
            )
        if not (math.isfinite(self.tie_tolerance_rad) and 0.0 <= self.tie_tolerance_rad < math.pi):
            raise ValueError(f"tie_tolerance_rad must be in [0, pi), got {self.tie_tolerance_rad!r}")
        if not isinstance(self.latch_plane, bool):
            raise ValueError(f"latch_plane must be a bool, got {self.latch_plane!r}")
        _check_finite_positive("vertical_hold_time_s", self.vertical_hold_time_s)
        if not (
            isinstance(self.blind_time_s, int | float) and math.isfinite(self.blind_time_s) and self.blind_time_s >= 0
        ):
            raise ValueError(f"blind_time_s must be a non-negative finite number, got {self.blind_time_s!r}")
