"""``python -m mission``: the same as the ``mission`` command (:mod:`mission.cli.main`)."""

import sys

from .cli.main import main

sys.exit(main())
