"""The README's generated key tables, written again from their declarations (or checked with --check).

Each table stands between ``<!-- NAME:start -->`` and ``<!-- NAME:end -->`` markers and is
:func:`pncag_fdm.core.keys.markdown_table` of its keys: ``campaign-keys``, the ``[campaign]`` table
(:func:`pncag_fdm.studies.campaign.campaign_keys`), and ``encounters-<source>-keys``, each source's
``[encounters]`` keys (:func:`pncag_fdm.studies.campaign.encounter_keys`).

    python scripts/readme_tables.py [--check] [README.md]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from pncag_fdm.core.keys import markdown_table
from pncag_fdm.scenarios.schema import KEYS
from pncag_fdm.studies.campaign import SOURCES, campaign_keys, encounter_keys


def tables() -> dict[str, str]:
    """Each generated table of the README by its marker name."""
    # the scenario file's keys; an intruder's are those of each [[intruder]] table
    scenario = markdown_table(KEYS).replace("| `intruder.", "| `intruder[].")
    out = {"scenario-keys": scenario, "campaign-keys": markdown_table(campaign_keys())}
    for source in SOURCES:
        out[f"encounters-{source}-keys"] = markdown_table(encounter_keys(source)[1:])  # without the source key
    return out


def rewrite(text: str) -> str:
    """``text`` with every generated table written anew between its markers (a missing marker: ValueError)."""
    for name, table in tables().items():
        start, end = f"<!-- {name}:start -->\n", f"<!-- {name}:end -->"
        i, j = text.find(start), text.find(end)
        if i < 0 or j < i:
            raise ValueError(f"the README has no {start.strip()} ... {end} markers")
        text = text[: i + len(start)] + table + text[j:]
    return text


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("readme", nargs="?", default=str(Path(__file__).resolve().parents[1] / "README.md"))
    ap.add_argument("--check", action="store_true", help="exit 1 if a table differs, writing nothing")
    args = ap.parse_args(argv)
    path = Path(args.readme)
    try:
        text = path.read_text(encoding="utf-8")
        new = rewrite(text)
    except (OSError, ValueError) as exc:
        print(f"readme_tables: error: {path}: {exc}", file=sys.stderr)
        return 2
    if args.check:
        if new != text:
            print(f"{path}: a generated table differs from its declaration (run scripts/readme_tables.py)")
            return 1
        return 0
    if new != text:
        path.write_text(new, encoding="utf-8")
        print(f"{path}: tables written")
    return 0


if __name__ == "__main__":
    sys.exit(main())
