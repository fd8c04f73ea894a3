"""Closed-loop encounters on JSBSim: every paper case on both airframe profiles, perfect information."""

import json
import os
from pathlib import Path

import numpy as np
import pytest

from pncag_fdm.cli import main
from pncag_fdm.evaluation.metrics import summarize
from pncag_fdm.scenarios.loader import load_scenario
from pncag_fdm.sim.loop import run

PAPER = [f"paper-2d-case{i}" for i in (1, 2, 3)] + [
    "paper-3d-case1-fig16",
    "paper-3d-case1-fig17",
    "paper-3d-case2-fig18",
    "paper-3d-case2-fig19",
]
AIRFRAMES = ("f16", "A4")


@pytest.fixture(scope="module")
def aircraft():
    """One FDM per airframe, reused (reset and re-trimmed) across the encounters."""
    from pncag_fdm.core.geodesy import LocalFrame
    from pncag_fdm.fdm.aircraft import JSBSimAircraft
    from pncag_fdm.fdm.profile import load_profile

    sc = load_scenario(PAPER[0])
    frame = LocalFrame(sc.origin_lat_deg, sc.origin_lon_deg)
    return {name: JSBSimAircraft(load_profile(name), frame=frame) for name in AIRFRAMES}


@pytest.mark.slow
@pytest.mark.parametrize("airframe", AIRFRAMES)
@pytest.mark.parametrize("name", PAPER)
def test_paper_case_on_jsbsim(aircraft, name, airframe):
    sc = load_scenario(name)
    js = summarize(run(sc, model="jsbsim", aircraft=aircraft[airframe]))
    pm = summarize(run(sc, model="point-mass"))
    assert js["end_reason"] == "goal" and js["reached_goal"]
    # PN grazes the safety region by design (1.0); the airframe's lag must not take the ownship in by more
    # than the 1 % the point-mass tests allow. Measured 1.000-1.016 on f16 and A4 (README table).
    assert js["min_normalized_separation"] >= 0.99
    assert not js["nmac"]
    if sc.guidance.law == "3d":
        # most of the avoidance in the same plane as on the point-mass model
        for plane in ("horizontal", "vertical"):
            if pm[f"time_avoiding_{plane}ly_s"] > 0.5 * pm["time_in_avoidance_s"]:
                assert js[f"time_avoiding_{plane}ly_s"] > 0.5 * js["time_in_avoidance_s"]


def test_trajectory_has_telemetry_and_is_finite(aircraft):
    result = run(load_scenario("paper-2d-case3"), model="jsbsim", aircraft=aircraft["f16"])
    c = result.columns
    for col in (
        "phi_rad",
        "theta_rad",
        "alpha_rad",
        "elevator_rad",
        "aileron_rad",
        "rudder_rad",
        "throttle_cmd",
        "accel_x_mps2",
        "sat_bank",
        "a_cmd_x_mps2",
    ):
        assert col in c and np.all(np.isfinite(c[col]))
    # a right turn (the head-on tie of case III's geometry is not a tie: it converges from the left)
    assert np.abs(c["phi_rad"]).max() > np.radians(2.0)
    assert result.info["airframe"] == "f16"


def test_cli_jsbsim_is_quiet_and_writes_only_out(tmp_path, capfd, monkeypatch):
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "out"
    assert main(["run", "paper-2d-case3", "--airframe", "A4", "--out", str(out), "--json"]) == 0
    captured = capfd.readouterr()
    summary = json.loads(captured.out)
    assert summary["model"] == "jsbsim" and summary["airframe"] == "A4"
    assert captured.err == ""
    assert sorted(os.listdir(tmp_path)) == ["out"]
    assert sorted(os.listdir(out)) == ["summary.json", "trajectory.csv"]


def test_trim_failure_is_one_line_exit_2(tmp_path, capsys):
    text = load_scenario("paper-2d-case1").path
    bad = tmp_path / "slow.toml"
    bad.write_text(Path(text).read_text().replace("speed_mps = 100.0", "speed_mps = 40.0", 1))
    assert main(["run", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "cannot trim" in err and "f16" in err and "40.0 m/s" in err and err.count("\n") == 1
    assert str(bad) in err and "'ownship.speed_mps'" in err  # the file and the key to change
    assert not (tmp_path / "o").exists()


def test_a_reused_fdm_flies_the_scenarios_along_track_choice(aircraft):
    """simulation.along_track reaches a reused FDM: each run repeats a fresh FDM's run with the same choice.

    Reused FDMs (campaigns, sweeps) once kept the choice they were built with and ignored the scenario's.
    """
    from dataclasses import replace

    sc = load_scenario("paper-2d-case1")
    runs = {}
    for choice in ("drop", "autothrottle"):
        s = replace(sc, along_track=choice)
        reused = run(s, model="jsbsim", aircraft=aircraft["f16"]).columns
        fresh = run(s, model="jsbsim").columns
        # a reused FDM repeats a fresh one to a few micrometres (measured 3e-7 to 6e-6 m: some state outlives
        # the reset); the two choices differ by hundreds of metres
        assert len(reused["own_x_m"]) == len(fresh["own_x_m"])
        assert np.max(np.abs(reused["own_x_m"] - fresh["own_x_m"])) < 1e-3
        runs[choice] = reused
    # the autothrottle flies the command's along-track part: the speed changes, as on the point mass (Eq. 37)
    speed = {k: np.hypot(c["own_vx_mps"], c["own_vy_mps"]) for k, c in runs.items()}
    assert np.ptp(speed["autothrottle"]) > 5.0 * np.ptp(speed["drop"])
