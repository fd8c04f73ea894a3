"""Command-line interface: ``pncag`` (also ``python -m pncag_fdm``).

The CLI only parses arguments and calls the library. A user's mistake (a bad
scenario, an unknown name, an output folder that cannot be written) is reported as
one line on standard error with exit status 2, and leaves no output behind.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import sys
from collections.abc import Callable
from pathlib import Path

from .core.errors import PncagError
from .guidance.registry import AVOIDANCE_LAWS

MODELS = ("point-mass", "point-mass-continuous", "jsbsim")
DEFAULT_MODEL = "jsbsim"


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit 2
        self.exit(2, f"{self.prog}: error: {message}\n")


def _seed(text: str) -> int:
    """argparse type of ``--seed``: a non-negative integer (numpy's SeedSequence takes no other)."""
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a non-negative integer, got {text!r}")
    return value


def _out_dir(text: str) -> str:
    """argparse type of ``--out``: a non-empty folder path."""
    if not text.strip():
        raise argparse.ArgumentTypeError(f"expected a folder path, got {text!r}")
    return text


def _finite_positive(text: str, what: str) -> float:
    """``text`` as a finite positive number, or argparse's error naming ``what`` was expected."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}")
    return value


def _seconds(text: str) -> float:
    """argparse type of ``--every``: a finite positive number of seconds."""
    return _finite_positive(text, "a finite positive number of seconds")


def _positive(text: str) -> float:
    """argparse type of a traffic run's sizes and rates: a finite positive number."""
    return _finite_positive(text, "a finite positive number")


def _aircraft(text: str) -> int:
    """argparse type of ``--aircraft``: an integer of at least 2."""
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 2:
        raise argparse.ArgumentTypeError(f"expected an integer of at least 2, got {text!r}")
    return value


def _traffic_parser(sub) -> None:
    """``pncag traffic superconflict`` and ``pncag traffic random`` (:mod:`pncag_fdm.studies.traffic`)."""
    from .studies.traffic import DEFAULTS

    t = sub.add_parser("traffic", help="many aircraft in one sky, each flying its own law: a super-conflict or "
                       "random traffic, with and without the laws")  # fmt: skip
    cases = t.add_subparsers(dest="case", required=True, parser_class=_Parser)
    sc = cases.add_parser("superconflict", help="N aircraft on a circle, all bound through its centre")
    sc.add_argument("--aircraft", type=_aircraft, required=True, metavar="N", help="aircraft on the circle (>= 2)")
    sc.add_argument("--radius-m", type=_positive, default=DEFAULTS["radius_m"],
                    help=f"the circle's radius, m (default {DEFAULTS['radius_m']:.0f})")  # fmt: skip
    rd = cases.add_parser("random", help="random traffic in a square at a density, aircraft entering at its edge")
    rd.add_argument("--density", type=_positive, required=True, metavar="D",
                    help="aircraft per 10,000 km^2 in the square (mean count: D x side^2 / 10,000 km^2)")  # fmt: skip
    rd.add_argument("--duration-s", type=_positive, default=DEFAULTS["duration_s"],
                    help=f"flight time, s (default {DEFAULTS['duration_s']:.0f})")  # fmt: skip
    rd.add_argument("--side-m", type=_positive, default=DEFAULTS["side_m"],
                    help=f"the square's side, m (default {DEFAULTS['side_m']:.0f})")  # fmt: skip
    rd.add_argument("--seed", type=_seed, default=0, help="seed of the traffic's draw (default 0)")
    for q in (sc, rd):
        q.add_argument(
            "--avoidance",
            choices=AVOIDANCE_LAWS,
            default="pncag",
            help="every aircraft's law: pncag (the 2D law, the paper's region), mvp or none (default pncag)",
        )
        q.add_argument(
            "--model",
            choices=("point-mass", "jsbsim"),
            default="point-mass",
            help="the aircraft's model (default point-mass; traffic flies on the point mass only)",
        )
        q.add_argument(
            "--speed-mps",
            type=_positive,
            default=DEFAULTS["speed_mps"],
            help=f"every aircraft's speed, m/s (default {DEFAULTS['speed_mps']:.0f})",
        )
        q.add_argument(
            "--altitude-m",
            type=float,
            default=DEFAULTS["altitude_m"],
            help=f"every aircraft's altitude, m (default {DEFAULTS['altitude_m']:.0f})",
        )
        q.add_argument(
            "--safety-radius-m",
            type=_positive,
            default=DEFAULTS["safety_radius_m"],
            help=f"R_p of the laws and of a loss of separation, m (default {DEFAULTS['safety_radius_m']:.0f})",
        )
        q.add_argument(
            "--dt-s", type=_positive, default=DEFAULTS["dt_s"], help=f"integration step, s (default {DEFAULTS['dt_s']})"
        )
        q.add_argument(
            "--rate-hz",
            type=_positive,
            default=DEFAULTS["rate_hz"],
            help=f"guidance rate, Hz (default {DEFAULTS['rate_hz']:.0f})",
        )
        q.add_argument(
            "--along-track",
            choices=("fly", "drop"),
            default="fly",
            help="what the point mass flies of a command: fly, all of it (the paper's model: PNCAG's command normal "
            "to v_rel changes the speed, Eq. 37), or drop its part along the aircraft's velocity, holding its speed "
            "(default fly)",
        )
        q.add_argument(
            "--lookahead-s",
            type=_positive,
            default=None,
            help="look-ahead of the conflict figure, s (default 300, BlueSky's)",
        )
        q.add_argument(
            "--scalar",
            action="store_true",
            help="fly the laws' Python updates (the same commands; default: compiled, numba compiles each "
            "law at its first use, about 20 s, then loads it from its cache)",
        )
        q.add_argument("--no-figures", action="store_true", help="write no tracks.png")
        q.add_argument("--out", metavar="DIR", type=_out_dir, required=True,
                       help="write DIR/summary.json, DIR/trajectory.csv (every second) and DIR/tracks.png")  # fmt: skip


def _cmd_traffic(args) -> int:
    from .evaluation.traffic import CONFLICT_LOOKAHEAD_S
    from .studies.traffic import fly_traffic, random_traffic, superconflict, traffic_summary, write_traffic

    if args.model != "point-mass":
        raise PncagError(f"--model {args.model}: traffic flies on the point mass only")
    common = {"speed_mps": args.speed_mps, "altitude_m": args.altitude_m, "safety_radius_m": args.safety_radius_m,
              "dt_s": args.dt_s, "rate_hz": args.rate_hz, "along_track": args.along_track}  # fmt: skip
    if args.case == "superconflict":
        sky = superconflict(args.aircraft, args.avoidance, radius_m=args.radius_m, **common)
        title = f"super-conflict: {args.aircraft} aircraft, {args.avoidance}"
    else:
        sky = random_traffic(args.density, args.duration_s, args.avoidance, seed=args.seed, side_m=args.side_m,
                             **common)  # fmt: skip
        title = f"random traffic: {args.density:g} per 10,000 km^2, {args.avoidance}, seed {args.seed}"
    from .studies.compiled.tracked import MAX_SLOTS

    if not args.scalar and len(sky.flyers) - 1 > MAX_SLOTS:
        raise PncagError(f"the compiled laws see at most {MAX_SLOTS} other aircraft and this traffic has "
                         f"{len(sky.flyers)}: fly it with --scalar")  # fmt: skip
    result, bare = fly_traffic(sky, compiled=not args.scalar)
    summary = traffic_summary(result, bare, lookahead_s=args.lookahead_s or CONFLICT_LOOKAHEAD_S)
    summary["case"] = args.case
    files = write_traffic(Path(args.out), result, bare, summary, title=title, figures=not args.no_figures)
    keys = ("aircraft", "pairs", "los_pairs", "nmac_pairs", "lowc_do365_pairs", "min_pair_range_m", "conflict_pairs",
            "domino_pairs", "extra_path_fraction", "extra_time_fraction", "reached_goal")  # fmt: skip
    for k in keys:
        v, u = summary[k], summary["unequipped"].get(k, "")
        cell = f"{v:.6g}" if isinstance(v, float) else f"{v}"
        other = f"{u:.6g}" if isinstance(u, float) else f"{u}"
        print(f"{k:24s} {cell:>12s}   unequipped {other}")
    for f in files:
        print(f)
    return 0


def _tls_options(p: argparse.ArgumentParser) -> None:
    """``--tls-ca-file``, ``--tls-cert`` and ``--tls-key``: the client's files for a ``tls://`` scheduler."""
    p.add_argument(
        "--tls-ca-file",
        metavar="PATH",
        help="with a tls:// --scheduler: the CA certificate (PEM) that signed the scheduler's and the workers' "
        "certificates (default: the Dask config distributed.comm.tls.ca-file)",
    )
    p.add_argument(
        "--tls-cert",
        metavar="PATH",
        help="with a tls:// --scheduler: this client's certificate (PEM), signed by that CA "
        "(default: the Dask config distributed.comm.tls.client.cert)",
    )
    p.add_argument(
        "--tls-key",
        metavar="PATH",
        help="the private key (PEM) of --tls-cert, unless that file holds it "
        "(default: the Dask config distributed.comm.tls.client.key)",
    )


def _parser() -> argparse.ArgumentParser:
    from .core.version import __version__

    p = _Parser(prog="pncag", description="PN-based collision avoidance (PNCAG) encounters.")
    p.add_argument("--version", action="version", version=f"pncag_fdm {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    r = sub.add_parser("run", help="fly one encounter and report its figures")
    r.add_argument(
        "scenario",
        help="a shipped scenario name (see 'pncag scenarios') or a TOML file; with --encounter, a campaign folder",
    )
    r.add_argument(
        "--encounter",
        type=int,
        metavar="I",
        help="fly encounter I of the campaign folder SCENARIO again, alone (its model, sensor and seed unless given)",
    )
    r.add_argument("--model", choices=MODELS, help=f"ownship model (default: {DEFAULT_MODEL})")
    r.add_argument(
        "--airframe",
        metavar="NAME",
        help="JSBSim airframe profile (a file aircraft/NAME.toml; default: the scenario's, f16)",
    )
    r.add_argument(
        "--sensor",
        choices=("truth", "radar", "adsb", "radar+adsb"),
        help="what the law knows of the intruders: the truth, or tracks from these sensors "
        "(default: the scenario's [sensors] table, else truth)",
    )
    r.add_argument(
        "--avoidance",
        choices=AVOIDANCE_LAWS,
        help="avoidance law: pncag, mvp (the modified voltage potential, the baseline law; its parameters are "
        "the scenario's [mvp] table), or none (unequipped: navigation only) (default: the scenario's "
        "guidance.avoidance, pncag)",
    )
    r.add_argument("--seed", type=_seed, help="seed of the sensor noise and biases (default 0; a campaign's seed)")
    r.add_argument(
        "--compiled-update",
        action="store_true",
        help="JSBSim: fly the law's guidance update compiled, as a campaign does (the same flight, less Python per "
        "update; numba compiles it at its first use, about 20 s per law, then loads it from its cache)",
    )
    r.add_argument("--out", metavar="DIR", type=_out_dir, help="write DIR/summary.json and DIR/trajectory.csv")
    r.add_argument("--json", action="store_true", help="print the whole summary as JSON")
    c = sub.add_parser("compare", help="fly a scenario on the point-mass model and on JSBSim, and compare")
    c.add_argument("scenario", help="a shipped scenario name or a TOML file")
    c.add_argument("--airframe", metavar="NAME", help="JSBSim airframe profile (default: the scenario's)")
    c.add_argument(
        "--sensor",
        choices=("truth", "radar", "adsb", "radar+adsb"),
        help="information source of both models, same seed (default: the scenario's, else truth)",
    )
    c.add_argument("--seed", type=_seed, default=0, help="seed of the sensor noise and biases (default 0)")
    c.add_argument(
        "--out",
        metavar="DIR",
        type=_out_dir,
        required=True,
        help="write DIR/comparison.json, DIR/report.md, its figures and DIR/runs/<model>/",
    )
    pl = sub.add_parser("plot", help="make the figures of a finished run folder (no new flight)")
    pl.add_argument("run_dir", help="a folder written by 'pncag run --out'")
    pl.add_argument("--out", metavar="DIR", type=_out_dir, help="where to put the PNG files (default: RUN_DIR)")
    ex = sub.add_parser("export", help="replay files of a finished run: Tacview ACMI, KML, geodetic CSV/Parquet")
    ex.add_argument("run_dir", help="a folder written by 'pncag run --out'")
    ex.add_argument(
        "--formats",
        default="acmi,kml,csv",
        help="comma-separated list of acmi, kml, csv, parquet (default: acmi,kml,csv)",
    )
    ex.add_argument(
        "--every",
        type=_seconds,
        default=None,
        metavar="S",
        help="keep one sample every S seconds (default: all; ACMI at most 10 Hz)",
    )
    ex.add_argument("--out", metavar="DIR", type=_out_dir, help="where to put the files (default: RUN_DIR)")
    cp = sub.add_parser("campaign", help="fly a Monte Carlo campaign (resumable): rows, campaign.json, a table")
    cp.add_argument("config", help="a campaign TOML file ([campaign], [encounters] and scenario tables)")
    cp.add_argument("--out", metavar="DIR", type=_out_dir, required=True, help="the campaign folder (resumed)")
    cp.add_argument(
        "--workers", type=int, help="worker processes (default: all cores); not with --scheduler, whose workers fly"
    )
    cp.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="fly on the Dask cluster of this scheduler (tcp://HOST:8786, HOST:PORT, tls://HOST:PORT with "
        "--tls-ca-file, --tls-cert, --tls-key; the 'cluster' extra); this process writes the parts, the workers "
        "need no shared disk",
    )
    cp.add_argument(
        "--connect-timeout",
        type=_seconds,
        metavar="S",
        help="with --scheduler: seconds to wait for the scheduler to answer (default 10)",
    )
    _tls_options(cp)
    cp.add_argument("--quiet", action="store_true", help="no progress bar")
    cp.add_argument(
        "--save-trajectories",
        action="store_true",
        help="keep each flight's trajectory as DIR/trajectories/<encounter>-<avoidance>.csv (flies the scalar path)",
    )
    cp.add_argument(
        "--every", type=float, metavar="S", help="with --save-trajectories: one sample every S seconds (default: all)"
    )
    cp.add_argument("--figures", metavar="FIG_DIR", help="where to draw the figures (default: DIR/figures)")
    cp.add_argument(
        "--report",
        action="store_true",
        help="fly nothing: write the table, campaign.json and the figures of the encounters DIR holds so far "
        "(a campaign under way or stopped)",
    )
    sw = sub.add_parser(
        "sweep",
        help="one campaign per value of one key of a campaign file (resumable): sweep.json, sweep.csv, figures",
        description="Fly the campaign CONFIG once per value of KEY, each in DIR/KEY=VALUE/ (an ordinary campaign "
        "folder, resumed). Every value is checked before anything is flown. The values share the campaign's seed "
        "and encounter source, so they fly the same encounters unless KEY changes what is drawn (campaign.seed, "
        "campaign.encounters, the [encounters] keys).",
    )
    sw.add_argument("config", help="a campaign TOML file (as for 'pncag campaign')")
    sw.add_argument(
        "--param",
        metavar="KEY",
        required=True,
        help="a scalar key of the campaign file as a dotted path, in the file or left at its default "
        "(guidance.navigation_constant, guidance.safety_radius_m, simulation.dt_s, sensors.radar.range_sigma_m, ...)",
    )
    sw.add_argument(
        "--values", metavar="V1,V2,...", required=True, help="comma-separated distinct values of KEY, of its type"
    )
    sw.add_argument("--out", metavar="DIR", type=_out_dir, required=True, help="the sweep folder (resumed)")
    sw.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="worker processes of each campaign (default: all cores); not with --scheduler",
    )
    sw.add_argument(
        "--scheduler", metavar="ADDRESS", help="fly each campaign on the Dask cluster of this scheduler (as campaign)"
    )
    sw.add_argument(
        "--connect-timeout",
        type=_seconds,
        metavar="S",
        help="with --scheduler: seconds to wait for the scheduler to answer (default 10)",
    )
    _tls_options(sw)
    sw.add_argument("--quiet", action="store_true", help="no progress (values flown, progress bars)")
    sw.add_argument("--figures", metavar="FIG_DIR", help="where to draw the sweep's figures (default: DIR/figures)")
    pp = sub.add_parser("paper", help="every paper case on the point-mass model and on JSBSim: figures and a table")
    pp.add_argument(
        "--out", metavar="DIR", type=_out_dir, default="docs/paper", help="output folder (default: docs/paper)"
    )
    pp.add_argument(
        "--airframe", action="append", metavar="NAME", help="JSBSim airframe profile; repeat for several (default: f16)"
    )
    pp.add_argument(
        "--readme", metavar="FILE", help="replace the table between the paper-table markers of FILE (e.g. README.md)"
    )
    pp.add_argument("--case", action="append", metavar="NAME", help="only this paper case; repeat for several")
    pp.add_argument("--quiet", action="store_true", help="no progress bar")
    _traffic_parser(sub)
    s = sub.add_parser("scenarios", help="list the shipped scenarios, one per line, name first")
    s.add_argument("--long", action="store_true", help="add each scenario's source")
    return p


