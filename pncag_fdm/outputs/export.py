"""Replay exports of a finished run: Tacview ACMI, KML for Google Earth, geodetic CSV / Parquet.

Positions are converted from the local frame to geodetic coordinates with the
scenario's :class:`~pncag_fdm.core.geodesy.LocalFrame` (aeqd projection about
``origin_lat_deg``, ``origin_lon_deg`` from the summary; z is the WGS84 ellipsoidal
height and is written unchanged as the altitude: no geoid model is applied, so
viewers that expect height above mean sea level show the tracks offset by the local
geoid undulation, the same for every aircraft). Exports consume a
:class:`~pncag_fdm.outputs.runio.RunData`; they never run a simulation.

Tacview ACMI 2.2 (text)
    Sources: Tacview, "Technical Reference - ACMI flight recordings 2.2",
    https://www.tacview.net/documentation/acmi/ (header lines ``FileType=text/acmi/tacview``
    and ``FileVersion=2.2``; global object ``0`` with ``ReferenceTime``,
    ``ReferenceLongitude``/``ReferenceLatitude``; ``#t`` time frames in seconds after
    ``ReferenceTime``; object lines ``id,T=lon|lat|alt|roll|pitch|yaw,...`` with
    hexadecimal ids, longitude and latitude in degrees relative to the reference
    point, altitude in m, angles in degrees, yaw the true heading; ``Type`` tags such
    as ``Air+FixedWing`` and ``Navaid+Waypoint``; commas inside a value escaped with a
    backslash; ``0,Event=Message|id|text``). The list of numeric object properties
    (``Radius``, ``Height``, ``EngagementRange``, ``VerticalEngagementRange``) was
    checked against the property table of the ``tacview`` Rust crate
    (https://docs.rs/tacview, ``record::Property``) and the OpenACMI wiki's
    "ACMI file format" page (https://github.com/Spearhead2/OpenACMI/wiki/ACMI-file-format).

    Objects: the ownship (id ``1``, blue), each intruder ``i`` (id ``0x100 + i``, red),
    and each intruder's safety cylinder as a marker object (id ``0x200 + i``,
    ``Type=Navaid+Waypoint``, orange) that follows the intruder, carrying the cylinder's
    dimensions as ``Radius=R_p`` and ``Height=2 R_h`` (m; 2D law: ``Height`` omitted),
    and the same figures as ``EngagementRange=R_p`` and ``VerticalEngagementRange=R_h``,
    the properties Tacview draws threat rings from. Mode changes of the law become
    ``Message`` events.

    Attitude: from the ``phi_rad``, ``theta_rad``, ``psi_rad`` columns when the run has
    them (a JSBSim run), else from the velocity (heading and flight-path angle, roll 0).
    Our ``psi`` is the grid angle from east, counter-clockwise; Tacview's yaw is the true
    heading, so the heading is ``90 deg - psi`` corrected for the projection's grid
    convergence (the forward azimuth on the ellipsoid of a 1 m step along ``psi``).

KML (Google Earth)
    A ``Document`` with one ``Placemark``/``LineString`` per aircraft
    (``altitudeMode`` ``absolute``, ``lon,lat,alt`` tuples) and ``Point`` placemarks for
    the start and the goal (OGC KML 2.2, https://developers.google.com/kml/documentation).

Geodetic table (CSV, Parquet)
    Columns ``t_s``, then ``own_lat_deg``, ``own_lon_deg``, ``own_alt_m`` and the same for
    each intruder with prefix ``int{i}_``. Parquet needs ``pyarrow``; without it a
    :class:`~pncag_fdm.core.errors.PncagError` says so.

Decimation: ``every_s`` keeps the first sample at or after each multiple of
``every_s`` (and always the last sample); ``None``, or a spacing no larger than the
closest two samples', keeps every sample.

:func:`export_run` writes its files to a temporary folder next to the output folder and
moves them into it only when every format is written: a failure leaves nothing behind.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from pathlib import Path
from xml.sax.saxutils import escape

import numpy as np
from pyproj import Geod

from ..core.errors import PncagError
from ..core.geodesy import LocalFrame
from ..core.version import __version__
from .runio import RunData, write_folder

FORMATS = ("acmi", "kml", "csv", "parquet")
#: File written for each format by :func:`export_run`.
FILE_NAMES = {"acmi": "replay.acmi", "kml": "tracks.kml", "csv": "geodetic.csv", "parquet": "geodetic.parquet"}
#: Default ACMI sampling interval, s (Tacview interpolates between frames).
ACMI_EVERY_S = 0.1
#: Fixed reference time of the replay (the runs carry no date).
DEFAULT_REFERENCE_TIME = "2009-01-01T00:00:00Z"

OWN_ID = 0x1
INTRUDER_ID0 = 0x100
MARKER_ID0 = 0x200

_GEOD = Geod(ellps="WGS84")
_DEG_FMT = "{:.10f}"  # 1e-10 deg is about 0.01 mm
_ALT_FMT = "{:.4f}"


# ---------------------------------------------------------------------- sampling and geometry
def decimate_indices(t_s: np.ndarray, every_s: float | None) -> np.ndarray:
    """Indices of the samples kept at a spacing of ``every_s``.

    Parameters
    ----------
    t_s:
        Sample times, s, strictly increasing.
    every_s:
        Spacing, s, finite and positive; ``None``, or a spacing no larger than the
        closest two samples', keeps every sample.

    Returns
    -------
    numpy.ndarray
        Sorted indices: the first sample at or after each multiple of ``every_s``
        counted from the first sample, and the last sample.
    """
    n = len(t_s)
    if every_s is None:
        return np.arange(n)
    valid = isinstance(every_s, (int, float)) and not isinstance(every_s, bool)
    if not (valid and every_s > 0 and math.isfinite(every_s)):
        raise PncagError(f"every_s must be a finite positive number of seconds or None, got {every_s!r}")
    t_s = np.asarray(t_s, dtype=float)
    if n < 2 or every_s <= float(np.min(np.diff(t_s))):
        return np.arange(n)  # no two samples share an interval
    # a small tolerance keeps samples that sit on a multiple up to roundoff
    with np.errstate(over="ignore", invalid="ignore"):
        slot = np.floor((t_s - t_s[0]) / every_s + 1e-9)
    keep = np.flatnonzero(np.r_[True, np.diff(slot) > 0])
    if keep[-1] != n - 1:
        keep = np.r_[keep, n - 1]
    return keep


def _frame(run: RunData) -> LocalFrame:
    try:
        return LocalFrame(run.summary["origin_lat_deg"], run.summary["origin_lon_deg"])
    except ValueError as exc:
        raise PncagError(f"{run.where}: invalid scenario origin: {exc}") from None


def _geodetic_deg(frame: LocalFrame, xyz: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    lat, lon, h = frame.to_geodetic(xyz[:, 0], xyz[:, 1], xyz[:, 2])
    return np.degrees(np.atleast_1d(lat)), np.degrees(np.atleast_1d(lon)), np.atleast_1d(np.asarray(h, dtype=float))


def true_heading_deg(frame: LocalFrame, xyz: np.ndarray, psi_rad: np.ndarray) -> np.ndarray:
    """True heading (deg from true north, clockwise, in [0, 360)) of grid directions ``psi``.

    ``psi`` is the local frame's angle from east, counter-clockwise; the heading is the
    ellipsoidal forward azimuth from each point to the point 1 m further along ``psi``:
    ``90 deg - psi`` plus the projection's grid convergence.
    """
    psi = np.asarray(psi_rad, dtype=float)
    lat1, lon1, _ = frame.to_geodetic(xyz[:, 0], xyz[:, 1], xyz[:, 2])
    lat2, lon2, _ = frame.to_geodetic(xyz[:, 0] + np.cos(psi), xyz[:, 1] + np.sin(psi), xyz[:, 2])
    az, _, _ = _GEOD.inv(np.degrees(lon1), np.degrees(lat1), np.degrees(lon2), np.degrees(lat2))
    return np.mod(np.asarray(az, dtype=float), 360.0)


def _velocity(run: RunData, prefix: str, pos: np.ndarray) -> np.ndarray:
    """Velocity columns ``{prefix}_v{x,y,z}_mps`` or, without them, finite differences of ``pos``."""
    names = [f"{prefix}_v{a}_mps" for a in "xyz"]
    if run.has(*names):
        return np.column_stack([run.columns[n] for n in names])
    if len(pos) < 2:
        return np.zeros_like(pos)
    return np.gradient(pos, run.t, axis=0)


def _attitude_deg(run: RunData, frame: LocalFrame, prefix: str, idx: np.ndarray, pos: np.ndarray):
    """Roll, pitch, yaw (true heading), degrees, at the samples ``idx``; ``pos`` is the full track."""
    p = pos[idx]
    if prefix == "own" and run.has("phi_rad", "theta_rad", "psi_rad"):
        roll = np.degrees(run.columns["phi_rad"][idx])
        pitch = np.degrees(run.columns["theta_rad"][idx])
        yaw = true_heading_deg(frame, p, run.columns["psi_rad"][idx])
        return roll, pitch, yaw
    v = _velocity(run, prefix, pos)[idx]
    vh = np.hypot(v[:, 0], v[:, 1])
    pitch = np.degrees(np.arctan2(v[:, 2], vh))
    yaw = true_heading_deg(frame, p, np.arctan2(v[:, 1], v[:, 0]))
    return np.zeros(len(idx)), pitch, yaw


def _tracks(run: RunData) -> list[tuple[str, str, np.ndarray]]:
    """``(prefix, label, positions)`` of the ownship then each intruder."""
    out = [("own", "ownship", run.own_position())]
    for i in range(run.n_intruders):
        out.append((f"int{i}", run.intruder_name(i), run.intruder_position(i)))
    return out


# ---------------------------------------------------------------------- ACMI
def _acmi_text(value: str) -> str:
    """A text property value: no line breaks, commas escaped (ACMI 2.2)."""
    return " ".join(str(value).splitlines()).replace(",", "\\,")


def _fmt_t(lon, lat, alt, roll, pitch, yaw) -> str:
    return f"T={_DEG_FMT.format(lon)}|{_DEG_FMT.format(lat)}|{_ALT_FMT.format(alt)}|{roll:.3f}|{pitch:.3f}|{yaw:.3f}"


def _wrap_deg(a):
    """Angles in degrees wrapped to [-180, 180) (scalars or arrays)."""
    return np.remainder(np.asarray(a, dtype=float) + 180.0, 360.0) - 180.0


def write_acmi(
    run: RunData,
    path: str | Path,
    *,
    every_s: float | None = ACMI_EVERY_S,
    reference_time: str = DEFAULT_REFERENCE_TIME,
) -> Path:
    """Write a Tacview ACMI 2.2 text replay of the run (see the module docstring).

    Parameters
    ----------
    run:
        The run.
    path:
        Output file (conventionally ``*.acmi``).
    every_s:
        Frame spacing, s (default 0.1 s); ``None`` writes every sample.
    reference_time:
        ISO 8601 UTC time of ``t = 0`` (``0,ReferenceTime=``).

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    frame = _frame(run)
    t = run.t
    idx = decimate_indices(t, every_s)
    ref_lat = float(run.summary["origin_lat_deg"])
    ref_lon = float(_wrap_deg(run.summary["origin_lon_deg"]))
    law = run.law
    r_p = run.safety_radius_m
    r_h = run.safety_half_height_m

    objects = []  # (id, per-frame position tuples, static properties)
    for k, (prefix, label, pos) in enumerate(_tracks(run)):
        lat, lon, alt = _geodetic_deg(frame, pos[idx])
        roll, pitch, yaw = _attitude_deg(run, frame, prefix, idx, pos)
        # longitude offsets wrapped to [-180, 180): a track across the antimeridian stays continuous
        rows = np.column_stack([_wrap_deg(lon - ref_lon), lat - ref_lat, alt, roll, pitch, yaw])
        if prefix == "own":
            props = f"Name={_acmi_text('ownship (' + run.model + ')')},Type=Air+FixedWing,Color=Blue,Coalition=Allies"
            objects.append((OWN_ID, rows, props))
            continue
        i = k - 1
        props = f"Name={_acmi_text(label)},Type=Air+FixedWing,Color=Red,Coalition=Enemies"
        objects.append((INTRUDER_ID0 + i, rows, props))
        marker = np.column_stack([rows[:, :3], np.zeros((len(idx), 3))])
        dims = f"Radius={r_p:.3f},EngagementRange={r_p:.3f}"
        if law == "3d" and r_h is not None:
            dims += f",Height={2.0 * r_h:.3f},VerticalEngagementRange={r_h:.3f}"
        mprops = (
            f"Name={_acmi_text(label + ' safety cylinder')},Type=Navaid+Waypoint,Color=Orange,Coalition=Enemies,{dims}"
        )
        objects.append((MARKER_ID0 + i, marker, mprops))

    mode = run.get("mode")
    threat = run.get("threat")
    events: dict[int, str] = {}
    if mode is not None:
        starts = np.flatnonzero(np.diff(mode) != 0) + 1
        if mode[0] == 1:
            starts = np.r_[0, starts]
        for j in starts:
            if mode[j] == 1:
                who = ""
                if threat is not None and threat[j] >= 0:
                    who = f" (threat {run.intruder_name(int(threat[j]))})"
                events[int(j)] = "avoidance starts" + who
            else:
                events[int(j)] = "navigation resumes"
    # an event between kept frames is written at the next kept frame
    event_at: dict[int, list[str]] = {}
    for j, text in events.items():
        pos_k = int(np.searchsorted(idx, j))
        event_at.setdefault(min(pos_k, len(idx) - 1), []).append(text)

    lines = [
        "FileType=text/acmi/tacview",
        "FileVersion=2.2",
        f"0,ReferenceTime={reference_time}",
        f"0,ReferenceLongitude={ref_lon!r},ReferenceLatitude={ref_lat!r}",
        f"0,DataSource={_acmi_text('pncag_fdm ' + __version__)},Title={_acmi_text(run.scenario + ' / ' + run.model)}",
        f"0,Comments={_acmi_text(_comment(run))}",
    ]
    for k, j in enumerate(idx):
        lines.append("#" + _fmt_time(t[j]))
        for oid, rows, props in objects:
            line = f"{oid:x}," + _fmt_t(*rows[k])
            if k == 0:
                line += "," + props
            lines.append(line)
        for text in event_at.get(k, ()):
            lines.append(f"0,Event=Message|{OWN_ID:x}|{_acmi_text(text)}")
    path = Path(path)
    _write_text(path, "\n".join(lines) + "\n")
    return path


