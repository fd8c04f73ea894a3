"""Parameter sweeps: one campaign per value of one key of a campaign file, their statistics side by side.

``pncag sweep CONFIG --param KEY --values V1,V2,... --out DIR``: ``KEY`` is a scalar key of the campaign
file as a dotted path (``guidance.navigation_constant``, ``simulation.dt_s``, ``sensors.radar.range_sigma_m``,
``campaign.seed``, a top-level ``origin_lat_deg``, ...), present in the file or not (a key the file leaves at
its default). For each value the campaign file's mapping, with that one key set, is written back as TOML
(:func:`dumps`), checked by :func:`pncag_fdm.studies.campaign.load_campaign` and flown as an ordinary campaign in
``DIR/<KEY>=<value>/``, which resumes as any campaign folder does. Every value is checked before anything
is flown or any folder made (:func:`plan_sweep`): a key that is not a scalar key of the campaign's schema
(the campaign's own validation says which keys exist), a value not of the key's type, an empty list,
a value given twice, a value the key's validation refuses: each a one-line
:class:`~pncag_fdm.core.errors.PncagError`.

The values share the campaign's seed and encounter source, so each value flies the same encounters as
long as the key does not change what is drawn (``campaign.seed``, ``campaign.encounters`` and the
``[encounters]`` keys do).

``DIR/sweep.json`` and ``DIR/sweep.csv`` hold one row per value and avoidance law (:func:`sweep_row`):
the campaign's statistics (:func:`pncag_fdm.studies.campaign.summarize_rows`) and, for each per-flight figure
of :data:`METRICS` that the rows have, its distribution over the encounters (:func:`distributions`),
weighted by the encounters' importance weights as the event probabilities are.
"""

from __future__ import annotations

import csv
import json
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..core.atomic import atomic_write_text
from ..core.errors import PncagError, UnknownKeyError
from ..core.toml import dumps
from ..evaluation.statistics import weighted_quantile
from .campaign import EVENTS, CampaignConfig, load_campaign, read_rows, run_campaign

__all__ = [
    "METRICS",
    "SweepPlan",
    "distributions",
    "dumps",
    "plan_sweep",
    "run_sweep",
    "sweep_row",
    "sweep_table",
]

#: the per-flight figures whose distributions a sweep reports (those a campaign's rows have)
METRICS = (
    "max_accel_cmd_avoidance_mps2",
    "max_accel_cmd_mps2",
    "min_normalized_separation",
    "max_lateral_deviation_m",
    "max_vertical_deviation_m",
    "goal_delay_s",
    "time_in_avoidance_s",
    "mode_switches",
)
#: the key whose sweep figures mark the paper's stability bound N > 2 (Eq. 13)
NAVIGATION_CONSTANT = "guidance.navigation_constant"
#: resamples of the encounters behind each mean's 95 % interval (as the campaign's ratios have)
BOOTSTRAP = 2000
#: the statistics of a metric in a sweep row, ``<metric>_<stat>``
STATS = ("mean", "mean_ci95_low", "mean_ci95_high", "median", "p05", "p95", "n")
#: about this many resampled indices held at once by the bootstrap (memory, not results)
_BLOCK = 4_000_000


# ---------------------------------------------------------------------- planning
_EXPECTED = {"float": "a number", "int": "a whole number", "bool": "true or false", "number": "a number"}


@dataclass(frozen=True)
class SweepValue:
    """One value of a sweep: its text on the command line, its TOML value, its folder, its checked campaign."""

    text: str
    value: object
    folder: str  #: ``<key>=<value>``, under the sweep's folder
    config: CampaignConfig


@dataclass(frozen=True)
class SweepPlan:
    """A checked sweep: the campaign file, the key and its checked values (nothing flown yet)."""

    path: str
    key: str
    values: tuple[SweepValue, ...]


