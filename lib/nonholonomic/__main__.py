"""``python -m nonholonomic reproduce [--out DIR]``: see :mod:`nonholonomic.reproduce`."""

import sys

from .reproduce import main

sys.exit(main())
