"""``python -m mission``: the same as the ``mission`` command (:mod:`mission.cli.main`)."""

import sys

try:
    from .cli.main import main
except KeyboardInterrupt:  # Ctrl-C while the command line loads (before its handler is installed): one line
    sys.stderr.write("interrupted\n")
    sys.exit(130)

sys.exit(main())
