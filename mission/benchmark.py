"""``python -m mission.benchmark``: see :mod:`mission.cli.benchmark` (the experiment itself: :mod:`mission.experiment`)."""

import sys

from .cli.benchmark import main

if __name__ == "__main__":
    sys.exit(main())