def _schema_kind(key: str) -> str | None:
    """The kind of ``key`` in the package's key tables (``float``, ``int``, ``bool``, ``str``, ``vec3``, ...)."""
    section, _, name = key.rpartition(".")
    if section == "campaign":
        from .campaign import campaign_keys

        kinds = {k.name: {"choice": "str", "choices": "array"}.get(k.kind, k.kind) for k in campaign_keys()}
        return kinds.get(name)
    if section == "encounters":
        from .campaign import encounter_keys

        kinds = {k.name: {"choice": "str", "range": None}.get(k.kind, k.kind) for k in encounter_keys()}
        return kinds.get(name)
    from ..scenarios.schema import KEYS
    from ..sensors import SENSOR_KEYS
    from ..tracking import TRACKER_KEYS

    for k in (*KEYS, *SENSOR_KEYS, *TRACKER_KEYS):
        if k.dotted == key:
            return "str" if k.kind == "choice" else k.kind
    return None


def _kind_of_value(v) -> str | None:
    if isinstance(v, bool):
        return "bool"
    if isinstance(v, int):
        return "number"  # a file's 150 for a key that takes 150.5 as well
    if isinstance(v, float):
        return "float"
    if isinstance(v, str):
        return "str"
    return None


def _parse(text: str, kind: str | None):
    """``text`` as a value of ``kind`` (``None``: a whole number, a number, true/false, else a string)."""

    def number(t):
        try:
            return int(t)
        except ValueError:
            return float(t)

    unquoted = text[1:-1] if len(text) >= 2 and text[0] == text[-1] and text[0] in "\"'" else text
    try:
        if kind == "float":
            return float(text)
        if kind == "number":
            return number(text)
        if kind == "int":
            return int(text)
    except ValueError:
        return None
    if kind == "bool":
        return {"true": True, "false": False}.get(text)
    if kind == "str":
        return unquoted
    try:
        return number(text)
    except ValueError:
        return {"true": True, "false": False}.get(text, unquoted)


