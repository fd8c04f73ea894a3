"""The campaign row: every column a campaign writes, declared once with its kind and its missing value.

A campaign stores one row per flight (:mod:`pncag_fdm.studies.campaign`): the encounter's identity and draw,
then :func:`pncag_fdm.evaluation.metrics.summary_row` of the flight. Every row of a campaign, a flown one, a
flight that failed (``error``) or an encounter whose draws could not start (``rejected``), is a row of
one table whose columns are those of :func:`campaign_columns`: the part writer fills what a row lacks
with its column's missing value, the reader checks that a part has exactly these columns and types,
and the statistics read them. A key that no column declares is an error (a figure added to the
metrics must be declared here), never a silently dropped or mistyped column.

Kinds and their missing values:

========= ================== ==============================================================
kind      Arrow type          missing
========= ================== ==============================================================
``bool``  ``bool``            null (read back as ``None``): a nullable boolean
``int``   ``int64``           null (``None``)
``float`` ``float64``         NaN
``str``   ``string``          ``""``
========= ================== ==============================================================
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["Column", "RowSchema", "campaign_columns"]

KINDS = ("bool", "int", "float", "str")


@dataclass(frozen=True)
class Column:
    """One column of a campaign row."""

    name: str
    kind: str  #: one of :data:`KINDS`
    doc: str

    @property
    def missing(self):
        """The value of a row that lacks this column."""
        return {"bool": None, "int": None, "float": math.nan, "str": ""}[self.kind]


def _cols(kind: str, *pairs: tuple[str, str]) -> tuple[Column, ...]:
    return tuple(Column(name, kind, doc) for name, doc in pairs)


#: the encounter's identity and the flight's bookkeeping, first in every row
IDENTITY = (
    Column("encounter", "int", "encounter index i (its draws come from SeedSequence(seed, spawn_key=(i,)))"),
    Column("avoidance", "str", "the avoidance law flown (none, pncag, mvp)"),
    Column("model", "str", "the ownship model (point-mass, jsbsim)"),
    Column("seed", "int", "the campaign's seed"),
    Column("weight", "float", "the encounter's importance weight (1 outside the encounter model)"),
    Column("draw", "int", "which draw of the encounter was flown: 0 the first, k the k-th redraw"),
    Column("rejected", "bool", "no draw of the encounter could start: the row holds no flight (error says why)"),
    Column("error", "str", "why the flight has no figures (empty when it flew)"),
    Column(
        "engine",
        "str",
        "what flew it: compiled (pncag_fdm.studies.compiled), scalar (pncag_fdm.sim.loop) or "
        "compiled-update (JSBSim, the law's update compiled: pncag_fdm.studies.compiled.jsbsim_loop)",
    ),
)

#: the well-clear definitions' names (pncag_fdm.evaluation.metrics.WELL_CLEAR)
WELL_CLEAR_NAMES = ("do365", "f3442")


def _well_clear(prefix: str, whose: str) -> tuple[Column, ...]:
    out = []
    for name in WELL_CLEAR_NAMES:
        out += [
            Column(f"{prefix}lowc_{name}", "bool", f"well clear ({name}) lost {whose} at some sample"),
            Column(f"{prefix}t_first_lowc_{name}_s", "float", f"first time well clear ({name}) was lost {whose}, s"),
            Column(f"{prefix}time_in_lowc_{name}_s", "float", f"time spent with well clear ({name}) lost {whose}, s"),
        ]
    return tuple(out)


#: the flight's figures: :func:`pncag_fdm.evaluation.metrics.summarize`, flattened
#: (:func:`~pncag_fdm.evaluation.metrics.flatten_summary`)
SUMMARY = (
    *_cols("str", ("scenario", "the flight's scenario name"), ("law", "the PNCAG law's dimension (2d, 3d)")),
    *_cols(
        "float",
        ("safety_radius_m", "the safety region's radius R_p, m"),
        ("safety_half_height_m", "the safety region's half height R_h, m"),
        ("origin_lat_deg", "the local frame's origin, latitude, deg"),
        ("origin_lon_deg", "the local frame's origin, longitude, deg"),
        ("goal_m_x", "the ownship's goal, east, m"),
        ("goal_m_y", "the ownship's goal, north, m"),
        ("goal_m_z", "the ownship's goal, up, m"),
        ("start_m_x", "the ownship's start, east, m"),
        ("start_m_y", "the ownship's start, north, m"),
        ("start_m_z", "the ownship's start, up, m"),
    ),
    Column("end_reason", "str", "why the flight ended (pncag_fdm.sim.result.END_REASONS)"),
    Column("flight_time_s", "float", "time flown, s"),
    Column("reached_goal", "bool", "the flight ended at its goal"),
    *_cols(
        "float",
        ("goal_miss_m", "distance from the goal at the end, m"),
        ("min_range_m", "minimum range to any intruder, m"),
        ("min_horizontal_range_m", "minimum horizontal range to any intruder, m"),
        ("min_normalized_separation", "minimum normalized separation (1: the safety region's boundary)"),
        ("t_cpa_s", "time of the closest approach, s"),
        ("hmd_m", "horizontal separation at the closest approach, m"),
        ("vmd_m", "vertical separation at the closest approach, m"),
    ),
    Column("nmac", "bool", "a near mid-air collision (500 ft horizontally and 100 ft vertically at once)"),
    *_cols(
        "float",
        ("max_accel_cmd_mps2", "peak commanded acceleration, m/s^2"),
        ("max_accel_cmd_avoidance_mps2", "peak commanded acceleration in avoidance, m/s^2"),
    ),
    Column("mode_switches", "int", "number of mode switches of the law"),
    *_cols(
        "float",
        ("time_in_avoidance_s", "time in the avoidance mode, s"),
        ("time_avoiding_horizontally_s", "time avoiding in the horizontal plane, s"),
        ("time_avoiding_vertically_s", "time avoiding in the vertical plane, s"),
        ("max_lateral_deviation_m", "largest lateral deviation from the straight course, m"),
        ("max_vertical_deviation_m", "largest vertical deviation from the straight profile, m"),
        ("path_length_m", "length of the path flown, m"),
        ("goal_delay_s", "time lost behind the straight flight to the goal, s"),
    ),
    Column("n_intruders", "int", "number of intruders"),
    *_well_clear("", "to any intruder"),
    Column("information", "str", "what the law knew of the intruders (truth, radar, adsb, radar+adsb)"),
    Column("spawn_key", "str", "the run's spawn key, its integers joined by ';'"),
    Column("airframe", "str", "the JSBSim airframe profile (empty on the point mass)"),
)


def _intruder(i: int) -> tuple[Column, ...]:
    p = f"int{i}_"
    return (
        Column(p + "name", "str", f"intruder {i}'s name"),
        *_cols(
            "float",
            (p + "track_position_error_at_cpa_m", f"intruder {i}: track position error at the closest approach, m"),
            (p + "track_velocity_error_at_cpa_mps", f"intruder {i}: track velocity error at the closest approach, m/s"),
            (p + "min_range_m", f"intruder {i}: minimum range, m"),
            (p + "t_cpa_s", f"intruder {i}: time of the closest approach, s"),
            (p + "min_horizontal_range_m", f"intruder {i}: minimum horizontal range, m"),
            (p + "vertical_separation_at_cpa_m", f"intruder {i}: vertical separation at the closest approach, m"),
            (p + "hmd_m", f"intruder {i}: horizontal separation at the closest approach, m"),
            (p + "vmd_m", f"intruder {i}: vertical separation at the closest approach, m"),
            (p + "min_normalized_separation", f"intruder {i}: minimum normalized separation"),
            (p + "t_min_normalized_separation_s", f"intruder {i}: time of the minimum normalized separation, s"),
            (p + "time_as_threat_s", f"intruder {i}: time as the law's threat, s"),
        ),
        Column(p + "tracks", "str", f"intruder {i}: the track slots associated with it, joined by ';'"),
        *_cols(
            "float",
            (p + "first_track_time_s", f"intruder {i}: first time it was tracked, s"),
            (p + "time_tracked_s", f"intruder {i}: time tracked, s"),
            (p + "time_to_cpa_at_first_track_s", f"intruder {i}: time to the closest approach at the first track, s"),
            (
                p + "time_to_cpa_at_first_avoidance_s",
                f"intruder {i}: time to the closest approach at the first avoidance (alerting time), s",
            ),
        ),
        Column(p + "nmac", "bool", f"intruder {i}: a near mid-air collision"),
        *_well_clear(p, f"to intruder {i}"),
    )


#: the encounter model's draws (pncag_fdm.encounters.pairing), under the names the rows give them
MODEL_DRAWN = _cols(
    "float",
    ("drawn_hmd_m", "drawn horizontal miss distance, m"),
    ("drawn_vmd_m", "drawn vertical miss distance, m"),
    ("drawn_t_cpa_s", "drawn time of the closest approach, s"),
    ("intruder_heading_at_cpa_deg", "the intruder's heading at the closest approach, deg"),
    ("intruder_initial_speed_mps", "the intruder's initial speed, m/s"),
    ("intruder_initial_altitude_m", "the intruder's initial altitude, m"),
    ("intruder_vertical_rate_mps", "the intruder's vertical rate, m/s"),
    ("intruder_turn_rate_deg_s", "the intruder's turn rate, deg/s"),
)


def drawn_columns(source: str, names=()) -> tuple[Column, ...]:
    """The drawn values of an encounter source: ``mit-ll-uncor``, ``parametric`` or ``csv`` (its ``names``)."""
    if source == "mit-ll-uncor":
        return MODEL_DRAWN
    if source == "parametric":
        from ..encounters.parametric import PARAMETERS

        return tuple(Column(f"drawn_{k}", "float", f"the drawn {k} (encounters.parametric)") for k in PARAMETERS)
    if source == "csv":
        return tuple(Column(f"drawn_{k}", "float", f"the encounter file's column {k}") for k in names)
    raise ValueError(f"unknown encounter source {source!r}")


class RowSchema:
    """The columns of one campaign's rows, in order, and what to do with a row."""

    def __init__(self, columns: tuple[Column, ...]):
        names = [c.name for c in columns]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"columns declared twice: {', '.join(dup)}")
        if any(c.kind not in KINDS for c in columns):
            raise ValueError("a column of an unknown kind")
        self.columns = columns
        self.by_name = {c.name: c for c in columns}

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self.by_name)

    def arrow(self):
        """The schema as a ``pyarrow.Schema`` (every field nullable)."""
        import pyarrow as pa

        types = {"bool": pa.bool_(), "int": pa.int64(), "float": pa.float64(), "str": pa.string()}
        return pa.schema([pa.field(c.name, types[c.kind]) for c in self.columns])

    def complete(self, row: dict) -> dict:
        """``row`` with every column, in order: its values cast to their kinds, the missing ones filled.

        A key no column declares, or a value that is not of its column's kind, raises ``ValueError``.
        """
        extra = [k for k in row if k not in self.by_name]
        if extra:
            raise ValueError(f"campaign row keys not declared in pncag_fdm.evaluation.rows: {', '.join(sorted(extra))}")
        return {c.name: _cast(c, row.get(c.name)) for c in self.columns}

    def table(self, rows: list[dict]):
        """``rows`` as one ``pyarrow.Table`` of this schema (each row completed)."""
        import pyarrow as pa

        return pa.Table.from_pylist([self.complete(r) for r in rows], schema=self.arrow())


def _cast(col: Column, value):
    if value is None or (col.kind != "float" and isinstance(value, float) and math.isnan(value)):
        return col.missing
    k = col.kind
    if k == "str":
        if not isinstance(value, str):
            raise ValueError(f"column {col.name}: expected text, got {value!r}")
        return value
    if k == "bool":
        if not isinstance(value, bool | int) or value not in (0, 1):
            raise ValueError(f"column {col.name}: expected true or false, got {value!r}")
        return bool(value)
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(f"column {col.name}: expected a number, got {value!r}")
    if k == "int":
        if value != int(value):
            raise ValueError(f"column {col.name}: expected a whole number, got {value!r}")
        return int(value)
    return float(value)


def campaign_columns(source: str, drawn_names=(), n_intruders: int = 1) -> RowSchema:
    """The schema of a campaign's rows: identity, the source's draws, the flight's figures, each intruder's."""
    per_intruder = tuple(c for i in range(n_intruders) for c in _intruder(i))
    return RowSchema((*IDENTITY, *drawn_columns(source, drawn_names), *SUMMARY, *per_intruder))
