"""The ``escs`` entry point: Ctrl-C is one line from the start.

The command line imports NumPy and the model before :func:`escs.cli.main`
can answer a Ctrl-C; this light module answers one that comes during those
imports too, with the same line and status 130.
"""

from __future__ import annotations

import sys

from escs._status import INTERRUPTED

__all__ = ["run"]


def run() -> int:
    """Import the command line and run it; return its exit status."""
    try:
        from escs.cli import main

        return main()
    except KeyboardInterrupt:  # during the imports; main() answers the rest
        print(INTERRUPTED, file=sys.stderr)
        return 130


def console() -> None:
    """The console script: exit with :func:`run`'s status."""
    sys.exit(run())