def _folder_text(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        short = f"{v:.15g}"
        return short if float(short) == v else repr(v)
    return str(v)


def _set(mapping: dict, parts: list[str], value) -> dict:
    """A copy of ``mapping`` with the key at ``parts`` set (tables made where missing)."""
    out = dict(mapping)
    head = parts[0]
    if len(parts) == 1:
        out[head] = value
    else:
        out[head] = _set(mapping.get(head, {}), parts[1:], value)
    return out


def plan_sweep(config: str | Path, key: str, values: str | list[str], out: str | Path | None = None) -> SweepPlan:
    """Check a sweep: the campaign file, ``key`` and every value (a comma-separated string or a list of texts).

    With ``out``, the folders of values that already hold another campaign are refused too. Nothing is
    written. Every mistake is a one-line :class:`PncagError` naming the key, the value and what was
    expected.
    """
    path = Path(config)
    if out is not None and Path(out).exists() and not Path(out).is_dir():
        raise PncagError(f"{out}: --out exists and is not a folder")
    base = load_campaign(path)  # the file itself first: its own mistakes are its own
    data = tomllib.loads(base.text)
    parts = key.split(".")
    if not key or any(not p for p in parts):
        raise PncagError(f"{path}: --param {key!r}: expected a dotted key of the campaign file (e.g. guidance.rate_hz)")
    node: object = data
    present = True
    for i, p in enumerate(parts):
        if not isinstance(node, dict):
            where = ".".join(parts[:i])
            raise PncagError(f"{path}: --param {key}: '{where}' is a value, not a table holding '{p}'")
        if p not in node:
            present, node = False, None
            break
        node = node[p]
    if parts[0] == "intruder" or isinstance(node, list | tuple) or _schema_kind(key) in ("vec3", "array"):
        raise PncagError(f"{path}: --param {key}: an array, not a scalar key (expected a key of one value)")
    if isinstance(node, dict):
        raise PncagError(f"{path}: --param {key}: a table [{key}], not a scalar key (expected a key of one value)")
    kind = _schema_kind(key) or (_kind_of_value(node) if present else None)
    texts = [t.strip() for t in values.split(",")] if isinstance(values, str) else [str(t).strip() for t in values]
    if not texts or texts == [""]:
        raise PncagError(f"{path}: --values {values!r}: expected a comma-separated list of values of {key}")
    parsed = []
    for t in texts:
        if not t:
            raise PncagError(f"{path}: --values {values!r}: an empty value of {key} (expected V1,V2,...)")
        v = _parse(t, kind)
        if v is None:
            raise PncagError(f"{path}: --values: {key} = {t!r}: expected {_EXPECTED[kind]} (the key's type)")
        parsed.append((t, v))
    seen: dict[tuple, str] = {}
    for t, v in parsed:
        k = (type(v) is bool, v)
        if k in seen:
            raise PncagError(f"{path}: --values: {key} = {t!r}: the same value as {seen[k]!r} (expected distinct ones)")
        seen[k] = t
    checked = []
    for t, v in parsed:
        name = f"{key}={_folder_text(v)}"
        if "/" in name or "\\" in name or "\0" in name:
            raise PncagError(f"{path}: --values: {key} = {t!r}: expected a value usable in a folder name (no / or \\)")
        text = dumps(_set(data, parts, v))
        try:
            cfg = load_campaign(path, text=text)
        except UnknownKeyError as exc:
            if key == exc.key or key.startswith(exc.key + "."):  # the swept key (or a table on its path)
                raise PncagError(f"--param {key}: not a key of the campaign file's schema: {exc}") from None
            raise PncagError(f"--values: {key} = {t!r} is refused: {exc}") from None
        except PncagError as exc:
            raise PncagError(f"--values: {key} = {t!r} is refused: {exc}") from None
        except Exception as exc:  # noqa: BLE001 - a check that raised is a refusal of the value, said in one line
            raise PncagError(f"--values: {key} = {t!r} is refused: {type(exc).__name__}: {exc}") from None
        if out is not None:
            from .campaign.folder import check_folder

            check_folder(cfg, Path(out) / name)  # another campaign's folder refused before anything is flown
        checked.append(SweepValue(t, v, name, cfg))
    return SweepPlan(str(path), key, tuple(checked))


# ---------------------------------------------------------------------- statistics
def distributions(rows: list[dict], *, metrics=METRICS, bootstrap: int = BOOTSTRAP) -> dict[str, dict[str, dict]]:
    """Per law and metric of a campaign's rows: ``mean`` (weighted), its bootstrap ``mean_ci95``, ``median``,
    ``p05``, ``p95`` and ``n`` (the flights that have the figure).

    Over the encounters that no law's flight failed on (as :func:`pncag_fdm.studies.campaign.summarize_rows`),
    weighted by their importance weights; a missing figure (``None``, NaN) is left out of its metric. The
    bootstrap resamples the encounters (``bootstrap`` times, the same resamples for every law and metric,
    from ``default_rng(SeedSequence(0))``); a metric no row has is absent.
    """
    by_law: dict[str, dict[int, dict]] = {}
    for r in rows:
        by_law.setdefault(r["avoidance"], {})[r["encounter"]] = r
    failed = {r["encounter"] for r in rows if r.get("error")}
    good = sorted(i for i in {r["encounter"] for r in rows} - failed if all(i in t for t in by_law.values()))
    out: dict[str, dict[str, dict]] = {law: {} for law in by_law}
    if not good:
        return out
    w = np.array([by_law[next(iter(by_law))][i]["weight"] for i in good], dtype=float)
    columns = []  # (law, metric, values, finite)
    for law, table in by_law.items():
        for m in metrics:
            if not any(m in table[i] for i in good):
                continue
            x = np.array([np.nan if table[i].get(m) is None else float(table[i][m]) for i in good])
            columns.append((law, m, x, np.isfinite(x)))
    n = len(good)
    num = np.column_stack([w * np.where(ok, x, 0.0) for _, _, x, ok in columns]) if columns else np.zeros((n, 0))
    den = np.column_stack([w * ok for _, _, _, ok in columns]) if columns else np.zeros((n, 0))
    rng = np.random.default_rng(np.random.SeedSequence(0))
    means = np.empty((bootstrap, len(columns)))
    block = max(1, min(bootstrap, _BLOCK // n))
    for start in range(0, bootstrap, block):
        b = min(block, bootstrap - start)
        idx = rng.integers(0, n, size=(b, n))
        # how often each encounter is drawn in each resample: the resampled sums are one matrix product
        counts = np.bincount((idx + n * np.arange(b)[:, None]).ravel(), minlength=b * n).reshape(b, n).astype(float)
        s, d = counts @ num, counts @ den
        with np.errstate(invalid="ignore", divide="ignore"):
            means[start : start + b] = np.where(d > 0.0, s / np.where(d > 0.0, d, 1.0), np.nan)
    for j, (law, m, x, ok) in enumerate(columns):
        entry: dict = {"n": int(ok.sum())}
        if ok.any():
            xs, ws = x[ok], w[ok]
            entry["mean"] = float(np.sum(ws * xs) / np.sum(ws))
            boot = means[:, j][np.isfinite(means[:, j])]
            ci = (float(np.quantile(boot, 0.025)), float(np.quantile(boot, 0.975))) if len(boot) else (None, None)
            entry["mean_ci95_low"], entry["mean_ci95_high"] = ci
            for name, q in (("median", 0.5), ("p05", 0.05), ("p95", 0.95)):
                entry[name] = weighted_quantile(xs, q, ws)
            entry["p_positive"] = float(np.sum(ws * (xs > 0.0)) / np.sum(ws))
        out[law][m] = entry
    return out


def sweep_row(key: str, value: SweepValue, law: str, stats: dict, dist: dict) -> dict:
    """One row of ``sweep.json`` / ``sweep.csv``: the value, the law, its campaign statistics and distributions.

    ``p_avoidance`` is the weighted fraction of the law's flights that entered avoidance.
    """
    e = stats.get("avoidance", {}).get(law, {})
    row: dict = {"param": key, "value": value.value, "avoidance": law, "folder": value.folder}
    row.update(encounters=stats.get("encounters"), failed=stats.get("failed"), rejected=stats.get("rejected", 0))
    row.update(redrawn=stats.get("draws", {}).get("redrawn", 0), flights=e.get("flights", 0))
    names = [f"p_{ev}" for ev in EVENTS] + ["risk_ratio", "lowc_ratio"]
    for name in names:
        row[name] = e.get(name)
        for suffix in ("ci95", "ci95_bootstrap") if "ratio" in name else ("ci95",):
            ci = e.get(f"{name}_{suffix}") or (None, None)
            row[f"{name}_{suffix}_low"], row[f"{name}_{suffix}_high"] = ci
    for name in ("induced_nmac", "resolved_nmac", "induced_lowc", "resolved_lowc"):
        row[name] = e.get(name)
    t = dist.get(law, {}).get("time_in_avoidance_s", {})
    row["p_avoidance"] = t.get("p_positive")
    for m in METRICS:
        d = dist.get(law, {}).get(m)
        if d is None:
            continue
        for s in STATS:
            row[f"{m}_{s}"] = d.get(s)
    row["warnings"] = "; ".join(e.get("warnings", []))
    return row


def _csv_text(rows: list[dict]) -> str:
    import io

    columns: list[str] = []
    for r in rows:
        columns.extend(k for k in r if k not in columns)
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    for r in rows:
        writer.writerow({k: "" if r.get(k) is None else r[k] for k in columns})
    return buf.getvalue()


def run_sweep(
    plan: SweepPlan,
    out: str | Path,
    *,
    workers: int = 1,
    progress: bool = True,
    figures: str | Path | bool | None = None,
    scheduler: str | None = None,
    echo=None,
    security=None,
    connect_timeout_s: float = 10.0,
) -> dict:
    """Fly what ``out`` lacks of each value's campaign, then write and return ``sweep.json``'s contents.

    Value ``v`` is the campaign folder ``out/<key>=<v>`` (:func:`pncag_fdm.studies.campaign.run_campaign`, with
    ``workers``, ``progress``, ``scheduler``, ``security`` and ``connect_timeout_s``; its own figures in
    its folder). The sweep's figures (:func:`pncag_fdm.outputs.plotting.plot_sweep`) go to ``out/figures``
    (``figures``: another folder, ``False`` for none); the returned ``figures`` is their paths, or ``None``
    without matplotlib. ``echo(line)`` is told which value is being flown.
    """
    out = Path(out)
    extra = {} if scheduler is None else {"scheduler": scheduler, "security": security,
                                          "connect_timeout_s": connect_timeout_s}  # fmt: skip
    rows = []
    for k, v in enumerate(plan.values):
        if echo is not None:
            echo(f"sweep {plan.key} = {v.text} ({k + 1} of {len(plan.values)}): {out / v.folder}")
        stats = run_campaign(v.config, out / v.folder, workers=workers, progress=progress, **extra)
        dist = distributions(read_rows(out / v.folder))
        rows.extend(sweep_row(plan.key, v, law, stats, dist) for law in v.config.avoidance)
    result = {
        "config": str(Path(plan.path).resolve()),
        "param": plan.key,
        "values": [v.value for v in plan.values],
        "folders": [v.folder for v in plan.values],
        "bootstrap": BOOTSTRAP,
        "rows": rows,
    }
    atomic_write_text(out / "sweep.json", json.dumps(result, indent=2) + "\n", what="sweep's results")
    atomic_write_text(out / "sweep.csv", _csv_text(rows), what="sweep's table")
    result["figures"] = []
    if figures is not False:
        result["figures"] = write_sweep_figures(result, out / "figures" if figures in (None, True) else figures)
    return result


def write_sweep_figures(result: dict, folder: str | Path) -> list[Path] | None:
    """The sweep's figures (:func:`pncag_fdm.outputs.plotting.plot_sweep`) in ``folder``.

    ``None`` without matplotlib.
    """
    try:
        from ..outputs.plotting import plot_sweep
    except ImportError:
        return None
    marks = {2.0: "N = 2: the stability bound N > 2 (Eq. 13)"} if result["param"] == NAVIGATION_CONSTANT else {}
    return plot_sweep(result["rows"], result["param"], Path(folder), marks=marks)


def _f(x, fmt: str) -> str:
    return "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, fmt)


def _interval(r: dict, name: str, fmt: str) -> str:
    v, lo, hi = r.get(name), r.get(f"{name}_ci95_low"), r.get(f"{name}_ci95_high")
    if v is None:
        return ""
    return f"{_f(v, fmt)} [{_f(lo, fmt)}, {_f(hi, fmt)}]" if lo is not None or hi is not None else _f(v, fmt)


def sweep_table(rows: list[dict]) -> list[str]:
    """The printed table: a header, then one line per value and law (columns aligned)."""
    head = ["value", "law", "P(NMAC) [95 %]", "P(LoWC DO-365) [95 %]", "risk ratio [95 %]", "LoWC ratio [95 %]",
            "avoidance accel mean [95 %] p95, m/s^2", "time in avoidance mean, s", "mode switches mean",
            "min norm. sep. p05", "failed", "rejected"]  # fmt: skip
    table = [head]
    for r in rows:
        accel = _interval({k.removeprefix("max_accel_cmd_avoidance_mps2_"): v for k, v in r.items()}, "mean", ".3g")
        if accel:
            accel += f" {_f(r.get('max_accel_cmd_avoidance_mps2_p95'), '.3g')}"
        table.append([
            f"{r['param']}={_folder_text(r['value'])}", r["avoidance"],
            _interval(r, "p_nmac", ".2e"), _interval(r, "p_lowc_do365", ".2e"),
            _interval(r, "risk_ratio", ".3g"), _interval(r, "lowc_ratio", ".3g"), accel,
            _f(r.get("time_in_avoidance_s_mean"), ".3g"), _f(r.get("mode_switches_mean"), ".3g"),
            _f(r.get("min_normalized_separation_p05"), ".4f"), str(r["failed"]), str(r.get("rejected", 0)),
        ])  # fmt: skip
    widths = [max(len(row[j]) for row in table) for j in range(len(head))]
    return ["  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)).rstrip() for row in table]