def _write_outputs(out: Path, write: Callable[[Path], None]) -> None:
    """Have ``write(folder)`` fill a temporary folder, then move it into place as ``out``.

    Nothing is left behind if ``write`` fails. If ``out`` exists, its entries of the same
    names are replaced and the others kept (:func:`pncag_fdm.outputs.runio.write_folder`).
    """
    from .outputs.runio import write_folder

    write_folder(out, write, what="--out")


def _print_summary(summary: dict) -> None:
    keys = (
        "scenario",
        "model",
        "avoidance",
        "end_reason",
        "reached_goal",
        "min_normalized_separation",
        "min_range_m",
        "min_horizontal_range_m",
        "t_cpa_s",
        "nmac",
        "max_accel_cmd_mps2",
        "mode_switches",
        "time_in_avoidance_s",
        "max_lateral_deviation_m",
        "max_vertical_deviation_m",
    )
    for k in keys:
        v = summary.get(k)
        print(f"{k:28s} {v:.6g}" if isinstance(v, float) else f"{k:28s} {v}")


def _cmd_run(args) -> int:
    from .evaluation.metrics import summarize
    from .scenarios.loader import load_scenario
    from .sim.loop import run

    spawn_key: tuple[int, ...] = ()
    if args.encounter is not None:
        from .studies.campaign import campaign_encounter

        cfg, scenario, _, spawn_key = campaign_encounter(args.scenario, args.encounter)
        args.model = args.model or cfg.model
        args.sensor = args.sensor or cfg.sensor
        args.seed = cfg.seed if args.seed is None else args.seed
    else:
        scenario = load_scenario(args.scenario)
    model_given = args.model is not None
    args.model = args.model or DEFAULT_MODEL
    args.seed = 0 if args.seed is None else args.seed
    if args.airframe and args.model != "jsbsim":
        raise PncagError(f"--airframe {args.airframe}: only the jsbsim model flies an airframe")
    if args.model == "point-mass-continuous" and args.sensor not in (None, "truth"):
        raise PncagError(f"--sensor {args.sensor}: the continuous law flies on perfect information only")
    from .sim.traffic import equipped_intruders

    flying = equipped_intruders(scenario)
    if flying:  # intruders that fly a law: a traffic run of the ownship and them, on the point mass
        key = f"{scenario.path}: key 'intruder[{flying[0]}].avoidance'"
        if model_given and args.model != "point-mass":
            raise PncagError(f"{key}: an intruder that flies a law flies on the point mass only (--model point-mass)")
        args.model = "point-mass"  # the default model of such a scenario
        if args.sensor not in (None, "truth") or args.compiled_update:
            raise PncagError(f"{key}: an intruder that flies a law flies on perfect information only, without "
                             "--compiled-update")  # fmt: skip
        from .sim.traffic import simulate_scenario

        result = simulate_scenario(scenario, args.avoidance)
        return _finish_run(args, result, summarize(result))
    how: dict = {"avoidance": args.avoidance}
    if args.compiled_update:
        if args.model != "jsbsim":
            raise PncagError(f"--compiled-update: only the jsbsim model flies it (--model {args.model})")
        from .studies.compiled.jsbsim_loop import simulate_jsbsim
        from .studies.compiled.steps import compiled_law

        how = {"law": compiled_law(scenario, args.avoidance), "flight": simulate_jsbsim}
    result = run(
        scenario,
        model=args.model,
        airframe=args.airframe,
        sensor=args.sensor,
        seed=args.seed,
        spawn_key=spawn_key,
        **how,
    )
    return _finish_run(args, result, summarize(result))


