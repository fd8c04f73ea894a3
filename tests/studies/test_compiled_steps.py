"""The laws' compiled update (pncag_fdm.studies.compiled.steps) against the scalar laws: the same flights, to the bit.

Each flight is flown twice by the scalar loop (pncag_fdm.sim.loop.simulate), once with the law and once
with its compiled update, on the same information source (the same seed); every column of the result,
trajectory and commands, must be the same floats.
"""

import dataclasses
import tomllib
from pathlib import Path

import numpy as np
import pytest

from pncag_fdm.core.randomness import RunSeeds
from pncag_fdm.dynamics.point_mass import PointMass
from pncag_fdm.encounters import EncounterModel
from pncag_fdm.encounters.pairing import pair_encounter
from pncag_fdm.evaluation.metrics import summary_row
from pncag_fdm.guidance.registry import build_law
from pncag_fdm.scenarios.intruders import TrajectoryIntruder
from pncag_fdm.scenarios.loader import from_mapping, load_scenario
from pncag_fdm.sim.loop import run, simulate, truth_source
from pncag_fdm.sim.sources import information_source
from pncag_fdm.studies.compiled.jsbsim_loop import simulate_jsbsim
from pncag_fdm.studies.compiled.steps import CompiledMVP, CompiledPNCAG, compiled_law


def _scenario(law: str, seed: int, sensor: str, **tables):
    """An MIT LL encounter (ownship 120 m/s at 3000 m, closest approach at 90 s, 110 s flown, one step per guidance
    update) for the 2D or 3D law on ``sensor``, with the tables given merged in."""
    rng = np.random.default_rng(seed)
    enc = pair_encounter(EncounterModel.shipped(), rng, own_speed_mps=120.0, own_altitude_m=3000.0, t_cpa_s=90.0,
                         duration_s=110.0)  # fmt: skip
    name = "paper-2d-case1" if law == "2d" else "paper-3d-case1-fig16"
    mapping = tomllib.loads(Path(load_scenario(name).path).read_text())
    mapping.pop("intruder", None)
    mapping["guidance"]["safety_radius_m"] = 1341.0
    if law == "3d":
        mapping["guidance"].update(safety_half_height_m=151.0, altitude_min_m=0.0, altitude_max_m=15000.0)
    mapping["ownship"] = {**mapping["ownship"], "position_m": [0.0, 0.0, 3000.0], "speed_mps": 120.0,
                          "heading_deg": 0.0, "goal_m": [0.0, 40000.0, 3000.0]}  # fmt: skip
    # the model stepped at the guidance rate (20 Hz): what is compared is the law's update, at every step
    mapping["simulation"] = {**mapping["simulation"], "duration_s": 110.0, "dt_s": 0.05}
    mapping["sensors"] = {"source": sensor}
    for key, table in tables.items():
        mapping[key] = {**mapping.get(key, {}), **table}
    sc = from_mapping(mapping, where="<test>")
    intruder = TrajectoryIntruder("i", enc.times_s, enc.positions_m, enc.velocities_mps)
    return dataclasses.replace(sc, intruders=(intruder,))


def _differences(a, b) -> list[str]:
    """The columns of two results that differ (NaN equal to NaN)."""
    assert a.columns.keys() == b.columns.keys()
    return [k for k in a.columns if not np.array_equal(a.columns[k], b.columns[k], equal_nan=True)]


def _fly_both(sc, avoidance: str, seed: int):
    flown = []
    for law in (build_law(sc, avoidance), compiled_law(sc, avoidance)):
        source = information_source(sc, None, RunSeeds(seed))
        pm = PointMass(sc.dt_s, wind_enu_mps=sc.wind_mps)
        flown.append(simulate(sc, pm, law=law, model_name="point-mass", intruder_source=source))
    return flown


CASES = {
    "2d": ("2d", "pncag", {}),
    "3d": ("3d", "pncag", {}),
    "2d-paper-region": ("2d", "pncag", {"guidance": {"region": "paper"}}),
    "2d-reversal": ("2d", "pncag", {"uncertainty": {"reversal": True, "far_lookahead_s": 120.0}}),
    "2d-off": ("2d", "pncag", {"uncertainty": {"mode": "off"}}),
    "mvp": ("2d", "mvp", {}),
    "mvp-3d": ("3d", "mvp", {}),
    "mvp-3d-one-sided": ("3d", "mvp", {"mvp": {"one_sided": True, "directions": "vertical"}}),
    "mvp-route": ("2d", "mvp", {"mvp": {"resume": "route", "lookahead_s": 60.0}}),
    "mvp-no-speed": ("2d", "mvp", {"mvp": {"speed": False, "one_sided": True}}),
}


