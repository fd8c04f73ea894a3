"""Smoke runs of the scripts (each is a thin entry point) and of the README's Python examples."""

import re
import runpy
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _script(name, *args, timeout=600):
    proc = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / name), *args], capture_output=True, text=True, timeout=timeout, cwd=ROOT
    )
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


def test_bench_point_mass_prints_its_figure():
    out = _script("bench_point_mass.py", "--cases", "paper-2d-case3", "--repeat", "1")
    last = out.strip().splitlines()[-1]
    assert re.fullmatch(r"point-mass real-time factor: \d+", last)


@pytest.mark.slow
def test_bench_jsbsim_prints_its_ratio():
    out = _script("bench_jsbsim.py", "--repeat", "1", "--scenario", "paper-2d-case3", "--scenario-3d", "paper-2d-case1")
    last = out.strip().splitlines()[-1]
    ratio = r"\d+\.\d\d \[\d+\.\d\d, \d+\.\d\d\]"
    spread = r"\(spread \[\d+\.\d\d, \d+\.\d\d\]; the update compiled, .*\)"
    assert re.fullmatch(rf"closed-loop/bare ratio: \d+\.\d\d {spread}", last)
    assert re.search(rf"^closed-loop/bare ratio, the scalar loop \(.*\): {ratio}$", out, flags=re.M)
    compiled = rf"^closed-loop/bare ratio, the update compiled without telemetry \(.*\): {ratio}$"
    assert re.search(compiled, out, flags=re.M)
    parts = r"law [\d.]+, source [\d.]+, command [\d.]+, state and record [\d.]+, loop [\d.]+, result [\d.]+"
    for which in ("the scalar loop", "the update compiled"):
        assert re.search(rf"^by part, {which}, us per guidance update .*: {parts}; JSBSim's 6 frames .* [\d.]+$", out,
                         flags=re.M), which  # fmt: skip
    assert re.search(r"^autopilot loops: every 2 frames \(60 Hz\)$", out, flags=re.M)


def test_bench_jsbsim_parts_count_each_call_once(monkeypatch):
    """The parts' accounting: a part's time is its own, less the parts it calls (a fake clock of 1 s a tick)."""
    sys.path.insert(0, str(ROOT / "scripts"))
    try:
        import bench_jsbsim
    finally:
        sys.path.remove(str(ROOT / "scripts"))
    ticks = iter(range(100))
    monkeypatch.setattr(bench_jsbsim.time, "perf_counter", lambda: float(next(ticks)))
    parts = bench_jsbsim._Parts()
    inner = parts.wrap("inner", lambda: None)  # 1 tick
    outer = parts.wrap("outer", lambda: (inner(), inner()))  # 5 ticks in all: two inner calls of 1 and its own 3
    outer()
    assert parts.total == {"inner": 2.0, "outer": 3.0}


def test_tracker_consistency_script_small():
    out = _script("tracker_consistency.py", "--runs", "5", "--seed", "1")
    assert re.search(r"^NEES ekf 3d: \d+\.\d+ band \[", out, flags=re.M)
    assert re.search(r"^NIS ukf 2d: \d+\.\d+ band \[", out, flags=re.M)


def test_bench_tracker_script():
    out = _script("bench_tracker.py", "--help")
    assert "usage" in out.lower()


def test_airframe_performance_script_small():
    """One altitude, a coarse grid: the level band, the climb, the ceiling and the turn rows (about 5 s)."""
    out = _script(
        "airframe_performance.py", "--airframe", "mq9", "--altitudes", "5490", "--speeds", "50:130:10",
        "--climb-altitudes", "5490", "--turn-speed", "100",
    )  # fmt: skip
    assert re.search(r"^\| level speeds at 5490 m, m/s \| 60 to 12\d\.\d \|$", out, flags=re.M)
    assert re.search(r"^\| turn at the bank limit \(30 deg\) at 100 m/s, 5490 m \| 3\.\d\d deg/s", out, flags=re.M)
    assert "absolute ceiling (level trim), m" in out


