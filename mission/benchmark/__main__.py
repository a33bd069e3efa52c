"""``python -m mission.benchmark``: see :mod:`mission.cli.benchmark`."""

import sys

from ..cli.benchmark import main

sys.exit(main())
