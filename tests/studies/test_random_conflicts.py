"""Random in-cone conflicts (pncag_fdm.studies.conflicts): the draw, and the law judged on many of them.

The sweeps are the guard of the law's terminal phases: with the old aim-distance floor the 3D law entered
the cylinder in more than half of such vertical conflicts (min normalized separation 0.91-0.96), which
the paper's four 3D cases never showed.
"""

import math

import numpy as np
import pytest

from pncag_fdm.guidance.pncag3d import in_conflict_3d
from pncag_fdm.scenarios.loader import load_scenario
from pncag_fdm.studies.conflicts import (
    DZ_FRACTION,
    HMD_FRACTION,
    RANGE_M,
    conflict_scenario,
    draw_conflict,
    fly_conflict,
    resolved_vertically,
    to_toml,
)

#: the separation every flown conflict must keep: PN grazes the cylinder by design (1.0); 1 % is the
#: sampling allowance of the 3D paper-case test (3 m of R_h)
MIN_SEPARATION = 0.99


@pytest.mark.parametrize("law", ["2d", "3d"])
def test_a_drawn_conflict_is_reproducible_and_in_the_cone(law):
    a, da = draw_conflict(law, 7, 3)
    b, db = draw_conflict(law, 7, 3)
    assert a == b and da == db
    assert draw_conflict(law, 7, 4)[1] != da and draw_conflict(law, 8, 3)[1] != da
    sc = conflict_scenario(a)
    own, intr = sc.ownship.initial_state(), sc.intruders[0].state_at(0.0)
    # the straight flights: horizontal closest approach |hmd| at t_cpa, start range in its bounds
    r = np.subtract(intr.position_m, own.position_m)[:2]
    u = np.subtract(own.velocity_mps, intr.velocity_mps)[:2]
    t_cpa = float(r @ u / (u @ u))
    assert t_cpa == pytest.approx(da.t_cpa_s, rel=1e-12)
    assert float(np.linalg.norm(r - u * t_cpa)) == pytest.approx(abs(da.hmd_m), abs=1e-6)
    assert RANGE_M[0] <= float(np.linalg.norm(r)) <= RANGE_M[1]
    assert abs(da.hmd_m) <= HMD_FRACTION * sc.guidance.safety_radius_m
    assert abs(da.dz_m) <= DZ_FRACTION * sc.guidance.safety_half_height_m
    if law == "3d":
        from pncag_fdm.guidance.pncag3d import PNCAG3DParams

        p = sc.guidance
        assert in_conflict_3d(own, intr, PNCAG3DParams(3.0, p.safety_radius_m, p.safety_half_height_m))
    else:
        assert da.dz_m == 0.0


def test_a_drawn_conflict_written_as_toml_loads_as_the_same_scenario(tmp_path):
    mapping, _ = draw_conflict("3d", 0, 11)
    path = tmp_path / "c.toml"
    path.write_text(to_toml(mapping))
    a, b = load_scenario(path), conflict_scenario(mapping)
    assert a.ownship == b.ownship and a.intruders == b.intruders and a.guidance == b.guidance
    assert a.duration_s == b.duration_s and a.rate_hz == b.rate_hz


def _sweep(law: str, count: int) -> list[dict]:
    return [fly_conflict(law, 0, i) for i in range(count)]


def _compiled_sweep_3d(count: int) -> list[dict]:
    """The 3D sweep's figures, each conflict flown by the compiled point-mass path (the scalar path's floats:
    tests/studies/test_compiled_baseline.py; checked on these conflicts below)."""
    from pncag_fdm.studies import compiled

    rows = []
    for i in range(count):
        row = compiled.fly(conflict_scenario(draw_conflict("3d", 0, i)[0]), "pncag", sensor="truth")
        rows.append({
            "min_normalized_separation": row["min_normalized_separation"], "nmac": row["nmac"],
            "resolved_vertically": resolved_vertically(row),
        })  # fmt: skip
    return rows


@pytest.mark.slow
def test_3d_law_keeps_the_cylinder_clear_on_random_vertical_and_horizontal_conflicts():
    """300 random 3D conflicts (seed 0) on the point mass with truth: none below 0.99, both planes flown.

    Flown by the compiled path, whose figures are the scalar path's: the first 20 flown both ways agree to the
    bit."""
    rows = _compiled_sweep_3d(300)
    keys = ("min_normalized_separation", "nmac", "resolved_vertically")
    for i, scalar in enumerate(_sweep("3d", 20)):
        assert all(scalar[k] == rows[i][k] for k in keys), (i, scalar, rows[i])
    sep = np.array([r["min_normalized_separation"] for r in rows])
    vertical = np.array([r["resolved_vertically"] for r in rows])
    worst = int(np.argmin(sep))
    assert sep.min() >= MIN_SEPARATION, f"conflict {worst}: {sep[worst]:.4f}"
    assert 0.3 < vertical.mean() < 0.95  # both planes are exercised
    assert not any(r["nmac"] for r in rows)


@pytest.mark.slow
def test_2d_law_keeps_the_circle_clear_on_random_conflicts():
    rows = _sweep("2d", 150)
    sep = np.array([r["min_normalized_separation"] for r in rows])
    assert sep.min() >= MIN_SEPARATION, f"conflict {int(np.argmin(sep))}: {sep.min():.4f}"
    assert math.isfinite(max(r["max_command_jump_mps2"] for r in rows))
