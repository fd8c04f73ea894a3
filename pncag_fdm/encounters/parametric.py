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

from ..core.frames import psi_to_heading_deg
from ..core.keys import REQUIRED, Key, parse_table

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
#: seconds flown after the closest approach
AFTER_CPA_S = 60.0

#: the ``[encounters]`` keys of the parametric source (the table in the module docstring), each a range to draw
#: from uniformly (or one number) except the ownship's altitude
PARAMETRIC_KEYS = (
    Key(
        "encounters",
        "hmd_m",
        "range",
        REQUIRED,
        "signed horizontal miss distance at t_cpa_s (+: intruder to the right of v_own - v_intruder)",
        unit="m",
    ),
    Key(
        "encounters",
        "vmd_m",
        "range",
        REQUIRED,
        "signed vertical miss distance at t_cpa_s (+: intruder above)",
        unit="m",
    ),
    Key(
        "encounters",
        "t_cpa_s",
        "range",
        REQUIRED,
        "time of the straight flights' horizontal closest approach",
        "positive",
        unit="s",
    ),
    Key(
        "encounters", "own_speed_mps", "range", REQUIRED, "ownship speed (level, heading north)", "positive", unit="m/s"
    ),
    Key("encounters", "intruder_speed_mps", "range", REQUIRED, "intruder horizontal speed", "nonnegative", unit="m/s"),
    Key(
        "encounters",
        "relative_heading_deg",
        "range",
        REQUIRED,
        "intruder heading minus ownship heading, clockwise (180: head-on)",
        unit="deg",
    ),
    Key("encounters", "intruder_vertical_rate_mps", "range", REQUIRED, "intruder vertical rate (constant)", unit="m/s"),
    Key("encounters", "own_altitude_m", "float", REQUIRED, "ownship altitude", unit="m"),
)


def check_parametric(spec: Mapping, *, where: str, prefix: str = "encounters") -> dict[str, tuple[float, float]]:
    """``spec`` checked against :data:`PARAMETRIC_KEYS`: each parameter a number or a ``[low, high]`` pair.

    Returns ``name -> (low, high)`` (equal for a fixed value) and ``own_altitude_m -> (a, a)``.
    """
    out = parse_table(where, prefix, spec, PARAMETRIC_KEYS)
    out["own_altitude_m"] = (out["own_altitude_m"], out["own_altitude_m"])
    return {k: out[k] for k in (*PARAMETERS, "own_altitude_m")}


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
