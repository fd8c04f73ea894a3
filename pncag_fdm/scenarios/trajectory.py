"""Trajectory intruders from CSV files: a table of times and positions (and optionally velocities).

The file form, one header line then one row per time, comma-separated:

* ``t_s,x_m,y_m,z_m``: times and ENU positions in the scenario's local frame (``z`` the geodetic
  height), optionally followed by ``vx_mps,vy_mps,vz_mps`` (ENU velocities);
* or ``t_s,lat_deg,lon_deg,alt_m``: geodetic latitude, longitude and height, converted to the
  scenario's local frame.

Times in seconds from the start of the run, strictly increasing; at least two rows; every
value finite. Lines starting with ``#`` and blank lines are skipped. A mistake is a
:class:`~pncag_fdm.core.errors.ScenarioError` naming the CSV file, the scenario key and the line.
"""

from __future__ import annotations

import math
from pathlib import Path

from ..core.errors import ScenarioError
from ..core.limits import MAX_MAGNITUDE
from .intruders import TrajectoryIntruder

ENU_COLUMNS = ("t_s", "x_m", "y_m", "z_m")
VELOCITY_COLUMNS = ("vx_mps", "vy_mps", "vz_mps")
GEODETIC_COLUMNS = ("t_s", "lat_deg", "lon_deg", "alt_m")
HEADERS = (ENU_COLUMNS, ENU_COLUMNS + VELOCITY_COLUMNS, GEODETIC_COLUMNS)


def load_trajectory_csv(
    path: Path, *, key: str, name: str, cooperative: bool, origin_lat_deg: float, origin_lon_deg: float
) -> TrajectoryIntruder:
    """Read ``path`` (named by the scenario key ``key``) as a :class:`TrajectoryIntruder`."""
    where = f"{path}: key '{key}'"
    try:
        text = path.read_bytes().decode("utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"{where}: cannot read the trajectory file: {exc}") from None
    lines = [(n, line.strip()) for n, line in enumerate(text.splitlines(), 1)]
    lines = [(n, line) for n, line in lines if line and not line.startswith("#")]
    if not lines:
        raise ScenarioError(f"{where}: the trajectory file is empty: expected a header and rows")
    header = tuple(c.strip() for c in lines[0][1].split(","))
    if header not in HEADERS:
        expected = " or ".join(",".join(h) for h in HEADERS)
        raise ScenarioError(f"{where}: line {lines[0][0]}: expected the header {expected}, got {lines[0][1]!r}")
    rows = []
    for n, line in lines[1:]:
        cells = line.split(",")
        if len(cells) != len(header):
            raise ScenarioError(f"{where}: line {n}: expected {len(header)} values, got {len(cells)}")
        try:
            values = [float(c) for c in cells]
        except ValueError:
            raise ScenarioError(f"{where}: line {n}: expected numbers, got {line!r}") from None
        if not all(math.isfinite(v) and abs(v) <= MAX_MAGNITUDE for v in values):
            raise ScenarioError(f"{where}: line {n}: expected finite numbers of magnitude at most {MAX_MAGNITUDE:g}")
        if rows and not values[0] > rows[-1][1][0]:
            raise ScenarioError(f"{where}: line {n}: expected times increasing strictly, got {values[0]!r} after "
                                f"{rows[-1][1][0]!r}")  # fmt: skip
        rows.append((n, values))
    if len(rows) < 2:
        raise ScenarioError(f"{where}: expected at least two rows of times and positions, got {len(rows)}")
    times = tuple(v[0] for _, v in rows)
    if header == GEODETIC_COLUMNS:
        from ..core.geodesy import LocalFrame

        for n, v in rows:
            if not -90.0 <= v[1] <= 90.0:
                raise ScenarioError(f"{where}: line {n}: expected a latitude in [-90, 90], got {v[1]!r}")
        frame = LocalFrame(origin_lat_deg, origin_lon_deg)
        positions = tuple(
            tuple(float(c) for c in frame.to_local(math.radians(v[1]), math.radians(v[2]), v[3])) for _, v in rows
        )
        velocities = None
    else:
        positions = tuple((v[1], v[2], v[3]) for _, v in rows)
        velocities = tuple((v[4], v[5], v[6]) for _, v in rows) if len(header) == 7 else None
    return TrajectoryIntruder(name, times, positions, velocities, cooperative)
