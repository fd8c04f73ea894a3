"""The guidance-law seam: laws by name, the unequipped baseline, a law of one's own through simulate."""

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from pncag_fdm.cli import main
from pncag_fdm.core.errors import ScenarioError
from pncag_fdm.dynamics.point_mass import PointMass
from pncag_fdm.evaluation.metrics import summarize
from pncag_fdm.guidance.registry import AVOIDANCE_LAWS, build_law
from pncag_fdm.guidance.types import GuidanceCommand, Mode
from pncag_fdm.scenarios.loader import from_mapping, load_scenario
from pncag_fdm.sim.loop import run, simulate


@pytest.mark.parametrize("model", ["point-mass", "point-mass-continuous", "jsbsim"])
def test_unequipped_flies_straight_into_the_paper_conflict(model):
    """2D Case I without avoidance: the reconstructed intruder meets the ownship at (0, 10 km) at t = 100 s
    (REFERENCE.md section 2), an NMAC, and the law never leaves navigation."""
    s = summarize(run(load_scenario("paper-2d-case1"), model=model, avoidance="none"))
    assert s["avoidance"] == "none" and s["nmac"]
    assert s["time_in_avoidance_s"] == 0.0 and s["mode_switches"] == 0
    assert s["t_cpa_s"] == pytest.approx(100.0, abs=0.5)
    # on the point mass exactly straight: the collision point itself; JSBSim's trim drifts a few metres
    assert s["min_range_m"] < (1e-6 if model.startswith("point") else 30.0)
    equipped = summarize(run(load_scenario("paper-2d-case1"), model="point-mass"))
    assert equipped["avoidance"] == "pncag" and not equipped["nmac"]


def test_the_scenario_key_chooses_the_law_and_the_cli_overrides_it(tmp_path, capsys):
    sc = load_scenario("paper-2d-case1")
    assert sc.avoidance == "pncag" and build_law(sc).name == "pncag"
    assert build_law(sc, "none").name == "none"
    assert build_law(sc, "mvp").name == "mvp"
    with pytest.raises(ValueError, match="avoidance must be one of pncag, mvp, none"):
        build_law(sc, "tcas")
    text = Path(sc.path).read_text().replace('law = "2d"', 'law = "2d"\navoidance = "tcas"', 1)
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    with pytest.raises(ScenarioError, match=r"bad.toml: key 'guidance.avoidance'.*pncag.*mvp.*none"):
        load_scenario(bad)
    ok = tmp_path / "none.toml"
    ok.write_text(text.replace('avoidance = "tcas"', 'avoidance = "none"'))
    assert main(["run", str(ok), "--model", "point-mass", "--json"]) == 0
    assert '"avoidance": "none"' in capsys.readouterr().out
    assert main(["run", str(ok), "--model", "point-mass", "--avoidance", "pncag", "--json"]) == 0
    assert '"nmac": false' in capsys.readouterr().out
    assert AVOIDANCE_LAWS == ("pncag", "mvp", "none")
    with pytest.raises(SystemExit) as exc:
        main(["run", str(ok), "--model", "point-mass", "--avoidance", "tcas"])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and len(err.strip().splitlines()) == 1 and "invalid choice: 'tcas'" in err


@dataclass(frozen=True)
class SpeedUp:
    """A law of one's own: a constant along-track acceleration, nothing else."""

    a_mps2: float
    name = "speed-up"

    def initial_memory(self):
        return 0

    def step(self, own, intruders, memory, t_s=None):
        return GuidanceCommand(Mode.NAVIGATION, None, 0.0, 0.0, own.velocity_mps, a_along_mps2=self.a_mps2), memory + 1


def test_a_law_that_changes_speed_flies_through_the_along_track_channel():
    """simulate takes any GuidanceLaw; the point mass flies a_along: v(t) = v0 + a t (RK4 is exact here)."""
    sc = from_mapping(
        {
            "name": "speed-up",
            "source": "test",
            "origin_lat_deg": 0.0,
            "origin_lon_deg": 0.0,
            "guidance": {"law": "2d", "safety_radius_m": 1000.0},
            "ownship": {"position_m": [0, 0, 1000], "speed_mps": 100.0, "heading_deg": 30.0, "goal_m": [0, 1e6, 1000]},
            "simulation": {"duration_s": 10.0},
        },
        where="<test>",
    )
    result = simulate(sc, PointMass(sc.dt_s), law=SpeedUp(2.0), model_name="point-mass")
    c = result.columns
    speed = np.hypot(c["own_vx_mps"], c["own_vy_mps"])
    assert speed == pytest.approx(100.0 + 2.0 * c["t_s"], abs=1e-9)
    heading = np.arctan2(c["own_vy_mps"], c["own_vx_mps"])
    assert np.ptp(heading) < 1e-12  # along the velocity: no turn
    x_expected = (100.0 * 10.0 + 0.5 * 2.0 * 100.0) * math.sin(math.radians(30.0))
    assert c["own_x_m"][-1] == pytest.approx(x_expected, rel=1e-9)
    assert result.info["avoidance"] == "speed-up"
    assert np.allclose(c["a_cmd_x_mps2"][1:], 2.0 * math.sin(math.radians(30.0)))  # the ENU command recorded


def test_summary_row_is_flat_and_holds_the_summary():
    from pncag_fdm.evaluation.metrics import summary_row

    result = run(load_scenario("two-intruders-2d"), model="point-mass", sensor="radar", seed=1)
    s, row = summarize(result), summary_row(result)
    assert all(v is None or isinstance(v, str | int | float | bool) for v in row.values())
    assert row["min_normalized_separation"] == s["min_normalized_separation"]
    assert (row["goal_m_x"], row["goal_m_y"], row["goal_m_z"]) == tuple(s["goal_m"])
    assert row["n_intruders"] == 2
    assert row["int1_t_cpa_s"] == s["intruders"][1]["t_cpa_s"]
    assert row["int0_tracks"] == ";".join(str(k) for k in s["intruders"][0]["tracks"])
    assert row["avoidance"] == "pncag" and row["seed"] == 1 and row["spawn_key"] == ""


def test_the_result_is_frozen():
    import dataclasses

    result = run(load_scenario("paper-2d-case1"), model="point-mass")
    with pytest.raises(dataclasses.FrozenInstanceError):
        result.model = "jsbsim"