def _fmt_time(t_s: float) -> str:
    """Seconds to the microsecond, without trailing zeros."""
    text = f"{t_s:.6f}".rstrip("0").rstrip(".")
    return text if text not in ("", "-0") else "0"


def _comment(run: RunData) -> str:
    s = run.summary
    parts = [f"law {run.law}", f"R_p {run.safety_radius_m:g} m"]
    if run.law == "3d" and run.safety_half_height_m is not None:
        parts.append(f"R_h {run.safety_half_height_m:g} m")
    if s.get("min_normalized_separation") is not None:
        parts.append(f"min normalized separation {s['min_normalized_separation']:.4f}")
    parts.append("positions: aeqd about the origin; altitude = WGS84 ellipsoidal height")
    return "; ".join(parts)


def _write_text(path: Path, text: str) -> None:
    try:
        path.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise PncagError(f"{path}: cannot write: {exc.strerror}") from None


# ---------------------------------------------------------------------- KML
_KML_COLORS = {"own": "ffff0000", "int": "ff0000ff"}  # aabbggrr: blue ownship, red intruders


def write_kml(run: RunData, path: str | Path, *, every_s: float | None = None) -> Path:
    """Write a KML document: a LineString track per aircraft and start/goal placemarks.

    Parameters
    ----------
    run:
        The run.
    path:
        Output file (conventionally ``*.kml``).
    every_s:
        Spacing of the track points, s; ``None`` (default) keeps every sample.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    frame = _frame(run)
    idx = decimate_indices(run.t, every_s)
    title = f"{run.scenario} ({run.model})"
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        '<kml xmlns="http://www.opengis.net/kml/2.2">',
        "<Document>",
        f"<name>{escape(title)}</name>",
        f"<description>{escape(_comment(run))}</description>",
    ]
    for key, color in _KML_COLORS.items():
        out.append(
            f'<Style id="{key}"><LineStyle><color>{color}</color><width>3</width></LineStyle>'
            f"<IconStyle><color>{color}</color></IconStyle></Style>"
        )
    for prefix, label, pos in _tracks(run):
        lat, lon, alt = _geodetic_deg(frame, pos[idx])
        coords = " ".join(
            f"{_DEG_FMT.format(a)},{_DEG_FMT.format(b)},{_ALT_FMT.format(c)}"
            for a, b, c in zip(lon, lat, alt, strict=True)
        )
        style = "own" if prefix == "own" else "int"
        out.append(
            f"<Placemark><name>{escape(label)}</name><styleUrl>#{style}</styleUrl>"
            f"<LineString><altitudeMode>absolute</altitudeMode><coordinates>{coords}</coordinates>"
            "</LineString></Placemark>"
        )
    for name, key in (("start", "start_m"), ("goal", "goal_m")):
        p = run.summary.get(key)
        if p is None or len(p) != 3:
            continue
        lat, lon, alt = _geodetic_deg(frame, np.asarray([p], dtype=float))
        out.append(
            f"<Placemark><name>{name}</name><styleUrl>#own</styleUrl><Point><altitudeMode>absolute</altitudeMode>"
            f"<coordinates>{_DEG_FMT.format(lon[0])},{_DEG_FMT.format(lat[0])},{_ALT_FMT.format(alt[0])}"
            "</coordinates></Point></Placemark>"
        )
    out += ["</Document>", "</kml>"]
    path = Path(path)
    _write_text(path, "\n".join(out) + "\n")
    return path


# ---------------------------------------------------------------------- geodetic table
def geodetic_table(run: RunData, *, every_s: float | None = None) -> dict[str, np.ndarray]:
    """Geodetic positions of every aircraft: ``t_s``, then ``{prefix}_lat_deg``, ``_lon_deg``, ``_alt_m``.

    ``prefix`` is ``own`` and ``int{i}``; altitude is the ellipsoidal height, m.
    """
    frame = _frame(run)
    idx = decimate_indices(run.t, every_s)
    table = {"t_s": run.t[idx]}
    for prefix, _, pos in _tracks(run):
        lat, lon, alt = _geodetic_deg(frame, pos[idx])
        table[f"{prefix}_lat_deg"] = lat
        table[f"{prefix}_lon_deg"] = lon
        table[f"{prefix}_alt_m"] = alt
    return table


def write_geodetic_csv(run: RunData, path: str | Path, *, every_s: float | None = None) -> Path:
    """Write :func:`geodetic_table` as CSV with a header of column names (degrees to 1e-10)."""
    table = geodetic_table(run, every_s=every_s)
    names = list(table)
    fmts = ["%.6f" if n == "t_s" else ("%.4f" if n.endswith("_alt_m") else "%.10f") for n in names]
    path = Path(path)
    try:
        with open(path, "w", newline="", encoding="utf-8") as fh:
            np.savetxt(
                fh,
                np.column_stack([table[n] for n in names]),
                delimiter=",",
                fmt=fmts,
                header=",".join(names),
                comments="",
            )
    except OSError as exc:
        raise PncagError(f"{path}: cannot write: {exc.strerror}") from None
    return path


def write_geodetic_parquet(run: RunData, path: str | Path, *, every_s: float | None = None) -> Path:
    """Write :func:`geodetic_table` as Parquet (needs ``pyarrow``).

    Raises
    ------
    PncagError
        ``pyarrow`` is not installed.
    """
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise PncagError(
            f"{path}: Parquet export needs pyarrow, which is not installed (pip install pyarrow)"
        ) from None
    table = geodetic_table(run, every_s=every_s)
    path = Path(path)
    try:
        pq.write_table(pa.table(table), path)
    except OSError as exc:
        raise PncagError(f"{path}: cannot write: {exc}") from None
    return path


# ---------------------------------------------------------------------- all at once
def export_run(
    run: RunData,
    out_dir: str | Path,
    formats: Iterable[str] = ("acmi", "kml", "csv"),
    *,
    every_s: float | None = None,
    acmi_every_s: float | None = ACMI_EVERY_S,
) -> list[Path]:
    """Write the chosen replay formats into ``out_dir`` (created if needed).

    Parameters
    ----------
    run:
        The run.
    out_dir:
        Output folder, created if needed; files are named by :data:`FILE_NAMES`, written to a
        temporary folder next to it and moved into it only when every format is written.
    formats:
        Any of :data:`FORMATS`.
    every_s:
        Spacing, s, of the KML, CSV and Parquet samples; ``None`` keeps every sample.
    acmi_every_s:
        Spacing, s, of the ACMI frames (default 0.1 s); ``None`` keeps every sample.

    Returns
    -------
    list of pathlib.Path
        The files written, in the order of ``formats``.

    Raises
    ------
    PncagError
        An unknown format, a folder that cannot be written, or Parquet without pyarrow;
        nothing is left in ``out_dir`` then.
    """
    formats = list(formats)
    unknown = [f for f in formats if f not in FORMATS]
    if unknown:
        raise PncagError(f"unknown export format(s) {', '.join(map(repr, unknown))}; choose from {', '.join(FORMATS)}")
    out = Path(out_dir)
    writers = {
        "acmi": lambda p: write_acmi(run, p, every_s=acmi_every_s),
        "kml": lambda p: write_kml(run, p, every_s=every_s),
        "csv": lambda p: write_geodetic_csv(run, p, every_s=every_s),
        "parquet": lambda p: write_geodetic_parquet(run, p, every_s=every_s),
    }
    chosen = list(dict.fromkeys(formats))

    def write(folder: Path) -> None:
        for f in chosen:
            writers[f](folder / FILE_NAMES[f])

    write_folder(out, write)
    return [out / FILE_NAMES[f] for f in chosen]
