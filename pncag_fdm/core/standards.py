"""Separation standards: near mid-air collision and the well-clear definitions (REFERENCE.md section 3).

Declared here, below every layer that uses them: the metrics test a flight against them
(:mod:`pncag_fdm.evaluation.metrics`) and a law may protect one of them (the PNCAG law's well-clear
region, :class:`pncag_fdm.guidance.law.PNCAGParams`).
"""

from __future__ import annotations

from dataclasses import dataclass

from .units import FT

__all__ = ["DO365", "F3442", "NMAC_HORIZONTAL_M", "NMAC_VERTICAL_M", "WELL_CLEAR", "WellClear"]

#: near mid-air collision: horizontal separation under 500 ft and vertical under 100 ft at the same time
NMAC_HORIZONTAL_M = 500.0 * FT
NMAC_VERTICAL_M = 100.0 * FT


@dataclass(frozen=True)
class WellClear:
    """A well-clear definition (REFERENCE.md section 3; NASA/TM-2014-218280, DAIDALUS).

    Loss of well clear iff ``|dz| <= ZTHR`` and (``|s| <= DMOD`` or (``s . v < 0`` and
    ``0 <= tau_mod <= TAUMOD`` and ``HMD <= HMD*``)), with ``s``, ``v`` the horizontal relative position
    and velocity, ``tau_mod = (DMOD^2 - |s|^2) / (s . v)`` and ``HMD`` the horizontal miss distance of
    the straight relative motion; TCOA 0. Comparisons inclusive. Without a time term (``taumod_s``
    ``None``) it is a cylinder.
    """

    name: str
    dmod_m: float
    zthr_m: float
    hmd_star_m: float | None = None
    taumod_s: float | None = None


#: RTCA DO-365 (Phase I) well clear: DMOD = HMD* = 4000 ft, ZTHR 450 ft, modified tau 35 s, TCOA 0. The
#: standard's 4000 ft, not DAIDALUS's 0.66 nmi (4010.2 ft)
DO365 = WellClear("do365", 4000.0 * FT, 450.0 * FT, 4000.0 * FT, 35.0)
#: ASTM F3442 (small UAS) well clear: a cylinder of 2000 ft and 250 ft
F3442 = WellClear("f3442", 2000.0 * FT, 250.0 * FT)
WELL_CLEAR = (DO365, F3442)
