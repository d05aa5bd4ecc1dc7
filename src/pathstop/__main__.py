"""``python -m pathstop``: the command line."""

import sys

from pathstop.cli import main

sys.exit(main())
