"""``python -m benchmarks.space``: see :mod:`benchmarks.space.sweep`."""

import sys

from benchmarks.space.sweep import main

sys.exit(main())
