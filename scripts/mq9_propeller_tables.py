"""The C_THRUST and C_POWER tables of aircraft/mq9/Engines/mq9_propeller.xml, by blade-element momentum theory.

The MQ-9's propeller has no published performance data, so its tables are computed here from a
plausible geometry with the classical blade-element momentum theory (Glauert's combined blade-element
and momentum equations with Prandtl's tip-loss factor, as in McCormick, *Aerodynamics, Aeronautics
and Flight Mechanics*, 2nd ed., 1995, ch. 6, and the method Aeromatic++ uses for its propellers,
JSBSim utils/aeromatic++/Systems/Thruster.cpp, after Rwigema, ICAS 2010 paper 434):

* 3 blades (photographs of the MQ-9A), diameter 8 ft (2.44 m, the Aeromatic++ sample input
  utils/aeromatic++/samples/MQ9-Reaper.param of the JSBSim repository);
* chord 7.5 % of the diameter from 0.2 R to 0.9 R, tapering to 4.5 % at the tip (activity factor
  about 110, typical of turboprop blades, Raymer, *Aircraft Design*, 6th ed., sec. 13.4);
* twist of a helix of pitch/diameter 2.0 (the MQ-9 cruises at J = V / (n D) of about 1.5), blade
  angle quoted at 0.75 R as JSBSim's tables expect;
* section polar of a cambered propeller section (Clark-Y class: zero-lift angle -3 deg, lift slope
  0.9 x 2 pi per rad, Cl_max 1.4; Cd = 0.011 + 0.012 (Cl - 0.4)^2; beyond the stall a blend into
  flat-plate flow, Cl = sin 2a, Cd = 2 sin^2 a).

``python scripts/mq9_propeller_tables.py`` prints the two tables in JSBSim's XML form (rows: advance
ratio J, columns: blade angle at 0.75 R, deg), the peak efficiency per blade angle, and the governor
schedule of aircraft/mq9/mq9.xml: the blade angle that absorbs a power coefficient Cp at advance ratio J,
the inverse of the C_POWER table (rows: J at the governed speed, columns: Cp), with the rpm error its
bilinear interpolation leaves.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence

import numpy as np

BLADES = 3
PD_DESIGN = 1.6  # pitch / diameter of the helical twist
ALPHA0 = math.radians(-3.0)
CL_SLOPE = 0.9 * 2.0 * math.pi
CL_MAX = 1.4
CD0_SECTION = 0.011
K_SECTION = 0.012
STATIONS = np.linspace(0.2, 0.99, 40)
J_VALUES = (0.0, 0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.4, 1.6, 1.8, 2.0, 2.2, 2.4, 2.6, 2.8, 3.0, 3.4)
BETA_VALUES = (10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0, 55.0, 60.0)
CP_VALUES = (0.0, 0.02, 0.05, 0.08, 0.11, 0.14, 0.17, 0.2, 0.23, 0.26, 0.3, 0.35, 0.4)


def chord_over_d(x: np.ndarray) -> np.ndarray:
    """Blade chord / diameter at the radial station x = r / R."""
    return np.where(x <= 0.9, 0.08, 0.08 - (x - 0.9) / 0.1 * 0.035)


def section(alpha: float) -> tuple[float, float]:
    """(Cl, Cd) of the blade section at angle of attack ``alpha`` (rad).

    Attached flow between the negative stall and the stall angle; beyond either, the section blends
    within 0.3 rad into flat-plate flow, Cl = sin 2a, Cd = 2 sin^2 a (Hoerner, Fluid-Dynamic Drag, 1965),
    so that the absorbed power keeps rising with the blade angle in stall.
    """
    a_stall = ALPHA0 + CL_MAX / CL_SLOPE
    a_neg = ALPHA0 - 0.8 * CL_MAX / CL_SLOPE
    cl_att = min(max(CL_SLOPE * (alpha - ALPHA0), -0.8 * CL_MAX), CL_MAX)
    cd_att = CD0_SECTION + K_SECTION * (cl_att - 0.4) ** 2
    cl_fp = math.sin(2.0 * alpha)
    cd_fp = 2.0 * math.sin(alpha) ** 2
    beyond = max(alpha - a_stall, a_neg - alpha, 0.0)
    w = min(beyond / 0.3, 1.0)
    cl = (1.0 - w) * cl_att + w * cl_fp
    cd = max((1.0 - w) * cd_att + w * cd_fp, cd_att)
    return cl, cd


def coefficients(j: float, beta75_deg: float) -> tuple[float, float]:
    """(Ct, Cp) at advance ratio ``j`` and blade angle ``beta75_deg`` at 0.75 R (JSBSim's definitions:
    T = Ct rho n^2 D^4, P = Cp rho n^3 D^5, n in rev/s)."""
    # non-dimensional: D = 1, n = 1 rev/s, rho = 1; r = x / 2, omega = 2 pi, V = J
    twist = np.arctan(PD_DESIGN / (math.pi * STATIONS)) - math.atan(PD_DESIGN / (math.pi * 0.75))
    betas = math.radians(beta75_deg) + twist
    omega = 2.0 * math.pi
    dt, dq = [], []
    for x, beta in zip(STATIONS, betas, strict=True):
        r = 0.5 * x
        c = chord_over_d(np.array(x)).item()
        # induced axial and tangential velocities from the momentum balance of the annulus
        # (dT = 4 pi r rho (V + wa) wa F dr, dQ = 4 pi r^2 rho (V + wa) wt F dr), iterated to agree
        # with the blade-element forces; this form holds at J = 0 (static thrust) too
        wa, wt = 0.1 * omega * r, 0.0
        for _ in range(400):
            va, vt = j + wa, omega * r - wt
            phi = math.atan2(va, vt)
            cl, cd = section(beta - phi)
            cx = cl * math.cos(phi) - cd * math.sin(phi)
            cy = cl * math.sin(phi) + cd * math.cos(phi)
            f_exp = BLADES * (1.0 - x) / (2.0 * x * max(math.sin(phi), 1e-3))
            tip = max(2.0 / math.pi * math.acos(min(1.0, math.exp(-f_exp))), 0.05)
            w2 = va * va + vt * vt
            t_blade = 0.5 * w2 * BLADES * c * cx
            q_blade = 0.5 * w2 * BLADES * c * cy * r
            wa_new = 0.5 * (-j + math.sqrt(max(j * j + t_blade / (math.pi * r * tip), 0.0)))
            wt_new = q_blade / (4.0 * math.pi * r * r * max(j + wa_new, 1e-3) * tip)
            wt_new = min(max(wt_new, -0.3 * omega * r), 0.3 * omega * r)
            if abs(wa_new - wa) < 1e-8 and abs(wt_new - wt) < 1e-8:
                break
            wa, wt = 0.8 * wa + 0.2 * wa_new, 0.8 * wt + 0.2 * wt_new
        w2 = va * va + vt * vt
        dt.append(0.5 * w2 * BLADES * c * cx)
        dq.append(0.5 * w2 * BLADES * c * cy * r)
    rs = 0.5 * STATIONS
    thrust = float(np.trapezoid(dt, rs))
    torque = float(np.trapezoid(dq, rs))
    return thrust, torque * omega


def tables() -> tuple[np.ndarray, np.ndarray]:
    ct = np.zeros((len(J_VALUES), len(BETA_VALUES)))
    cp = np.zeros_like(ct)
    for i, j in enumerate(J_VALUES):
        for k, beta in enumerate(BETA_VALUES):
            ct[i, k], cp[i, k] = coefficients(j, beta)
    return ct, cp


def _interp_row(values: np.ndarray, x: float, grid: Sequence[float]) -> np.ndarray:
    """Linear interpolation of the table rows ``values`` (one per ``grid`` point) at ``x``, clamped."""
    g = np.asarray(grid)
    x = min(max(x, g[0]), g[-1])
    i = min(int(np.searchsorted(g, x, side="right")) - 1, len(g) - 2)
    w = (x - g[i]) / (g[i + 1] - g[i])
    return (1.0 - w) * values[i] + w * values[i + 1]


def blade_angle_for(cp_row: np.ndarray, cp_target: float) -> float:
    """Blade angle (deg) on the rising branch of one C_POWER row that absorbs ``cp_target`` (clamped)."""
    betas = np.asarray(BETA_VALUES)
    top = int(np.argmax(cp_row))
    low = int(np.argmin(cp_row[: top + 1]))
    if cp_target <= cp_row[low]:
        return float(betas[low])
    for k in range(low, top):
        if cp_row[k] <= cp_target <= cp_row[k + 1]:
            w = (cp_target - cp_row[k]) / (cp_row[k + 1] - cp_row[k])
            return float(betas[k] + w * (betas[k + 1] - betas[k]))
    return float(betas[top])


def governor_schedule(cp: np.ndarray) -> np.ndarray:
    """Blade angle (deg) by J (rows, J_VALUES) and required Cp (columns, CP_VALUES)."""
    return np.array([[blade_angle_for(cp[i], c) for c in CP_VALUES] for i in range(len(J_VALUES))])


def schedule_rpm_error(cp: np.ndarray, sched: np.ndarray) -> float:
    """Largest relative error of the absorbed power, |Cp(J, beta(J, Cp)) / Cp - 1|, over a fine grid of
    the flight range (J 0.7-1.7: 57-138 m/s at 2,000 rpm; Cp 0.02-0.30: idle to full power up to
    15 km), both tables interpolated bilinearly as JSBSim does; the rpm error is about a third of it
    (P ~ n^3 at constant J)."""
    worst = 0.0
    for j in np.linspace(0.7, 1.7, 21):
        sched_row = _interp_row(sched, j, J_VALUES)
        cp_row = _interp_row(cp, j, J_VALUES)
        for c in np.linspace(0.02, 0.30, 15):
            beta = float(np.interp(c, CP_VALUES, sched_row))
            absorbed = float(np.interp(beta, BETA_VALUES, cp_row))
            worst = max(worst, abs(absorbed / c - 1.0))
    return worst


def _xml(name: str, values: np.ndarray) -> str:
    lines = [f'  <table name="{name}" type="internal">']
    lines.append("    <!-- rows: advance ratio J; columns: blade angle at 0.75 R, deg -->")
    lines.append("    <tableData>")
    lines.append("           " + "".join(f"{b:9.0f}" for b in BETA_VALUES))
    for j, row in zip(J_VALUES, values, strict=True):
        lines.append(f"      {j:4.1f} " + "".join(f"{v:9.4f}" for v in row))
    lines.append("    </tableData>")
    lines.append("  </table>")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    argparse.ArgumentParser(description=__doc__.splitlines()[0]).parse_args(argv)
    ct, cp = tables()
    print(_xml("C_THRUST", ct))
    print(_xml("C_POWER", cp))
    print("<!-- peak efficiency J Ct / Cp per blade angle:")
    jv = np.array(J_VALUES)
    for k, beta in enumerate(BETA_VALUES):
        eta = np.where(cp[:, k] > 1e-4, jv * ct[:, k] / np.maximum(cp[:, k], 1e-9), 0.0)
        eta = np.where(ct[:, k] > 0.0, eta, 0.0)
        i = int(np.argmax(eta))
        print(f"     beta {beta:4.0f} deg: eta {eta[i]:.3f} at J {jv[i]:.1f}")
    print("-->")
    sched = governor_schedule(cp)
    print("<!-- governor schedule: blade angle, deg; rows J, columns Cp -->")
    print("           " + "".join(f"{c:7.2f}" for c in CP_VALUES))
    for j, row in zip(J_VALUES, sched, strict=True):
        print(f"      {j:4.1f} " + "".join(f"{v:7.2f}" for v in row))
    error = 100.0 * schedule_rpm_error(cp, sched)
    print(f"<!-- largest absorbed-power error of the schedule in flight: {error:.1f} % -->")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