def _finish_run(args, result, summary: dict) -> int:
    """``pncag run``'s outputs: the run folder (``--out``) and the summary printed."""
    from .outputs.runio import write_run_files

    if args.out:

        def write(folder: Path) -> None:
            write_run_files(folder, result, summary)

        _write_outputs(Path(args.out), write)
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        _print_summary(summary)
    return 0


def _cmd_scenarios(args) -> int:
    from .scenarios.loader import load_scenario, shipped_scenarios

    for name in shipped_scenarios():
        sc = load_scenario(name)
        line = f"{name}\tlaw={sc.guidance.law}\tintruders={len(sc.intruders)}"
        print(line + (f"\t{sc.source}" if args.long else ""))
    return 0


def _cmd_compare(args) -> int:
    from .scenarios.loader import load_scenario
    from .studies.compare import fly_models, write_comparison

    scenario = load_scenario(args.scenario)
    flown = fly_models(scenario, airframe=args.airframe, sensor=args.sensor, seed=args.seed)
    holder = {}
    _write_outputs(Path(args.out), lambda folder: holder.update(comp=write_comparison(flown, folder)))
    comp = holder["comp"]
    for label, fig in comp["models"].items():
        print(
            f"{label:16s} min_normalized_separation {fig['min_normalized_separation']:.4f}  "
            f"min_range_m {fig['min_range_m']:.1f}  time_in_avoidance_s {fig['time_in_avoidance_s']:.1f}"
        )
    from .outputs.runio import REPORT_FILE

    print(f"report: {Path(args.out) / REPORT_FILE}")
    return 0


