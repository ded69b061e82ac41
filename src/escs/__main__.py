"""Run the command line as ``python -m escs``."""

import sys

from escs.cli import main

sys.exit(main())
