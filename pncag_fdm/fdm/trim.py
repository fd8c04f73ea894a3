"""A Newton trim of straight, wings-level flight on a JSBSim model: the fallback of JSBSim's own.

JSBSim's trim (``FGTrim``, mode ``tFull``) solves one axis at a time: udot with the throttle,
wdot with alpha, qdot with the pitch trim, vdot with the roll angle, pdot with the aileron and
rdot with the rudder, each by bracketing and regula falsi, and fails unless all six end inside
their tolerances. Where the model's forces step with alpha there is no point that does: the f16's
leading-edge flap (f16.xml ``fcs/lef-pos-rad``) jumps from 0 to 15 deg as alpha passes 0.0873
rad and to 25 deg at 0.2618 rad, a step of 0.14 ft/s^2 in wdot at the trim, so JSBSim's trim
fails wherever the trim alpha falls on it (149.0 m/s at 5490 m, 130.5 m/s at 3000 m: one dynamic
pressure per step) although the aircraft trims on either side.

:func:`newton_trim` solves the same six equations for the same six unknowns at once: a damped
Newton iteration with a finite-difference Jacobian, every unknown held inside its bounds and the
throttle inside the profile's range (no afterburner unless the profile allows it), to the same
tolerances JSBSim's trim uses (``FGTrimAxis``: 1e-3 ft/s^2 on udot, vdot and wdot, 1e-4 rad/s^2
on pdot, qdot and rdot). On a step it ends on the side with the smaller residual, which
:attr:`TrimResult.acceptable` bounds. Each evaluation re-runs the initial condition until the accelerations
stop changing, as ``FGTrimAxis::Run`` does, with JSBSim's trim status set as during its own trim.

It leaves the FDM in the trimmed state with its derivatives initialised (``run_ic``), as a
successful JSBSim trim does, and its initial condition at the trimmed attitude. (JSBSim's
attitude setters cannot restore the initial condition's quaternion to the bit, so
:class:`~pncag_fdm.fdm.aircraft.JSBSimAircraft` flies the next reset on a new FDM.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: The accelerations trimmed, in JSBSim's units, with FGTrimAxis's tolerances.
STATES = (
    ("accelerations/udot-ft_sec2", 1e-3),
    ("accelerations/wdot-ft_sec2", 1e-3),
    ("accelerations/qdot-rad_sec2", 1e-4),
    ("accelerations/vdot-ft_sec2", 1e-3),
    ("accelerations/pdot-rad_sec2", 1e-4),
    ("accelerations/rdot-rad_sec2", 1e-4),
)
#: Residuals a trim may keep when no exact equilibrium exists because the model steps at it
#: (see :attr:`TrimResult.acceptable`): 0.1 ft/s^2 (0.003 g) on udot, vdot and wdot, 1e-3
#: rad/s^2 on pdot, qdot and rdot.
ACCEPT = (0.1, 0.1, 1e-3, 0.1, 1e-3, 1e-3)
_ALPHA, _THROTTLE, _PITCH_TRIM, _PHI, _AILERON, _RUDDER = range(6)
#: Finite-difference step of every unknown (rad, throttle command, normalised surface commands).
_STEP = 1e-4
_MAX_ITERATIONS = 40
_MAX_SETTLE_RUNS = 100


@dataclass(frozen=True)
class TrimResult:
    """What :func:`newton_trim` found: the unknowns, the residuals scaled by their tolerances."""

    converged: bool
    iterations: int
    alpha_rad: float
    throttle: float
    pitch_trim: float
    phi_rad: float
    aileron: float
    rudder: float
    scaled_residuals: tuple[float, ...]
    #: names of the unknowns that ended on a bound (the throttle at full power, say)
    at_bounds: tuple[str, ...] = ()

    @property
    def worst(self) -> float:
        """The largest residual in tolerances (at most 1 when converged)."""
        return max(abs(r) for r in self.scaled_residuals)

    @property
    def residuals(self) -> tuple[float, ...]:
        """udot, wdot, qdot, vdot, pdot, rdot in JSBSim's units (ft/s^2, rad/s^2)."""
        return tuple(r * tol for r, (_, tol) in zip(self.scaled_residuals, STATES, strict=True))

    @property
    def acceptable(self) -> bool:
        """Converged, or every residual within :data:`ACCEPT`.

        A model with a step in its aerodynamics has no equilibrium at the conditions where the
        trim falls on the step: the f16's leading-edge flap jumps from 0 to 15 deg as alpha
        passes 0.0873 rad (f16.xml ``fcs/lef-pos-rad``), a step of 0.14 ft/s^2 in wdot at
        the trim, so near 149 m/s at 5490 m (and at the same dynamic pressure elsewhere: 130.5
        m/s at 3000 m) wdot is +0.006 ft/s^2 just below the step and -0.135 ft/s^2 above it.
        The descent keeps the side with the smaller residual, at most half the step. A
        residual vertical acceleration of 0.1 ft/s^2 (0.03 m/s^2) is what the autopilot's
        altitude loop (k_h 0.16 1/s^2 on the f16) holds with 0.2 m of altitude error before its
        integral removes it, a thousandth of the flight-path changes the guidance commands.
        A point where an unknown sits on its bound is not accepted that way: there the
        residual is the edge of the envelope (full throttle at the top speed), not a step.
        """
        if self.converged:
            return True
        # at a bound the residual is the envelope's edge (full throttle, say), not a step: refused
        return not self.at_bounds and all(abs(r) <= a for r, a in zip(self.residuals, ACCEPT, strict=True))