@pytest.mark.parametrize("sensor", ["truth", "radar"])
@pytest.mark.parametrize("case", sorted(CASES))
def test_the_compiled_update_flies_the_laws_flights(case, sensor):
    law, avoidance, tables = CASES[case]
    for seed in (1, 2):
        sc = _scenario(law, seed, sensor, **tables)
        ref, new = _fly_both(sc, avoidance, seed)
        assert _differences(ref, new) == [], (case, sensor, seed)


@pytest.mark.slow
@pytest.mark.parametrize("sensor", ["radar", "adsb"])  # on truth the fast run's encounters and the JSBSim cases
@pytest.mark.parametrize("case", sorted(CASES))
def test_the_compiled_update_flies_the_laws_flights_on_many_encounters(case, sensor):
    """10 more MIT LL encounters per case and sensor; those where the law avoided counted, so that the check is
    one of avoidances, not of navigation alone."""
    law, avoidance, tables = CASES[case]
    avoided = 0
    for seed in range(100, 110):
        sc = _scenario(law, seed, sensor, **tables)
        ref, new = _fly_both(sc, avoidance, seed)
        assert _differences(ref, new) == [], (case, sensor, seed)
        avoided += bool((ref.columns["mode"] == 1).any())
    assert avoided >= 3, avoided  # MIT LL draws at a 90 s closest approach: most are conflicts


def test_the_compiled_laws_are_the_scenarios_laws():
    sc = _scenario("3d", 1, "truth")
    assert isinstance(compiled_law(sc, "pncag"), CompiledPNCAG)
    assert isinstance(compiled_law(sc, "mvp"), CompiledMVP)
    assert compiled_law(sc, "none") == build_law(sc, "none")  # navigation alone: the scalar law
    assert compiled_law(sc, "pncag").name == "pncag" and compiled_law(sc, "mvp").name == "mvp"


def test_the_compiled_law_keeps_its_memory_pure():
    """A step returns a new memory and leaves the one it was given as it was (here an avoidance begins)."""
    sc = load_scenario("paper-2d-case1")
    law = compiled_law(sc, "pncag")
    own = sc.ownship.initial_state()
    mem0 = law.initial_memory()
    before = mem0.copy()
    command, mem1 = law.step(own, truth_source(sc)(0.0, own), mem0, t_s=0.0)
    assert int(command.mode) == 1  # the paper's case 1 starts in conflict
    assert np.array_equal(mem0, before, equal_nan=True)
    assert not np.array_equal(mem1, before, equal_nan=True)


def test_the_compiled_law_refuses_an_update_without_its_time():
    sc = load_scenario("paper-2d-case1")
    law = compiled_law(sc, "pncag")
    with pytest.raises(ValueError, match="t_s"):
        law.step(sc.ownship.initial_state(), [], law.initial_memory())


@pytest.mark.parametrize(
    ("name", "avoidance", "sensor"),
    [
        ("paper-2d-case2", "pncag", None),
        ("paper-3d-case1-fig16", "pncag", None),
        ("paper-2d-case2", "mvp", None),
        ("paper-3d-case1-fig16", "none", None),
        ("paper-2d-case2", "pncag", "radar"),
        ("paper-2d-case2", "mvp", "adsb"),
        ("paper-2d-case1", "mvp", None),
    ],
)
def test_a_jsbsim_flight_with_the_compiled_update_is_the_same_flight(name, avoidance, sensor):
    """The airframe flies the same commands from the same states, by the scalar loop with the compiled law and by
    the compiled JSBSim loop: every column the same floats, the telemetry's too."""
    sc = dataclasses.replace(load_scenario(name), duration_s=60.0)
    ref = run(sc, model="jsbsim", avoidance=avoidance, sensor=sensor)
    law = run(sc, model="jsbsim", sensor=sensor, law=compiled_law(sc, avoidance))
    lean = run(sc, model="jsbsim", sensor=sensor, law=compiled_law(sc, avoidance), flight=simulate_jsbsim)
    assert _differences(ref, law) == [] and _differences(ref, lean) == []
    if avoidance != "none":
        assert (ref.columns["mode"] == 1).any()  # the law avoided within the 60 s


def test_a_jsbsim_flight_without_telemetry_has_the_same_state_and_commands():
    sc = dataclasses.replace(load_scenario("paper-2d-case2"), duration_s=30.0)
    full = run(sc, model="jsbsim")
    lean = run(sc, model="jsbsim", law=compiled_law(sc), flight=simulate_jsbsim, telemetry=False)
    assert set(lean.columns) < set(full.columns) and "phi_rad" not in lean.columns
    assert all(np.array_equal(full.columns[k], lean.columns[k], equal_nan=True) for k in lean.columns)
    assert summary_row(full) == summary_row(lean)


def test_the_compiled_jsbsim_loop_refuses_a_law_it_does_not_fly():
    sc = load_scenario("paper-2d-case2")
    with pytest.raises(TypeError, match="compiled_law"):
        run(sc, model="jsbsim", law=build_law(sc), flight=simulate_jsbsim)
