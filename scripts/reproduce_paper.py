"""Every paper case on the point-mass model and on JSBSim, with figures and one table: ``pncag paper``.

python scripts/reproduce_paper.py [--out docs/paper] [--airframe f16 --airframe A4] [--readme README.md]
"""

import sys

from pncag_fdm.cli import main

if __name__ == "__main__":
    sys.exit(main(["paper", *sys.argv[1:]]))
