"""``python -m pncag_fdm``: the ``pncag`` command line."""

import sys

from .cli import main

sys.exit(main())
