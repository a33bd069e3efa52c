"""``python -m mission.run``: see :mod:`mission.cli.run`."""

import sys

from .cli.run import main

if __name__ == "__main__":
    sys.exit(main())