@pytest.mark.slow
def test_compare_script(tmp_path):
    _script("compare_to_point_mass.py", "paper-2d-case3", "--out", str(tmp_path / "c"))
    assert (tmp_path / "c" / "report.md").is_file()
    assert (tmp_path / "c" / "runs" / "jsbsim-f16" / "top_view.png").is_file()


@pytest.mark.slow
def test_sensor_campaign_script_small():
    out = _script("sensor_campaign.py", "--seeds", "1", "--workers", "1", "--cases", "paper-2d-case3:radar")
    assert out.strip().splitlines()[-1].startswith("campaign NMACs: ")


def test_readme_python_examples_run(tmp_path, monkeypatch):
    """Every ```python block of the README runs as written."""
    monkeypatch.chdir(tmp_path)
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), flags=re.S)
    assert blocks
    for i, code in enumerate(blocks):
        path = tmp_path / f"readme_{i}.py"
        path.write_text(code)
        runpy.run_path(str(path), run_name="__main__")


def test_every_figure_the_readme_shows_is_in_the_repository():
    """The README's images are committed (pncag paper writes them): a clone shows no broken image."""
    text = (ROOT / "README.md").read_text()
    images = re.findall(r"!\[[^\]]*\]\(([^)]+\.png)\)", text)
    assert images, "the README shows no figure"
    tracked = subprocess.run(["git", "ls-files", "docs"], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    missing = [p for p in images if p not in tracked.split()]
    assert missing == []


def test_random_conflicts_script_prints_its_distribution(tmp_path):
    out = _script("random_conflicts.py", "--law", "3d", "--count", "3", "--seed", "5", "--workers", "1")
    assert re.search(r"^3d: min \d+\.\d{6}, below 0\.99: \d+ of 3$", out.strip().splitlines()[-1])
    one = _script(
        "random_conflicts.py", "--law", "2d", "--seed", "5", "--only", "1", "--write-scenario", str(tmp_path / "c.toml")
    )
    assert "2d min_normalized_separation:" in one and (tmp_path / "c.toml").exists()


def test_ci_runs_the_readmes_test_command_verbatim():
    """The Quick start's second command (install the test dependencies, run the suite) is the line CI runs."""
    readme = (ROOT / "README.md").read_text()
    quick = readme[readme.index("## Quick start") : readme.index("## Using it")]
    blocks = re.findall(r"```sh\n(.*?)\n```", quick, re.S)
    assert len(blocks) == 2 and blocks[1].startswith("pip install '.[dev]' && python -m pytest")
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert blocks[1] in ci


@pytest.mark.slow
def test_the_scripts_pools_give_the_same_figures_on_one_worker_and_on_two():
    """Each worker's JSBSim FDM is warmed up before it flies (pncag_fdm.studies.pool): no figure depends on
    which worker flew it. The printed figures (6 decimals) are compared, not the wall time."""

    def figures(out):
        return [ln for ln in out.strip().splitlines() if not ln.startswith(("seed ", "wall "))]

    args = ("--law", "2d", "--count", "4", "--seed", "3", "--model", "jsbsim")
    one = _script("random_conflicts.py", *args, "--workers", "1")
    assert figures(one) == figures(_script("random_conflicts.py", *args, "--workers", "2"))
    assert "2d: 4 conflicts flown, 0 failed to fly" in one
    args = ("--seeds", "3", "--cases", "paper-2d-case3:radar")
    one = _script("sensor_campaign.py", *args, "--workers", "1")
    assert figures(one) == figures(_script("sensor_campaign.py", *args, "--workers", "2"))
    assert "runs   3" in one


def test_the_readmes_generated_key_tables_are_their_declarations(tmp_path):
    """The README's key tables are their declarations ([campaign], each source's [encounters]); a stale one is
    found and rewritten."""
    from pncag_fdm.core.keys import markdown_table
    from pncag_fdm.studies.campaign import campaign_keys

    text = (ROOT / "README.md").read_text()
    start, end = "<!-- campaign-keys:start -->\n", "<!-- campaign-keys:end -->"
    assert text[text.index(start) + len(start) : text.index(end)] == markdown_table(campaign_keys())
    script = ROOT / "scripts" / "readme_tables.py"
    assert subprocess.run([sys.executable, str(script), "--check"], capture_output=True, text=True).returncode == 0
    stale = tmp_path / "README.md"
    stale.write_text(text.replace("| `campaign.max_draws` |", "| `campaign.old_key` |"))
    check = [sys.executable, str(ROOT / "scripts" / "readme_tables.py"), str(stale), "--check"]
    assert subprocess.run(check, capture_output=True, text=True).returncode == 1
    assert subprocess.run(check[:-1], capture_output=True, text=True).returncode == 0
    assert stale.read_text() == text


@pytest.mark.slow
def test_the_imm_tracks_of_manoeuvring_mit_ll_intruders_are_honest():
    """scripts/mitll_track_nees.py on the first 60 encounters of docs/campaign/mitll-2d-wellclear-radar.toml.
    While the intruder manoeuvres (about 1,200 samples) the constant-velocity track's NEES is 1.6 n (measured:
    its covariance under-reports the error) and the IMM's is 0.98 n. The IMM's must lie within 20 % of n: the
    samples are correlated from scan to scan (about five to one, README "Sensors and tracking"), so some 240
    independent samples of 4 degrees of freedom, a relative standard deviation of sqrt(2 / 960) = 4.6 % for
    their mean; 20 % is four of those. The constant-velocity track's must be above 1.3 n, outside that band."""
    out = _script("mitll_track_nees.py", "docs/campaign/mitll-2d-wellclear-radar.toml", "--encounters", "60", "--imm")
    found = dict(re.findall(r"^track NEES/n \[radar, default q (cv|imm), manoeuvring\]: (\d+\.\d+)", out, flags=re.M))
    assert set(found) == {"cv", "imm"}
    assert 0.8 <= float(found["imm"]) <= 1.2 and float(found["cv"]) > 1.3


def test_compare_engines_flies_both_paths_and_finds_no_difference(capsys, monkeypatch):
    """Three encounters of the 2D radar campaign, each law on the compiled and the scalar path: no row differs
    (the script's exit status is 1 when one does), and a JSBSim campaign file is refused in one line. Run in
    this process (its main), so that the kernels compiled by the suite serve it."""
    monkeypatch.chdir(ROOT)
    main = runpy.run_path(str(ROOT / "scripts" / "compare_engines.py"), run_name="compare_engines")["main"]
    assert main(["docs/campaign/mitll-2d-wellclear-radar.toml", "--count", "3", "--seed", "3"]) == 0
    out = capsys.readouterr().out
    assert re.search(r"^  pncag: 3 flights \(3 compiled\), 0 differ, worst relative difference", out, flags=re.M)
    assert re.search(r"^  mvp: 3 flights \(3 compiled\), 0 differ", out, flags=re.M)
    assert main(["docs/campaign/mitll-2d-jsbsim.toml"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "campaign.model" in err


def test_bench_compile_counts_each_signature_and_the_time_of_each_function():
    """The cold-compile benchmark's accounting on two functions compiled here: a callee handed a literal ``0``
    and then a counter is compiled for two signatures (``Literal[int](0)`` and ``int64``), its caller for one,
    and each function's time is its own (the caller's excludes the callee's: the sum is within the wall time)."""
    from numba import njit

    bench = runpy.run_path(str(ROOT / "scripts" / "bench_compile.py"))

    @njit
    def callee(i):
        return i + 1

    @njit
    def caller(n):
        s = callee(0)
        i = 0
        while i < n:
            s += callee(i)
            i += 1
        return s

    wall, exclusive, count = bench["compile_times"](lambda: caller(3))
    name = f"{__name__}.test_bench_compile_counts_each_signature_and_the_time_of_each_function.<locals>."
    assert count[name + "callee"] == 2 and count[name + "caller"] == 1
    assert all(v > 0.0 for v in exclusive.values()) and sum(exclusive.values()) <= wall


def test_bench_compile_refuses_an_unknown_case_in_one_line():
    proc = subprocess.run([sys.executable, str(ROOT / "scripts" / "bench_compile.py"), "--cases", "lidar"],
                          capture_output=True, text=True, timeout=120, cwd=ROOT)  # fmt: skip
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.strip() == "bench_compile.py: --cases: expected truth, radar, adsb or radar+adsb, not 'lidar'"


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--encounters", "0"), "--encounters: at least 1 for the cases' lines, got 0 (--cases '' flies none)"),
        (("--cases", "", "--draws", "-1"), "--draws: 0 or more, got -1"),
        (("--cases", "", "--rounds", "0"), "--rounds: at least 1, got 0"),
    ],
)
def test_bench_campaign_refuses_counts_it_cannot_fly(args, message):
    proc = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "bench_campaign.py"), *args], capture_output=True, text=True, cwd=ROOT
    )
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.strip().splitlines()[-1] == f"bench_campaign.py: error: {message}"