class _Problem:
    def __init__(self, fdm, engines: int):
        self.fdm = fdm
        self.engines = engines
        self.tol = np.array([t for _, t in STATES])

    def apply(self, x: np.ndarray) -> None:
        f = self.fdm
        for i in range(self.engines):
            f[f"fcs/throttle-cmd-norm[{i}]"] = float(x[_THROTTLE])
        f["fcs/pitch-trim-cmd-norm"] = float(x[_PITCH_TRIM])
        f["fcs/aileron-cmd-norm"] = float(x[_AILERON])
        f["fcs/rudder-cmd-norm"] = float(x[_RUDDER])
        # roll first: JSBSim's alpha setter keeps the roll angle, the flight path and the speed
        f["ic/phi-rad"] = float(x[_PHI])
        f["ic/alpha-rad"] = float(x[_ALPHA])

    def residuals(self, x: np.ndarray) -> np.ndarray:
        """The six accelerations over their tolerances, once the FCS and engines have settled."""
        self.apply(x)
        f = self.fdm
        last = None
        for _ in range(_MAX_SETTLE_RUNS):
            f.run_ic()
            r = np.array([f[name] for name, _ in STATES])
            if last is not None and np.all(np.abs(r - last) < self.tol):
                break
            last = r
        return r / self.tol


def newton_trim(
    fdm,
    *,
    engines: int,
    throttle_range: tuple[float, float],
    alpha_range_rad: tuple[float, float] = (math.radians(-10.0), math.radians(30.0)),
) -> TrimResult:
    """Trim the FDM's initial condition (speed, flight path, heading set) in straight flight.

    Parameters
    ----------
    fdm:
        A loaded ``jsbsim.FGFDMExec`` whose ``ic/`` speed, flight path and heading are set.
    engines:
        Number of engines; all get the same throttle command.
    throttle_range:
        The ``fcs/throttle-cmd-norm`` range the trim may use (the profile's).
    alpha_range_rad:
        Bounds of the angle of attack searched. The search starts at 3 deg, the middle of the
        throttle range, wings level and neutral surfaces.

    Returns
    -------
    TrimResult
        ``converged`` is False when the iteration ends with a residual above its tolerance
        (the FDM is then left at the best point found, not trimmed).
    """
    lo = np.array([alpha_range_rad[0], throttle_range[0], -1.0, -0.5, -1.0, -1.0])
    hi = np.array([alpha_range_rad[1], throttle_range[1], 1.0, 0.5, 1.0, 1.0])
    x = np.array([math.radians(3.0), 0.5 * (throttle_range[0] + throttle_range[1]), 0.0, 0.0, 0.0, 0.0])
    problem = _Problem(fdm, engines)
    fdm.set_trim_status(True)
    try:
        r = problem.residuals(x)
        iterations = 0
        while np.max(np.abs(r)) > 1.0 and iterations < _MAX_ITERATIONS:
            iterations += 1
            jac = np.empty((6, 6))
            for j in range(6):
                h = _STEP if x[j] + _STEP <= hi[j] else -_STEP
                xj = x.copy()
                xj[j] += h
                jac[:, j] = (problem.residuals(xj) - r) / h
            step = np.linalg.lstsq(jac, -r, rcond=None)[0]
            norm = float(np.linalg.norm(r))
            lam = 1.0
            while True:
                trial = np.clip(x + lam * step, lo, hi)
                rt = problem.residuals(trial)
                if np.linalg.norm(rt) < norm or lam < 1e-3:
                    break
                lam *= 0.5
            if np.linalg.norm(rt) >= norm:  # no descent along the Newton direction: stuck
                break
            x, r = trial, rt
        # leave the FDM at x, derivatives initialised by run_ic, as JSBSim's trim does
        r = problem.residuals(x)
    finally:
        fdm.set_trim_status(False)
    converged = bool(np.max(np.abs(r)) <= 1.0)
    names = ("alpha", "throttle", "pitch_trim", "phi", "aileron", "rudder")
    span = hi - lo
    at_bounds = tuple(n for n, v, a, b, w in zip(names, x, lo, hi, span, strict=True) if min(v - a, b - v) <= 1e-9 * w)
    return TrimResult(
        converged=converged,
        iterations=iterations,
        alpha_rad=float(x[_ALPHA]),
        throttle=float(x[_THROTTLE]),
        pitch_trim=float(x[_PITCH_TRIM]),
        phi_rad=float(x[_PHI]),
        aileron=float(x[_AILERON]),
        rudder=float(x[_RUDDER]),
        scaled_residuals=tuple(float(v) for v in r),
        at_bounds=at_bounds,
    )
