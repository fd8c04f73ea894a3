"""Fly a scenario on the point-mass model and on JSBSim and compare them: ``pncag compare``.

    python scripts/compare_to_point_mass.py SCENARIO --out DIR [--airframe NAME] [--sensor S --seed N]

Writes DIR/comparison.json, DIR/report.md with its PNG figures, and each model's run under
DIR/runs/<model>/ (summary, trajectory and figures).
"""

import sys

from pncag_fdm.cli import main

if __name__ == "__main__":
    sys.exit(main(["compare", *sys.argv[1:]]))