def test_bench_campaign_times_a_jsbsim_campaign_flight_against_bare_jsbsim_and_its_parts():
    """One JSBSim campaign flight (2D law, truth, the worker's warmed aircraft) against bare JSBSim: the ratio
    line, and the parts, the reset with its trim timed apart from the loop, summing to the whole flight (one
    flight: the medians are its own times, each printed to the millisecond)."""
    out = _script("bench_campaign.py", "--cases", "2d-truth", "--encounters", "1", "--scalar", "0", "--jsbsim", "0",
                  "--jsbsim-flights", "1", "--draws", "0", "--source", "0", "--rounds", "1")  # fmt: skip
    line = (r"^jsbsim campaign flight/bare ratio: \d+\.\d\d \(spread \[\d+\.\d\d, \d+\.\d\d\], 1 flights\); "
            r"the same flights on the scalar loop \d+\.\d\d \[\d+\.\d\d, \d+\.\d\d\]$")  # fmt: skip
    assert re.search(line, out, flags=re.M), out
    parts = (r"^jsbsim campaign flight parts \(medians\): draw (\d+) ms; reset and trim (\d+) ms; loop (\d+) ms; "
             r"metrics and row (\d+) ms; the whole flight (\d+) ms, bare JSBSim (\d+) ms$")  # fmt: skip
    m = re.search(parts, out, flags=re.M)
    assert m, out
    draw, reset, loop, row, whole, bare = (int(v) for v in m.groups())
    assert reset > 0 and loop > bare > 0
    assert abs(draw + reset + loop + row - whole) <= 2


