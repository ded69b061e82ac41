"""Run the command line as ``python -m escs``."""

from escs._entry import console

console()
