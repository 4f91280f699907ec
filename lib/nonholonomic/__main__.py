"""``python -m nonholonomic reproduce [--out DIR]``: see :mod:`nonholonomic.cli`."""

import sys

from .cli import main

sys.exit(main())
