"""The mode logic of the law (Table 1 and the switching rule of pncag_fdm.guidance.law)."""

import pytest

from pncag_fdm.core.state import AircraftState
from pncag_fdm.guidance.law import PNCAG, GuidanceMemory, PNCAGParams
from pncag_fdm.guidance.types import Mode

GOAL = (0.0, 40000.0, 5000.0)
OWN = AircraftState((0.0, 0.0, 5000.0), (0.0, 150.0, 0.0))
HEAD_ON = AircraftState((0.0, 16667.0, 5000.0), (0.0, -100.0, 0.0))  # closest approach in 66.7 s


def test_conflict_starts_avoidance_on_the_right():
    cmd, mem = PNCAG(PNCAGParams(), GOAL).step(OWN, [HEAD_ON], GuidanceMemory())
    assert cmd.mode == Mode.AVOIDANCE and cmd.threat == 0 and mem.side == -1


def test_lookahead_ignores_far_conflicts():
    law = PNCAG(PNCAGParams(lookahead_s=30.0), GOAL)
    cmd, _ = law.step(OWN, [HEAD_ON], GuidanceMemory())
    assert cmd.mode == Mode.NAVIGATION
    near = AircraftState((0.0, 6000.0, 5000.0), (0.0, -100.0, 0.0))  # 24 s
    assert law.step(OWN, [near], GuidanceMemory())[0].mode == Mode.AVOIDANCE


def test_threat_kept_until_past_and_released_after():
    law = PNCAG(PNCAGParams(), GOAL)
    _, mem = law.step(OWN, [HEAD_ON], GuidanceMemory())
    # relative velocity now outside the cone (e.g. after the turn) but still closing: kept
    turned = AircraftState((0.0, 0.0, 5000.0), (40.0, 145.0, 0.0))
    cmd, mem2 = law.step(turned, [HEAD_ON], mem)
    assert cmd.mode == Mode.AVOIDANCE and mem2.side == -1
    # past: opening and outside R_p
    past = AircraftState((1100.0, 17000.0, 5000.0), (0.0, 150.0, 0.0))
    cmd, mem3 = law.step(past, [AircraftState((0.0, 16000.0, 5000.0), (0.0, -100.0, 0.0))], mem2)
    assert cmd.mode == Mode.NAVIGATION and mem3 == GuidanceMemory()


def test_more_urgent_conflict_preempts_with_hysteresis():
    law = PNCAG(PNCAGParams(preempt_ratio=0.8), GOAL)
    _, mem = law.step(OWN, [HEAD_ON], GuidanceMemory())
    similar = AircraftState((0.0, 15000.0, 5000.0), (0.0, -100.0, 0.0))  # 60 s: not below 0.8 x 66.7 s
    assert law.step(OWN, [HEAD_ON, similar], mem)[1].threat == 0
    urgent = AircraftState((0.0, 8000.0, 5000.0), (0.0, -100.0, 0.0))  # 32 s
    assert law.step(OWN, [HEAD_ON, urgent], mem)[1].threat == 1


def test_lost_track_is_coasted_then_released():
    """A threat whose entry goes missing is carried forward for threat_coast_s (5 s), then released."""
    law = PNCAG(PNCAGParams(), GOAL)
    cmd0, mem = law.step(OWN, [HEAD_ON], GuidanceMemory(), t_s=0.0)
    cmd, mem2 = law.step(OWN, [None], mem, t_s=0.05)
    assert cmd.mode == Mode.AVOIDANCE and mem2.threat == 0 and mem2.side == mem.side
    # the coasted estimate is the last one carried at its velocity: the same command as the truth there
    moved = AircraftState((0.0, 16667.0 - 100.0 * 4.0, 5000.0), HEAD_ON.velocity_mps)
    cmd4, _ = law.step(OWN, [None], mem2, t_s=4.0)
    assert cmd4 == law.step(OWN, [moved], mem, t_s=4.0)[0]
    cmd6, mem6 = law.step(OWN, [None], mem2, t_s=5.01)
    assert cmd6.mode == Mode.NAVIGATION and mem6.threat is None
    # without the time there is no coasting
    assert law.step(OWN, [None], mem)[1].threat is None
    # no coasting asked for
    nocoast = PNCAG(PNCAGParams(threat_coast_s=0.0), GOAL)
    _, m = nocoast.step(OWN, [HEAD_ON], GuidanceMemory(), t_s=0.0)
    assert nocoast.step(OWN, [None], m, t_s=0.05)[1].threat is None


def test_dropped_updates_do_not_reset_the_avoidance():
    """A source that drops every intruder one update in seven: the same mode switches as the truth.

    Before threat coasting, two-intruders-2d switched modes 347 times instead of 3 with such a source.
    """
    from pncag_fdm.evaluation.metrics import summarize
    from pncag_fdm.scenarios.loader import load_scenario
    from pncag_fdm.sim.loop import run, truth_source

    sc = load_scenario("two-intruders-2d")

    class Dropping:
        records_estimates = False

        def __init__(self):
            self.truth, self.calls = truth_source(sc), 0

        def __call__(self, t, own):
            self.calls += 1
            seen = self.truth(t, own)
            return [None] * len(seen) if self.calls % 7 == 0 else seen

    dropping = Dropping()

    ref = summarize(run(sc, model="point-mass"))
    got = summarize(run(sc, model="point-mass", intruder_source=dropping))
    assert ref["mode_switches"] == 3
    assert got["mode_switches"] == ref["mode_switches"]
    assert got["min_normalized_separation"] >= 0.99


def test_command_bound():
    law = PNCAG(PNCAGParams(max_accel_mps2=0.1), GOAL)
    cmd, _ = law.step(OWN, [HEAD_ON], GuidanceMemory())
    assert abs(cmd.a_h_mps2) == pytest.approx(0.1)
    with pytest.raises(ValueError, match="max_accel_mps2"):
        PNCAGParams(max_accel_mps2=0.0)


def test_2d_law_ignores_altitude():
    above = AircraftState((0.0, 16667.0, 9000.0), (0.0, -100.0, 0.0))
    law = PNCAG(PNCAGParams(law="2d"), GOAL)
    a = law.step(OWN, [HEAD_ON], GuidanceMemory())[0]
    b = law.step(OWN, [above], GuidanceMemory())[0]
    assert a == b