def _out_folder(args) -> Path:
    """The output folder of ``plot`` and ``export``: ``--out``, else the run folder."""
    out = Path(args.out or args.run_dir)
    if out.exists() and not out.is_dir():
        raise PncagError(f"{out}: --out exists and is not a folder")
    return out


def _cmd_plot(args) -> int:
    from .outputs.plotting import plot_run
    from .outputs.runio import load_run

    run = load_run(args.run_dir)
    for p in plot_run(run, _out_folder(args)):
        print(p)
    return 0


def _cmd_export(args) -> int:
    from .outputs.export import FORMATS, export_run
    from .outputs.runio import load_run

    formats = tuple(f.strip() for f in args.formats.split(",") if f.strip())
    bad = [f for f in formats if f not in FORMATS]
    if bad or not formats:
        raise PncagError(f"--formats {args.formats}: expected a comma-separated list of {', '.join(FORMATS)}")
    run = load_run(args.run_dir)
    for p in export_run(run, _out_folder(args), formats=formats, every_s=args.every):
        print(p)
    return 0


def _workers(args) -> int:
    """The local worker count of ``--workers`` (default: the CPUs), refused beside ``--scheduler``."""
    if args.scheduler is not None and args.workers is not None:
        raise PncagError("--workers: not with --scheduler (the cluster's workers fly: 'dask worker --nworkers N')")
    workers = (os.cpu_count() or 1) if args.workers is None else args.workers
    if workers < 1:
        raise PncagError(f"--workers {args.workers}: expected at least 1")
    return workers


