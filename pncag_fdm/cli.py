"""Command-line interface: ``pncag`` (also ``python -m pncag_fdm``).

The CLI only parses arguments and calls the library. A user's mistake (a bad
scenario, an unknown name, an output folder that cannot be written) is reported as
one line on standard error with exit status 2, and leaves no output behind.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import tempfile
from pathlib import Path

from .errors import PncagError

MODELS = ("point-mass", "point-mass-continuous", "jsbsim")
DEFAULT_MODEL = "jsbsim"


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit 2
        self.exit(2, f"{self.prog}: error: {message}\n")


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="pncag", description="PN-based collision avoidance (PNCAG) encounters.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    r = sub.add_parser("run", help="fly one encounter and report its figures")
    r.add_argument("scenario", help="a shipped scenario name (see 'pncag scenarios') or a TOML file")
    r.add_argument("--model", choices=MODELS, default=DEFAULT_MODEL,
                   help=f"ownship model (default: {DEFAULT_MODEL})")
    r.add_argument("--airframe", metavar="NAME",
                   help="JSBSim airframe profile (a file aircraft/NAME.toml; default: the scenario's, f16)")
    r.add_argument("--out", metavar="DIR", help="write DIR/summary.json and DIR/trajectory.csv")
    r.add_argument("--json", action="store_true", help="print the whole summary as JSON")
    s = sub.add_parser("scenarios", help="list the shipped scenarios, one per line, name first")
    s.add_argument("--long", action="store_true", help="add each scenario's source")
    return p


def _write_outputs(out: Path, files: dict[str, callable]) -> None:
    """Write every file into ``out`` all at once: into a temporary folder first, then moved."""
    out = out.resolve()
    parent = out.parent
    if out.exists() and not out.is_dir():
        raise PncagError(f"{out}: --out exists and is not a folder")
    try:
        parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=parent))
        umask = os.umask(0)
        os.umask(umask)
        tmp.chmod(0o777 & ~umask)  # mkdtemp makes it private; the output folder is an ordinary one
    except OSError as exc:
        raise PncagError(f"{out}: cannot create the output folder: {exc.strerror}") from None
    try:
        for name, write in files.items():
            write(tmp / name)
        if not out.exists():
            os.replace(tmp, out)
        else:
            for name in files:
                os.replace(tmp / name, out / name)
    except OSError as exc:
        raise PncagError(f"{out}: cannot write the output: {exc.strerror}") from None
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)


def _print_summary(summary: dict) -> None:
    keys = ("scenario", "model", "end_reason", "reached_goal", "min_normalized_separation", "min_range_m",
            "min_horizontal_range_m", "t_cpa_s", "max_accel_cmd_mps2", "mode_switches", "time_in_avoidance_s",
            "max_lateral_deviation_m", "max_vertical_deviation_m")
    for k in keys:
        v = summary.get(k)
        print(f"{k:28s} {v:.6g}" if isinstance(v, float) else f"{k:28s} {v}")


def _cmd_run(args) -> int:
    from .metrics import summarize
    from .scenarios.loader import load_scenario
    from .simulation import run

    scenario = load_scenario(args.scenario)
    if args.airframe and args.model != "jsbsim":
        raise PncagError(f"--airframe {args.airframe}: only the jsbsim model flies an airframe")
    result = run(scenario, model=args.model, airframe=args.airframe) if args.model == "jsbsim" else run(
        scenario, model=args.model)
    summary = summarize(result)
    if args.out:
        def write_json(path):
            path.write_text(json.dumps(summary, indent=2) + "\n")

        _write_outputs(Path(args.out), {"summary.json": write_json, "trajectory.csv": result.to_csv})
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


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit status."""
    args = _parser().parse_args(argv)
    try:
        if args.command == "run":
            return _cmd_run(args)
        return _cmd_scenarios(args)
    except PncagError as exc:
        print(f"pncag: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
