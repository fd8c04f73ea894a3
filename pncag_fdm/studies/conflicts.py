"""Random in-cone conflicts: the law judged on many encounters, not only on the paper's.

:func:`random_conflict` draws one conflict from a fixed, documented distribution and
returns it as a scenario mapping (the form of a scenario file, before validation), so a
drawn conflict can be written to TOML, loaded, flown on any model and flown again alone.
:func:`fly_conflict` flies one and returns its figures; ``scripts/random_conflicts.py``
flies thousands on all cores and prints their distribution.

The distribution (every draw uniform and independent; ``R_p``, ``R_h`` the safety
radius and half height):

* ownship at ``(0, 0, own_altitude_m)``, level, heading in [0, 360) deg, speed in
  ``own_speed_mps`` (default 100-200 m/s); its goal straight ahead along the start heading,
  far beyond the encounter;
* intruder level, heading in [0, 360) deg, speed ``ratio x`` the ownship's, ratio in
  ``speed_ratio`` (default 0.2-0.9), so it comes from any direction, overtaken included;
* placed so that the straight flights' horizontal closest approach is ``hmd`` with
  ``|hmd| <= hmd_fraction R_p`` (default 0.6) and the start range is in ``range_m``
  (default 8-15 km);
* 3D: the intruder's height ``own_altitude_m + dz`` with ``|dz| <= dz_fraction R_h``
  (default 0.5); the operating band of the vertical weights (63)-(64) reaches
  ``band_m`` (default 500-3000 m) above and, independently, below the ownship, so the
  weights range from 1.01 to 3.8 and the law chooses either plane.

Every drawn conflict is in the cone at the start (the straight relative motion enters
the safety region), which the function checks. Randomness comes only from the
``numpy.random.Generator`` passed in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core.frames import psi_to_heading_deg

#: the defaults of :func:`random_conflict`, one place for the docs, the script and the tests
OWN_SPEED_MPS = (100.0, 200.0)
SPEED_RATIO = (0.2, 0.9)
RANGE_M = (8000.0, 15000.0)
HMD_FRACTION = 0.6
DZ_FRACTION = 0.5
BAND_M = (500.0, 3000.0)
SAFETY_RADIUS_M = 1000.0
SAFETY_HALF_HEIGHT_M = 304.8
OWN_ALTITUDE_M = 5000.0
#: flight time after the straight flights' closest approach, s
AFTER_CPA_S = 60.0


@dataclass(frozen=True)
class ConflictDraw:
    """The drawn parameters of one conflict (SI, degrees for headings as in scenario files)."""

    own_speed_mps: float
    own_heading_deg: float
    intruder_speed_mps: float
    intruder_heading_deg: float
    hmd_m: float
    dz_m: float
    range_m: float
    t_cpa_s: float
    band_above_m: float
    band_below_m: float


def _uniform(rng: np.random.Generator, bounds: tuple[float, float]) -> float:
    lo, hi = bounds
    return float(rng.uniform(lo, hi))


def random_conflict(
    rng: np.random.Generator,
    law: str = "3d",
    *,
    index: int = 0,
    rate_hz: float = 50.0,
    dt_s: float = 0.01,
    own_speed_mps: tuple[float, float] = OWN_SPEED_MPS,
    speed_ratio: tuple[float, float] = SPEED_RATIO,
    range_m: tuple[float, float] = RANGE_M,
    hmd_fraction: float = HMD_FRACTION,
    dz_fraction: float = DZ_FRACTION,
    band_m: tuple[float, float] = BAND_M,
    safety_radius_m: float = SAFETY_RADIUS_M,
    safety_half_height_m: float = SAFETY_HALF_HEIGHT_M,
    own_altitude_m: float = OWN_ALTITUDE_M,
) -> tuple[dict, ConflictDraw]:
    """One random in-cone conflict as a scenario mapping, and its drawn parameters.

    See the module docstring for the distribution. ``law`` is ``"2d"`` or ``"3d"``; the 2D
    law flies both aircraft at one height. ``index`` only names the scenario.
    """
    if law not in ("2d", "3d"):
        raise ValueError(f"law must be '2d' or '3d', got {law!r}")
    v_own = _uniform(rng, own_speed_mps)
    psi_own = float(rng.uniform(-math.pi, math.pi))
    v_int = v_own * _uniform(rng, speed_ratio)
    psi_int = float(rng.uniform(-math.pi, math.pi))
    hmd = float(rng.uniform(-hmd_fraction, hmd_fraction)) * safety_radius_m
    dist = _uniform(rng, range_m)
    dz = float(rng.uniform(-dz_fraction, dz_fraction)) * safety_half_height_m if law == "3d" else 0.0
    above, below = _uniform(rng, band_m), _uniform(rng, band_m)
    vo = np.array([v_own * math.cos(psi_own), v_own * math.sin(psi_own)])
    vi = np.array([v_int * math.cos(psi_int), v_int * math.sin(psi_int)])
    u = vo - vi
    speed_rel = float(np.hypot(*u))
    e = u / speed_rel
    n = np.array([-e[1], e[0]])
    # the ownship relative to the intruder at the start: hmd across the relative path, behind its CPA
    along = math.sqrt(dist * dist - hmd * hmd)
    d0 = -along * e + hmd * n
    p_int = -d0
    t_cpa = along / speed_rel
    duration = t_cpa + AFTER_CPA_S
    goal_dist = v_own * (duration + 120.0)
    goal = (goal_dist * math.cos(psi_own), goal_dist * math.sin(psi_own), own_altitude_m)
    guidance = {
        "law": law,
        "navigation_constant": 3.0,
        "safety_radius_m": safety_radius_m,
        "rate_hz": rate_hz,
    }
    if law == "3d":
        guidance.update(
            safety_half_height_m=safety_half_height_m,
            altitude_min_m=own_altitude_m - below,
            altitude_max_m=own_altitude_m + above,
        )
    mapping = {
        "name": f"random-{law}-{index}",
        "source": "pncag_fdm.studies.conflicts.random_conflict (drawn; see its docstring)",
        "origin_lat_deg": 36.0,
        "origin_lon_deg": 127.0,
        "guidance": guidance,
        "ownship": {
            "position_m": [0.0, 0.0, own_altitude_m],
            "speed_mps": v_own,
            "heading_deg": psi_to_heading_deg(psi_own),
            "goal_m": list(goal),
        },
        "intruder": [
            {
                "name": "intruder",
                "position_m": [float(p_int[0]), float(p_int[1]), own_altitude_m + dz],
                "speed_mps": v_int,
                "heading_deg": psi_to_heading_deg(psi_int),
            }
        ],
        "simulation": {"duration_s": duration, "dt_s": dt_s},
    }
    draw = ConflictDraw(
        own_speed_mps=v_own,
        own_heading_deg=psi_to_heading_deg(psi_own),
        intruder_speed_mps=v_int,
        intruder_heading_deg=psi_to_heading_deg(psi_int),
        hmd_m=hmd,
        dz_m=dz,
        range_m=dist,
        t_cpa_s=t_cpa,
        band_above_m=above,
        band_below_m=below,
    )
    return mapping, draw


def conflict_scenario(mapping: dict):
    """The validated :class:`~pncag_fdm.scenarios.loader.Scenario` of a drawn mapping."""
    from ..scenarios.loader import from_mapping

    return from_mapping(mapping, where=f"<{mapping['name']}>")


def max_command_jump(result) -> float:
    """Largest change of the ENU command between two consecutive samples, m/s^2."""
    c = result.columns
    a = np.column_stack([c["a_cmd_x_mps2"], c["a_cmd_y_mps2"], c["a_cmd_z_mps2"]])
    if len(a) < 2:
        return 0.0
    return float(np.max(np.linalg.norm(np.diff(a, axis=0), axis=1)))


def resolved_vertically(figures) -> bool:
    """Whether a flown conflict was resolved in the vertical plane: more time avoiding vertically than
    horizontally (``figures``: a summary or a campaign row, with ``time_avoiding_vertically_s`` and
    ``time_avoiding_horizontally_s``)."""
    return figures["time_avoiding_vertically_s"] > figures["time_avoiding_horizontally_s"]


def conflict_figures(result) -> dict:
    """The figures a sweep reports for one flown conflict."""
    from ..evaluation.metrics import summarize

    s = summarize(result)
    return {
        "min_normalized_separation": s["min_normalized_separation"],
        "min_range_m": s["min_range_m"],
        "nmac": s["nmac"],
        "time_avoiding_vertically_s": s["time_avoiding_vertically_s"],
        "time_avoiding_horizontally_s": s["time_avoiding_horizontally_s"],
        "resolved_vertically": resolved_vertically(s),
        "max_accel_cmd_avoidance_mps2": s["max_accel_cmd_avoidance_mps2"],
        "max_command_jump_mps2": max_command_jump(result),
        "mode_switches": s["mode_switches"],
        "end_reason": s["end_reason"],
    }


def conflict_seed(seed: int, index: int) -> np.random.SeedSequence:
    """The seed sequence of conflict ``index`` of a sweep with ``seed``: its spawn key is ``(index,)``.

    A conflict depends on ``(seed, index)`` alone, so any one of a sweep can be drawn and flown again.
    """
    return np.random.SeedSequence(seed, spawn_key=(index,))


def draw_conflict(law: str, seed: int, index: int, **options) -> tuple[dict, ConflictDraw]:
    """Conflict ``index`` of the sweep with ``seed`` (:func:`random_conflict` with its own generator)."""
    return random_conflict(np.random.default_rng(conflict_seed(seed, index)), law, index=index, **options)


def fly_conflict(
    law: str, seed: int, index: int, model: str = "point-mass", aircraft=None, avoidance: str = "pncag", **options
) -> dict:
    """Draw and fly one conflict with perfect information; its figures (:func:`conflict_figures`) and draw.

    ``law`` is the conflict's kind (``2d``, ``3d``: the PNCAG variant, and MVP's circle or cylinder),
    ``avoidance`` the law flown (``pncag`` or ``mvp``).
    """
    from dataclasses import asdict

    from ..sim.loop import run

    mapping, draw = draw_conflict(law, seed, index, **options)
    result = run(conflict_scenario(mapping), model=model, aircraft=aircraft, avoidance=avoidance)
    return {"index": index, **conflict_figures(result), **{f"drawn_{k}": v for k, v in asdict(draw).items()}}


def to_toml(mapping: dict) -> str:
    """A scenario mapping of :func:`random_conflict` as TOML text (:func:`pncag_fdm.core.toml.dumps`)."""
    from ..core.toml import dumps

    return dumps(mapping)


class ConflictChunks:
    """Random conflicts as the workers of :mod:`pncag_fdm.studies.pool` fly them: ``jobs[a:b]`` per chunk.

    ``jobs`` is a list of ``(law, seed, index)``; each flight is :func:`fly_conflict` with ``model``,
    ``avoidance`` and, on JSBSim, the worker's one aircraft of ``airframe``, warmed up on the first job's
    conflict (:func:`pncag_fdm.studies.pool.warm_jsbsim`), so that a conflict's figures do not depend on
    which worker flew it. A flight that raises is ``{"index": i, "error": ...}``, counted, not hidden.
    """

    def __init__(self, jobs, *, model: str = "point-mass", airframe: str = "f16", avoidance: str = "pncag"):
        self.jobs, self.model, self.airframe, self.avoidance = list(jobs), model, airframe, avoidance

    def setup(self):
        if self.model != "jsbsim":
            return None
        from .pool import warm_jsbsim

        law, seed, index = self.jobs[0]
        return warm_jsbsim(conflict_scenario(draw_conflict(law, seed, index)[0]), self.airframe)

    def fly(self, aircraft, start: int, stop: int) -> list[tuple[str, dict]]:
        out = []
        for law, seed, index in self.jobs[start:stop]:
            try:
                row = fly_conflict(law, seed, index, model=self.model, aircraft=aircraft, avoidance=self.avoidance)
            except Exception as exc:  # noqa: BLE001 - a failed flight is reported, not hidden: the summary counts it
                row = {"index": index, "error": f"{type(exc).__name__}: {exc}"}
            out.append((law, row))
        return out
