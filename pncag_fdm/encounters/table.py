"""Encounters from a CSV file made elsewhere: one row per encounter, initial states or an intruder trajectory.

The file, comma-separated, one header line, then one row per encounter (``#`` lines and blank lines
skipped); encounter ``i`` of the campaign is the ``i``-th row. Units as the column names say; ENU
positions in the campaign's local frame; headings in degrees clockwise from north.

Required: ``own_x_m, own_y_m, own_z_m, own_speed_mps, own_heading_deg``, and either the intruder's
initial state ``intruder_x_m, intruder_y_m, intruder_z_m, intruder_speed_mps, intruder_heading_deg``
(straight, or turning with ``intruder_turn_rate_deg_s``) or ``intruder_trajectory``: a trajectory CSV
(:mod:`pncag_fdm.scenarios.trajectory`: ``t_s,x_m,y_m,z_m[,vx_mps,vy_mps,vz_mps]`` or geodetic), its
path relative to this file.

Optional: ``weight`` (importance weight, default 1), ``duration_s`` (default the campaign's
``[simulation] duration_s``, else 180 s), ``intruder_flight_path_deg`` (0), ``intruder_turn_rate_deg_s``
(0), ``own_goal_x_m, own_goal_y_m, own_goal_z_m`` (default: straight ahead at the ownship's altitude,
as far as it flies in the encounter and 120 s more). Every other column is kept as a drawn value. Each
row's numbers are recorded in the campaign's rows as ``drawn_<column>``.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping
from pathlib import Path

from ..core.errors import ScenarioError

__all__ = ["load_encounter_table", "table_encounter"]

OWN = ("own_x_m", "own_y_m", "own_z_m", "own_speed_mps", "own_heading_deg")
INTRUDER = ("intruder_x_m", "intruder_y_m", "intruder_z_m", "intruder_speed_mps", "intruder_heading_deg")
OPTIONAL = (
    "weight", "duration_s", "intruder_flight_path_deg", "intruder_turn_rate_deg_s",
    "own_goal_x_m", "own_goal_y_m", "own_goal_z_m",
)  # fmt: skip
TRAJECTORY = "intruder_trajectory"


def load_encounter_table(path: str | Path, *, key: str) -> list[dict]:
    """Read and check the whole file (named by the campaign key ``key``); one-line errors name file, line, column."""
    path = Path(path)
    where = f"{path}: key '{key}'"
    try:
        text = path.read_bytes().decode("utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"{where}: cannot read the encounter file: {exc}") from None
    lines = [(n, s) for n, s in enumerate(text.splitlines(), 1) if s.strip() and not s.lstrip().startswith("#")]
    if not lines:
        raise ScenarioError(f"{where}: the file has no header line")
    header = [h.strip() for h in next(csv.reader([lines[0][1]]))]
    missing = [c for c in OWN if c not in header]
    if not missing and TRAJECTORY not in header:
        missing = [c for c in INTRUDER if c not in header]
    if missing:
        raise ScenarioError(f"{where}: line {lines[0][0]}: missing column '{missing[0]}'")
    if len(set(header)) != len(header):
        raise ScenarioError(f"{where}: line {lines[0][0]}: a column is named twice")
    rows = []
    for n, line in lines[1:]:
        cells = [c.strip() for c in next(csv.reader([line]))]
        if len(cells) != len(header):
            raise ScenarioError(f"{where}: line {n}: expected {len(header)} values, got {len(cells)}")
        row: dict = {}
        for name, cell in zip(header, cells, strict=True):
            if name == TRAJECTORY:
                if not cell:
                    if not all(c in header for c in INTRUDER):
                        raise ScenarioError(f"{where}: line {n}: column '{name}': expected a file name")
                    row[name] = None
                    continue
                p = Path(cell)
                row[name] = str(p if p.is_absolute() else (path.parent / p).resolve())
                continue
            if cell == "" and (name in OPTIONAL or (name in INTRUDER and row.get(TRAJECTORY))):
                continue
            try:
                value = float(cell)
            except ValueError:
                raise ScenarioError(f"{where}: line {n}: column '{name}': expected a number, got {cell!r}") from None
            if not math.isfinite(value):
                raise ScenarioError(f"{where}: line {n}: column '{name}': expected a finite number, got {cell!r}")
            row[name] = value
        if row.get("own_speed_mps", 1.0) <= 0.0:
            raise ScenarioError(f"{where}: line {n}: column 'own_speed_mps': expected a positive speed")
        if row.get("weight", 1.0) <= 0.0:
            raise ScenarioError(f"{where}: line {n}: column 'weight': expected a positive weight")
        if row.get("duration_s", 1.0) <= 0.0:
            raise ScenarioError(f"{where}: line {n}: column 'duration_s': expected a positive duration")
        row["_line"] = n
        rows.append(row)
    if not rows:
        raise ScenarioError(f"{where}: the file has no encounter rows")
    return rows


def table_encounter(row: Mapping, template: Mapping, *, name: str) -> tuple[dict, dict]:
    """Encounter ``row`` as a scenario mapping (``template``'s tables, its ownship, its intruder) and its draws."""
    mapping = {k: (dict(v) if isinstance(v, Mapping) else v) for k, v in template.items()}
    mapping["name"] = name
    mapping.setdefault("source", "pncag_fdm.encounters.table (CSV row)")
    sim = dict(mapping.get("simulation", {}))
    duration = row.get("duration_s", sim.get("duration_s", 180.0))
    sim["duration_s"] = duration
    mapping["simulation"] = sim
    x, y, z = row["own_x_m"], row["own_y_m"], row["own_z_m"]
    v, hdg = row["own_speed_mps"], math.radians(row["own_heading_deg"])
    ahead = v * (duration + 120.0)
    goal = [
        row.get("own_goal_x_m", x + ahead * math.sin(hdg)),
        row.get("own_goal_y_m", y + ahead * math.cos(hdg)),
        row.get("own_goal_z_m", z),
    ]
    own = dict(mapping.get("ownship", {}))
    own.update(position_m=[x, y, z], speed_mps=v, heading_deg=row["own_heading_deg"], goal_m=goal)
    mapping["ownship"] = own
    if row.get(TRAJECTORY):
        intruder = {"name": "intruder", "trajectory_csv": row[TRAJECTORY]}
    else:
        intruder = {
            "name": "intruder",
            "position_m": [row["intruder_x_m"], row["intruder_y_m"], row["intruder_z_m"]],
            "speed_mps": row["intruder_speed_mps"],
            "heading_deg": row["intruder_heading_deg"],
            "flight_path_deg": row.get("intruder_flight_path_deg", 0.0),
            "turn_rate_deg_s": row.get("intruder_turn_rate_deg_s", 0.0),
        }
    mapping["intruder"] = [intruder]
    drawn = {f"drawn_{k}": val for k, val in row.items() if isinstance(val, float) and k != "weight"}
    return mapping, {"weight": row.get("weight", 1.0), **drawn}