def _cluster_logging(scheduler):
    """With ``--scheduler``: distributed's INFO lines (connections, plugins) kept off the output."""
    if scheduler is None:
        return contextlib.nullcontext()
    try:
        from .studies.cluster import quiet_logging
    except ImportError as exc:
        raise PncagError(f"--scheduler: needs the 'cluster' extra (pip install 'pncag_fdm[cluster]'): {exc}") from None
    return quiet_logging()


def _security(args):
    """With ``--scheduler``: the client's ``distributed.Security`` of ``--tls-*`` over the Dask configuration.

    ``None`` when no ``--tls-*`` option is given (the configuration's, built on connecting); each is
    refused without ``--scheduler``, and a file that cannot be read is a one-line :class:`PncagError`.
    """
    given = [o for o, v in (("--tls-ca-file", args.tls_ca_file), ("--tls-cert", args.tls_cert),
                            ("--tls-key", args.tls_key)) if v is not None]  # fmt: skip
    if not given:
        return None
    if args.scheduler is None:
        raise PncagError(f"{given[0]}: only with --scheduler (a tls:// Dask scheduler)")
    try:
        from .studies.cluster import security_from
    except ImportError as exc:
        raise PncagError(f"{given[0]}: needs the 'cluster' extra (pip install 'pncag_fdm[cluster]'): {exc}") from None
    return security_from(args.tls_ca_file, args.tls_cert, args.tls_key)


