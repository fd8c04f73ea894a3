"""Parametric encounters for controlled studies: straight flights with a chosen geometry at closest approach.

Each parameter is drawn uniformly from a ``[low, high]`` pair, or fixed by a single number:

=============================== ======= ==========================================================
key                             unit    meaning
=============================== ======= ==========================================================
``hmd_m``                       m       signed horizontal miss distance of the straight flights at
                                        ``t_cpa_s``: positive puts the intruder to the right of the
                                        relative velocity ``v_own - v_intruder``
``vmd_m``                       m       signed vertical miss distance at ``t_cpa_s`` (intruder above: +)
``t_cpa_s``                     s       time of the straight flights' horizontal closest approach
``own_speed_mps``               m/s     ownship speed (level, heading north)
``intruder_speed_mps``          m/s     intruder horizontal speed
``relative_heading_deg``        deg     intruder heading minus ownship heading, clockwise (180: head-on)
``intruder_vertical_rate_mps``  m/s     intruder vertical rate (constant)
``own_altitude_m``              m       ownship altitude (a single number)
=============================== ======= ==========================================================

HMD and VMD are exact for the unequipped straight flights: the intruder's position at ``t_cpa_s`` is
the ownship's plus ``hmd_m`` across the horizontal relative velocity and ``vmd_m`` up, and the
relative velocity is constant, so the horizontal closest approach falls at ``t_cpa_s``. The draws
come from the generator passed in, in the order of the table.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from ..core.errors import ScenarioError
from ..core.frames import psi_to_heading_deg
from ..core.keys import unknown_key

#: the parametric keys, in the order they are drawn
PARAMETERS = (
    "hmd_m",
    "vmd_m",
    "t_cpa_s",
    "own_speed_mps",
    "intruder_speed_mps",
    "relative_heading_deg",
    "intruder_vertical_rate_mps",
)
#: parameters that must be positive
_POSITIVE = ("t_cpa_s", "own_speed_mps")
#: seconds flown after the closest approach
AFTER_CPA_S = 60.0


def check_parametric(spec: Mapping, *, where: str, prefix: str = "encounters") -> dict[str, tuple[float, float]]:
    """``spec`` checked: each parameter a number or a ``[low, high]`` pair; ``own_altitude_m`` a number.

    Returns ``name -> (low, high)`` (equal for a fixed value) and ``own_altitude_m -> (a, a)``.
    """
    out: dict[str, tuple[float, float]] = {}
    for key in (*PARAMETERS, "own_altitude_m"):
        if key not in spec:
            raise ScenarioError(f"{where}: missing key '{prefix}.{key}'")
        raw = spec[key]
        pair = raw if isinstance(raw, list | tuple) else [raw, raw]
        if key == "own_altitude_m" and isinstance(raw, list | tuple):
            raise ScenarioError(f"{where}: key '{prefix}.{key}': expected a number, got {raw!r}")
        ok = len(pair) == 2 and all(
            isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v) and abs(v) <= 1e9 for v in pair
        )
        if not ok or pair[0] > pair[1]:
            raise ScenarioError(f"{where}: key '{prefix}.{key}': expected a number or a pair [low, high], got {raw!r}")
        if key in _POSITIVE and not pair[0] > 0.0:
            raise ScenarioError(f"{where}: key '{prefix}.{key}': expected positive values, got {raw!r}")
        if key == "intruder_speed_mps" and pair[0] < 0.0:
            raise ScenarioError(f"{where}: key '{prefix}.{key}': expected values >= 0, got {raw!r}")
        out[key] = (float(pair[0]), float(pair[1]))
    unknown = sorted(set(spec) - set(out))
    if unknown:
        raise unknown_key(where, f"{prefix}.{unknown[0]}", out)
    return out


def parametric_encounter(
    rng: np.random.Generator, ranges: Mapping[str, tuple[float, float]], template: Mapping, *, name: str
) -> tuple[dict, dict[str, float]]:
    """One encounter as a scenario mapping (``template``'s tables, the ownship and one intruder), and its draws.

    ``ranges`` as :func:`check_parametric` returns them; ``template`` a scenario mapping without
    ``[ownship]`` positions and intruders (its ``[guidance]``, ``[simulation]``, ``[sensors]`` ...).
    The draws are returned under their keys' names prefixed ``drawn_``.
    """
    d = {k: float(rng.uniform(*ranges[k])) if ranges[k][0] < ranges[k][1] else ranges[k][0] for k in PARAMETERS}
    alt = ranges["own_altitude_m"][0]
    v_own = np.array([0.0, d["own_speed_mps"], 0.0])
    chi = math.radians(d["relative_heading_deg"])  # clockwise from north
    v_int = np.array(
        [
            d["intruder_speed_mps"] * math.sin(chi),
            d["intruder_speed_mps"] * math.cos(chi),
            d["intruder_vertical_rate_mps"],
        ]
    )
    t = d["t_cpa_s"]
    rel = v_own[:2] - v_int[:2]
    speed = float(np.hypot(*rel))
    # across the relative velocity, to its right (clockwise): (u_y, -u_x) / |u|
    right = np.array([rel[1], -rel[0]]) / speed if speed > 0.0 else np.array([1.0, 0.0])
    own_cpa = np.array([0.0, d["own_speed_mps"] * t, alt])
    int_cpa = own_cpa + np.array([d["hmd_m"] * right[0], d["hmd_m"] * right[1], d["vmd_m"]])
    start = int_cpa - v_int * t
    duration = t + AFTER_CPA_S
    goal_north = d["own_speed_mps"] * (duration + 120.0)
    mapping = {k: (dict(v) if isinstance(v, Mapping) else v) for k, v in template.items()}
    mapping["name"] = name
    mapping.setdefault("source", "pncag_fdm.encounters.parametric (drawn)")
    own = dict(mapping.get("ownship", {}))
    own.update(position_m=[0.0, 0.0, alt], speed_mps=d["own_speed_mps"], heading_deg=0.0, goal_m=[0.0, goal_north, alt])
    mapping["ownship"] = own
    vh = float(np.hypot(v_int[0], v_int[1]))
    mapping["intruder"] = [
        {
            "name": "intruder",
            "position_m": [float(c) for c in start],
            "speed_mps": float(np.linalg.norm(v_int)),
            "heading_deg": psi_to_heading_deg(math.atan2(v_int[1], v_int[0])) if vh > 0.0 else 0.0,
            "flight_path_deg": math.degrees(math.atan2(v_int[2], vh)) if np.linalg.norm(v_int) > 0.0 else 0.0,
        }
    ]
    sim = dict(mapping.get("simulation", {}))
    sim["duration_s"] = duration
    mapping["simulation"] = sim
    return mapping, {f"drawn_{k}": v for k, v in d.items()}
