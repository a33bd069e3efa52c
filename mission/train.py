"""``python -m mission.train``: see :mod:`mission.cli.train` (the training itself: :mod:`mission.rl.train`)."""

import sys

from .cli.train import main

if __name__ == "__main__":
    sys.exit(main())