def test_the_traffic_scripts_print_their_tables_and_figure(tmp_path):
    out = _script("traffic_table.py", "--aircraft", "3", "--densities", "", "--laws", "mvp,pncag:drop",
                  "--figures", str(tmp_path), "--json", str(tmp_path / "t.json"))  # fmt: skip
    rows = [ln for ln in out.splitlines() if ln.startswith("| superconflict-3 |")]
    assert [r.split(" | ")[1] for r in rows] == ["mvp", "pncag, speed held"]
    assert (tmp_path / "superconflict-3-mvp.png").exists() and (tmp_path / "t.json").exists()
    rc = _script("reciprocal_conflicts.py", "--count", "2", "--pairs", "mvp-mvp,pncag-none")
    assert re.search(r"^\| mvp - mvp \| \d\.\d{6} \| .* \| \d+ \| \d+ s \|$", rc, flags=re.M)
    bench = _script("bench_traffic.py", "--aircraft", "3", "--duration-s", "2", "--rounds", "1", "--laws", "mvp")
    line = r"traffic real-time factor \[3 aircraft, mvp\]: [\d.]+ \(rounds [\d., ]+\); Python laws [\d.]+; "
    assert re.fullmatch(line + r"ratio [\d.]+; \d+ us per aircraft and update", bench.strip())