def _cmd_campaign(args) -> int:
    from .studies.campaign import load_campaign, run_campaign

    if args.connect_timeout is not None and args.scheduler is None:
        raise PncagError("--connect-timeout: only with --scheduler")
    workers = _workers(args)
    if args.every is not None and not (math.isfinite(args.every) and args.every > 0.0):
        raise PncagError(f"--every {args.every}: expected a positive number of seconds")
    if args.every is not None and not args.save_trajectories:
        raise PncagError("--every: only with --save-trajectories")
    security = _security(args)
    cfg = load_campaign(args.config)
    if args.report:
        from .studies.campaign import campaign_table, report_campaign

        flying = [f"--{name}" for name in ("workers", "scheduler", "every") if getattr(args, name) is not None]
        flying += ["--save-trajectories"] if args.save_trajectories else []
        if flying:
            raise PncagError(f"--report flies nothing: not with {', '.join(flying)}")
        stats = report_campaign(cfg, args.out, figures=args.figures)
        print(f"campaign {cfg.name}: {stats['encounters']} of {cfg.encounters} encounters flown so far")
        print(campaign_table(stats), end="")
        return 0
    with _cluster_logging(args.scheduler):
        stats = run_campaign(
            cfg,
            args.out,
            workers=workers,
            progress=not args.quiet,
            save_trajectories=args.save_trajectories,
            every_s=args.every,
            figures=args.figures,
            scheduler=args.scheduler,
            connect_timeout_s=10.0 if args.connect_timeout is None else args.connect_timeout,
            security=security,
        )
    from .studies.campaign import campaign_table

    drawn = stats.get("draws", {})
    print(
        f"campaign {cfg.name}: {stats['encounters']} encounters, {stats['failed']} with a failed flight, "
        f"{stats.get('rejected', 0)} rejected, {drawn.get('redrawn', 0)} redrawn"
    )
    print(campaign_table(stats), end="")
    for law, e in stats["avoidance"].items():
        for w in e.get("warnings", []):
            print(f"  warning: {law}: {w}")
    return 0


