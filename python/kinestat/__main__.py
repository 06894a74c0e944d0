"""``python -m kinestat`` is the ``kinestat`` command line."""

import sys

from .cli import main

sys.exit(main())
