"""``python -m refshaper`` is the ``refshaper`` command."""

import sys

from .cli import main

sys.exit(main())