def _cmd_sweep(args) -> int:
    from .studies.sweep import plan_sweep, run_sweep, sweep_table

    if args.connect_timeout is not None and args.scheduler is None:
        raise PncagError("--connect-timeout: only with --scheduler")
    workers = _workers(args)
    security = _security(args)
    plan = plan_sweep(args.config, args.param, args.values, args.out)
    with _cluster_logging(args.scheduler):
        result = run_sweep(
            plan,
            args.out,
            workers=workers,
            progress=not args.quiet,
            figures=args.figures,
            scheduler=args.scheduler,
            echo=None if args.quiet else (lambda line: print(line, file=sys.stderr, flush=True)),
            security=security,
            connect_timeout_s=10.0 if args.connect_timeout is None else args.connect_timeout,
        )
    print(f"sweep of {plan.key} over {len(plan.values)} values: {Path(args.out) / 'sweep.json'}, sweep.csv")
    for line in sweep_table(result["rows"]):
        print(line)
    if result["figures"] is None:
        print("note: matplotlib is not installed (the 'plot' or 'campaign' extra): no figure drawn")
    for p in result["figures"] or []:
        print(p)
    return 0


def _cmd_paper(args) -> int:
    from .studies.paper import reproduce_paper

    reproduce_paper(
        Path(args.out),
        airframes=tuple(args.airframe or ("f16",)),
        readme=Path(args.readme) if args.readme else None,
        progress=not args.quiet,
        write_outputs=_write_outputs,
        cases=tuple(args.case) if args.case else None,
    )
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit status."""
    args = _parser().parse_args(argv)
    try:
        commands = {
            "run": _cmd_run,
            "compare": _cmd_compare,
            "plot": _cmd_plot,
            "export": _cmd_export,
            "paper": _cmd_paper,
            "campaign": _cmd_campaign,
            "sweep": _cmd_sweep,
            "traffic": _cmd_traffic,
            "scenarios": _cmd_scenarios,
        }
        return commands[args.command](args)
    except PncagError as exc:
        print(f"pncag: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
