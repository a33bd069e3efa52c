"""``python -m mission.source``: see :mod:`mission.cli.source`."""

import sys

from ..cli.source import main

sys.exit(main())
