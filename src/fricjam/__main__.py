"""``python -m fricjam``: the same command line as the ``fricjam`` console script."""

import sys

from .cli import main

sys.exit(main())
